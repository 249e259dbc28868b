#pragma once
/// \file fits_document.hpp
/// fits.json, the fit task's document, as a type: the fit task fills a FitsDocument and
/// writes it with to_json; the report reads it with read_fits_document and works on the
/// fields. JSON appears only at the file edge, here. The members are granflow::analysis's
/// own result types where the document keeps them whole; docs/report.md lists the keys.
///
/// Conventions of the file: a NaN (not fitted, not measured) is written as null and read
/// back as NaN; a fit's "usable" is written from its status and not read back (the status
/// decides). Documents written before a key existed read with its documented default
/// (variant and cell_name empty, plateau.relaxed true, in_laws true); any other missing
/// key is an InputError naming the file and the key's JSON pointer.
#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "granflow/analysis/bootstrap.hpp"
#include "granflow/analysis/central_relaxation.hpp"
#include "granflow/analysis/fabric_orientation.hpp"
#include "granflow/analysis/fit_result.hpp"
#include "granflow/analysis/nonlocal_phases.hpp"
#include "granflow/analysis/relaxation.hpp"
#include "granflow/analysis/scaling.hpp"
#include "granflow/analysis/steady_fits.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::workflow {

/// tau_1 or tau_2 of a state point ("tau1", "tau2").
struct RelaxationTime {
  /// tau (its error: the bootstrap's when error_source is "bootstrap"), amplitude, offset
  /// (the key "asymptote"), quality; rate and time_origin are not kept.
  analysis::ExponentialFit fit;
  double fit_error = analysis::kNaN;  ///< the fit's own error of tau
  /// "fit" or "bootstrap"; empty for a steady-only state point (then neither this nor
  /// fit_error is written).
  std::string error_source;
};

/// The contact fabric's relaxation after the reversal ("fabric"): the band's shear
/// component a_s = -4 direction F_xy (aggregate.hpp), averaged over half periods, fitted by
/// a_s(t) = A exp(-t / tau_F) + c from the first sample on.
struct FabricRelaxation {
  RelaxationTime time;            ///< tau_F ("tau"), A ("amplitude"), c ("asymptote"), errors
  double first = analysis::kNaN;  ///< a_s at the first sample after the reversal
  std::optional<analysis::BootstrapEstimate> bootstrap;  ///< of tau_F over half periods
  /// The principal axes ("orientation": first, min, min_time, relaxed anisotropy; first and
  /// relaxed direction in degrees; half_turn_time, half_turn_normal), from aggregates that
  /// record a_n too;
  /// the series are not kept here (fabric.csv has them).
  std::optional<analysis::FabricOrientation> orientation;
  /// The half turn's time and a_n bootstrapped over half periods ("orientation"/"bootstrap":
  /// "half_turn_time", "half_turn_normal"), when there is a bootstrap.
  std::optional<std::array<analysis::BootstrapEstimate, 2>> orientation_bootstrap;
};

/// The relaxation against the steady laws ("second_phase"): the departures of mu_c from
/// mu(I_c) and of phi_c from phi(I_c), each from its relaxed-plateau value
/// (analysis::law_departures), over the first phase and over a window of the second, from
/// the start of the tau_2 fit to second_phase_window tau_2 later (at most to the plateau).
/// Only where the plateau is relaxed (PlateauSummary::relaxed): it is the steady reference.
struct SecondPhase {
  double from = analysis::kNaN, to = analysis::kNaN;  ///< the window, in 1/gamma_w
  std::size_t samples = 0;                            ///< sample times in it
  /// "mu_first", "mu", "phi", "phi_relaxation", "mu_relaxation", "mu_ratio", "phi_share"
  analysis::LawDepartures departures;
  /// The same windows against the first phase's chi(kappa) ("nonlocal":
  /// analysis::second_phase_nonlocality), where the collapse was fitted and the aggregate
  /// recorded every half period's profiles.
  std::optional<analysis::SecondPhaseNonlocality> nonlocal;
};

/// The steady values of the steady run before the reversals ("steady_run").
struct SteadyRunValues {
  analysis::Estimate phi_c, mu_c, i_c, i_g;
};

/// Where a state point's steady values were taken ("plateau").
struct PlateauSummary {
  double from = analysis::kNaN;        ///< first time of the window, 1/gamma_w
  bool relaxed = true;                 ///< the window starts after plateau_min_tau2 tau_2
  double first_tau2 = analysis::kNaN;  ///< the tau_2 that decided it
  std::size_t samples_per_half = 0, half_periods = 0, blocks = 0;
};

