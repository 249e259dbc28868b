#pragma once
/// \file crosscheck.hpp
/// The stiff-limit check of the soft engine against the hard-disk engine: the same
/// equilibrated hard-disk configuration is run by eddm and by the soft-contact engine
/// (elastic, frictionless: e_n = 1, mu_p = 0) at a ladder of stiffnesses S = k_n d^2 / (k T);
/// the soft Z(S) must converge to the hard Z, with a leading correction in S^(-1/2) (the
/// typical overlap of a linear spring at temperature T is sqrt(kT / k_n)).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/engine/protocols.hpp"
#include "granflow/geometry/diameters.hpp"

namespace granflow::eddm {

struct CrosscheckSpec {
  std::size_t count = 400;                                      ///< N per box
  std::vector<double> packing_fractions{0.5, 0.65};             ///< one part per area fraction
  std::vector<double> stiffness{1e3, 3e3, 1e4, 3e4, 1e5, 3e5};  ///< S = k_n d^2 / (k T)
  DiameterDistribution diameters = DiameterDistribution::parse("mono", "diameters");
  double equilibrate = 50.0;        ///< eddm collisions per disk before the common start
  double hard_collisions = 2000.0;  ///< eddm collisions per disk measured
  /// Soft run per stiffness, in d sqrt(m_p / kT) (T = 1: in 1/gamma_w).
  double duration = 100.0;
  std::size_t samples = 400;  ///< eddm intervals (the soft engine samples once per t_c)
  std::size_t blocks = 10;
  std::uint64_t seed = 1;
  ProgressFn progress;
};

/// Runs every part; JSON: parts[] of {phi, N, Z_hard {mean, sem}, Z_eos, ladder[] of {S, kn,
/// dt, steps, Z {mean, sem}, T, mean_overlap, max_overlap}, fit {Z_inf, Z_inf_sem, a, a_sem,
/// b, b_sem, chi2_per_dof, deviation_sigma}, exponent {value, sem, points}}. The fit is
/// weighted least squares Z = Z_inf + a S^(-1/2) + b S^(-1) (GSL), a the leading correction;
/// `exponent` is the slope of log|Z(S) - Z_hard| against log S over the rungs resolved from
/// Z_hard (-1/2 expected as S grows); deviation_sigma = (Z_inf - Z_hard) / combined sem.
nlohmann::json run_crosscheck(const CrosscheckSpec& spec);

/// The report of run_crosscheck as a Markdown document (one table per part, the fits).
std::string crosscheck_markdown(const nlohmann::json& result);

}  // namespace granflow::eddm
