#pragma once
/// \file nonlocal_phases.hpp
/// kappa along the relaxation, and the test of the paper's claim that the non-local
/// correction holds in the first phase only: "in the second phase, where we identified
/// smaller but systematic non-zero values for kappa, we observe that the non-locality does
/// not manifest itself any more in the mu(I) rheology" (the paper's summary; SPEC "The
/// paper's numbers": Delta mu collapses on chi(kappa) in the first phase only).
///
/// kappa(t) comes from the half-period-mean profiles u(y, t) and P(y, t): the shear rate from
/// local quadratic fits of u (local_fits.hpp, weighted by the half periods' standard errors of
/// u), I(y) = gamma d / sqrt(P / rho), then the even quartic fit of I(y) over the central band.
/// It is a ratio of fitted coefficients of mean profiles, so its error comes from the bootstrap
/// over half periods, which recomputes the mean profiles of each resample and fits them again.
#include <cstddef>
#include <vector>

#include "granflow/analysis/bootstrap.hpp"
#include "granflow/analysis/central_relaxation.hpp"
#include "granflow/analysis/scaling.hpp"

namespace granflow::analysis {

/// Per-half-period profiles of one state point: one matrix per bin (row = half period, in the
/// same order as the CentralCycles rows; column = sample time).
struct ProfileCycles {
  std::vector<double> y;              ///< bin centres from the cell centre, in d, increasing
  std::vector<CycleMatrix> u;         ///< u along the drive, in d gamma_w
  std::vector<CycleMatrix> pressure;  ///< P = sigma_yy, in m_p gamma_w^2
  std::size_t bins() const { return y.size(); }
  std::size_t cycles() const { return u.empty() ? 0 : u.front().cycles; }
  std::size_t times() const { return u.empty() ? 0 : u.front().times; }
};

/// kappa of one profile: local quadratic fits of \a u weighted by \a u_error (equal weights
/// unless every error is finite and positive), I(y) = gamma / sqrt(P / rho), the even quartic
/// fit over |y| <= band_height / 2. NaN where the fit is not usable (I(0) indistinct from 0).
double kappa_of_profile(const std::vector<double>& y, const std::vector<double>& u,
                        const std::vector<double>& u_error, const std::vector<double>& pressure,
                        double density, double band_height);

/// kappa(t) of the half-period means at every sample time, each fit weighted by the standard
/// errors of the mean u over half periods (what the fit task's series.csv reports).
std::vector<double> kappa_series(const ProfileCycles& profiles, double density, double band_height);

/// kappa(t) bootstrapped over half periods at every sample time (value: kappa_series'), the
/// error of fig. 4b and of fig. 4c's kappa.
std::vector<BootstrapEstimate> kappa_bootstrap(const ProfileCycles& profiles, double density,
                                               double band_height,
                                               const BootstrapOptions& options = {});

/// The second phase against the non-local law chi(kappa) fitted to the first phase. Over the
/// second-phase window W and the relaxed plateau, with <x>_W the plain mean over W's samples:
///  - kappa_second = <kappa>_W, kappa_plateau likewise, kappa_change their difference (the
///    paper: kappa "does not vanish" in the second phase); kappa_first = the median over the
///    first phase, where kappa diverges as I(0) passes through 0 at the turn; kappa_ratio =
///    kappa_second / kappa_first;
///  - delta_mu_change = <Delta mu>_W - <Delta mu>_plateau: the local law holds when it is 0
///    (the plateau's Delta mu is the law's own misfit at this state point, as in
///    law_departures);
///  - chi_change = <chi(kappa)>_W - <chi(kappa)>_plateau: what the non-local law, which holds
///    sample by sample, predicts for it;
///  - departure = delta_mu_change - chi_change: the non-local law holds when it is 0;
///  - first_departure = <Delta mu - chi(kappa)> over the first phase: 0 on the collapse.
/// The report (report_tables.cpp) calls a state point local where chi_change is resolved,
/// Delta mu stays and the departure is resolved; non-local where chi_change is resolved,
/// Delta mu moves and the departure is not; neither where both move off; not resolved
/// otherwise.
/// Samples: those of each window whose kappa the full data and every resample define (I(0)
/// resolved; skipped_samples counts the others, typically the turn of the centre at the
/// first phase's start), the same in every resample.
/// Errors: the bootstrap over half periods (profiles and central series resampled together,
/// the same rows), with the windows, mu(I) and chi held fixed; chi's own parameter errors
/// are propagated separately (chi_change_parameter_error, first order with the a-b
/// covariance, from a fit that takes the first-phase samples as independent: a lower bound)
/// and enter the departure's error in quadrature with its bootstrap error
/// (departure_error).
struct SecondPhaseNonlocality {
  BootstrapEstimate kappa_first, kappa_second, kappa_plateau, kappa_change;
  BootstrapEstimate kappa_ratio;  ///< kappa_second / kappa_first, bootstrapped as a ratio
  BootstrapEstimate delta_mu_second, delta_mu_change, chi_change, departure;
  /// The first phase's own departure, <Delta mu - chi(kappa)> over its samples: near 0 where
  /// this state point lies on the curve chi was fitted to (the collapse of fig. 4c).
  BootstrapEstimate first_departure;
  double chi_change_parameter_error = kNaN;  ///< of chi_change from a, b and their covariance
  double departure_error = kNaN;             ///< sqrt(bootstrap^2 + parameter error^2)
  std::size_t skipped_samples = 0;           ///< window samples left out: kappa undefined there
};

/// The test of one state point. \a first, \a second, \a plateau: the first phase, the
/// second-phase window and the relaxed plateau (as law_departures takes them); \a chi: the
/// first phase's collapse fit (its saturating form). Profiles and cycles must have the same
/// half periods and times as \a t; otherwise, or with an empty window, every estimate is
/// kInvalidInput and says why.
SecondPhaseNonlocality second_phase_nonlocality(const std::vector<double>& t,
                                                const CentralCycles& cycles,
                                                const ProfileCycles& profiles, const MuOfI& law,
                                                const NonlocalCollapse& chi, double density,
                                                double band_height, SampleRange first,
                                                SampleRange second, SampleRange plateau,
                                                const BootstrapOptions& options = {});

/// One state point's half periods, for the collapse's bootstrap (pointers: not owned).
struct CollapseSource {
  const std::vector<double>* t = nullptr;   ///< sample times since the reversal
  const CentralCycles* cycles = nullptr;    ///< the central band's half periods
  const ProfileCycles* profiles = nullptr;  ///< the profiles' half periods, same rows
  double density = kNaN;                    ///< rho, in m_p / d^2
  RelaxationOptions options;                ///< as the point's own estimate_relaxation
};

/// The error of chi(kappa)'s a and b from a bootstrap over half periods. The fit's own
/// errors treat the first-phase samples along t as independent, and they are not: they come
/// from the same half periods (test_analysis_central.cpp measures 18 % and 57 % coverage for
/// such errors on tau). The errors of a comparison of two cells' collapses need these.
struct CollapseBootstrap {
  double a = kNaN, b = kNaN;  ///< the estimator on the full data: exactly the reported fit's
  double a_error = kNaN, b_error = kNaN;  ///< sd of the replicates
  double covariance_ab = kNaN;            ///< their covariance over the replicates
  std::size_t resamples = 0;              ///< replicates whose fit succeeded
  std::size_t failed = 0;                 ///< replicates whose fit failed
  FitQuality quality;                     ///< kOk, or why the bootstrap is not to be trusted
};

/// Each replicate resamples every state point's half periods with replacement, each point
/// on its own (they are independent runs), and applies the fit task's estimator to each:
/// estimate_relaxation (its turn of the centre and its maximum of phi_c bound the first
/// phase), kappa of the resampled mean profiles over that phase, add_first_phase, then
/// fit_nonlocal_collapse over the pooled points. A state point is left out as the fit task
/// leaves it out of the collapse: its profiles' columns differ from its times (or the
/// profiles have another shape than their bins), or the full data resolve no maximum. One
/// with fewer than 2 half periods, or whose matrices differ in rows or columns, enters every
/// replicate as it is. A replicate in which a point of the fit loses its maximum fails (its
/// fit would pool other points). kIllPosed
/// when more than max_failed_fraction of the replicates fail; kTooFewPoints when the
/// full-data fit fails or no state point can be resampled.
CollapseBootstrap bootstrap_collapse(const std::vector<CollapseSource>& points, const MuOfI& law,
                                     double band_height,
                                     const CollapseOptions& collapse_options = {},
                                     const BootstrapOptions& options = {});

}  // namespace granflow::analysis