/// One state point's entry of "state_points".
struct StatePointFit {
  std::string label;
  analysis::Estimate phi_g;               ///< "phi_G": all disk area between the wall faces
  double phi_g_flowing = analysis::kNaN;  ///< "phi_G_flowing": N <a> / (L H)
  analysis::Estimate i_g, phi_c, mu_c, i_c;
  analysis::Estimate i_c_mean_normal_stress;  ///< I_c with P the band's mean normal stress
  std::string steady_source;                  ///< "plateau" or "steady_run"
  SteadyRunValues steady_run;
  PlateauSummary plateau;
  bool in_phi_g_range = false;  ///< "in_phi_G_range"
  bool steady_only = false;     ///< written only when true
  double first_phase_start = analysis::kNaN;
  analysis::PeakEstimate maximum;  ///< time, value, quality of the maximum of phi_c(t)
  /// I_c at the sample of the maximum ("maximum"/"I_c"; NaN in documents from before it).
  analysis::Estimate i_c_at_maximum;
  RelaxationTime tau1, tau2;
  double tail_start = analysis::kNaN;
  std::optional<analysis::RelaxationBootstrap> bootstrap;  ///< over half periods, if run
  bool in_laws = true;
  std::string not_in_laws;  ///< why not (written only when not empty)
  /// The fabric's relaxation (absent for steady-only points and in aggregates of an older
  /// granflow, which did not record the contact fabric).
  std::optional<FabricRelaxation> fabric;
  /// Absent for steady-only points, where a relaxation has no maximum or tail, and in
  /// documents of an older granflow.
  std::optional<SecondPhase> second_phase;
};

/// "steady": the steady laws over the state points.
struct SteadyLaws {
  analysis::MuOfIFit mu_of_i;                    ///< "mu_of_I": mu1, mu2, I0
  analysis::PackingLawFit phi_of_i;              ///< "phi_of_I": phi_star, m
  analysis::PackingLawFit phi_of_i_mean_normal;  ///< "phi_of_I_mean_normal_stress"
  analysis::PackingLawFit phi_g_of_i_g;          ///< "phi_G_of_I_G": phi_star_G, m_G
  std::array<double, 2> phi_g_range{analysis::kNaN, analysis::kNaN};
  bool loose_points_in_mu_fit = false;
  std::string delta_mu_law;  ///< which mu(I) Delta mu is measured from
};

/// "laws": tau_1 and tau_2 against the distance to phi*_G, or why there are none.
struct TauLaws {
  bool fitted = false;  ///< false: phi*_G could not be fitted (reason says why)
  analysis::LineFit tau1_vs_distance, tau2_vs_distance_3_2;
  std::string reason;
};

/// "collapse": the non-local collapse and how many points it took.
struct CollapseFit {
  std::size_t points = 0;
  /// linear_slope, linear_max_kappa, linear_quality, a, b, quality, scatter (the scatter
  /// per state point is not kept).
  analysis::NonlocalCollapse fit;
  /// "bootstrap": a and b's errors and covariance over half periods (absent without a
  /// bootstrap, and in a fits.json from before it).
  std::optional<analysis::CollapseBootstrap> bootstrap;
};

/// The whole of fits.json.
struct FitsDocument {
  std::string cell;       ///< the cell's name in the study ("<variant>.<cell>" with variants)
  std::string variant;    ///< "" for a study without variants
  std::string cell_name;  ///< the manifest cell's name
  SteadyLaws steady;
  std::vector<StatePointFit> state_points;
  TauLaws laws;
  CollapseFit collapse;
  /// True when a state point has reversals (a cell of steady-only points has none).
  bool has_reversals() const;
  /// True when a state point has the fabric's relaxation.
  bool has_fabric() const;
  /// The variant's name, "default" for a study without variants.
  std::string variant_name() const { return variant.empty() ? "default" : variant; }
  /// The manifest cell's name (the cell's own in a document that predates cell_name).
  std::string manifest_cell() const { return cell_name.empty() ? cell : cell_name; }
};

nlohmann::json to_json(const FitsDocument& doc);
/// The inverse of to_json; \a source names the document in errors.
FitsDocument fits_document_from_json(const nlohmann::json& j, const std::string& source);
/// Reads and parses \a path (an InputError names it when it is not a fit document).
FitsDocument read_fits_document(const FileSystem& fs, const std::string& path);

}  // namespace granflow::workflow
