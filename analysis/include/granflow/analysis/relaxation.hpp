#pragma once
/// \file relaxation.hpp
/// The relaxation after one reversal at one state point (SPEC "Fits"; the paper, "Time
/// scales" and fig. 5): tau_1 from an exponential fit of Delta mu(t) in the first phase
/// (t = 0+ until phi_c(t) is maximal), tau_2 from an exponential fit of the tail of phi_c(t)
/// towards its own relaxed value (the asymptote of the same series, fitted, or given with its
/// error, which is propagated), from a delay of a few tau_1 after the maximum, and the time
/// and value of that maximum. Times t are strains since the reversal, in 1/gamma_w.
#include <cstddef>
#include <limits>
#include <vector>

#include "granflow/analysis/fit_result.hpp"

namespace granflow::analysis {

/// When is the decay "not an exponential" (kNotExponential)? With the points' errors given,
/// when the residuals are larger than those errors allow: the chi^2 probability
/// FitQuality::p_value below min_p_value. R^2 cannot judge the shape there: it falls with
/// the noise, and an exact exponential sampled with the errors of a 24-cycle study at
/// k_n = 1e6 P_e d has an expected R^2 of only 0.87-0.91 (docs/report.md). Without errors
/// there is no noise scale, so R^2 below min_r_squared is the test.
struct ExponentialOptions {
  bool offset = false;         ///< fit y = A exp(-(t - t0) / tau) + c rather than c = 0
  double time_origin = 0.0;    ///< t0, in 1/gamma_w (A is the decaying part at t0)
  double min_p_value = 1e-3;   ///< with errors: p_value below this is kNotExponential
  double min_r_squared = 0.9;  ///< without errors: R^2 below this is kNotExponential
  /// The same fit without the shape test (a bootstrap's replicates: the test labels the
  /// full-data fit, and applied to the replicates it would keep only the smoother resamples
  /// and shrink the error they measure).
  ExponentialOptions without_shape_test() const {
    ExponentialOptions o = *this;
    o.min_p_value = 0.0;
    o.min_r_squared = -std::numeric_limits<double>::infinity();
    return o;
  }
};

/// y(t) = A exp(-(t - t0) / tau) [+ c].
struct ExponentialFit {
  Estimate amplitude;        ///< A, unit of y
  Estimate tau;              ///< decay time, in 1/gamma_w
  Estimate rate;             ///< 1 / tau, in gamma_w (the fitted parameter; tau's error from it)
  Estimate offset;           ///< c, unit of y ({0, 0} when not fitted)
  double time_origin = 0.0;  ///< t0 used, in 1/gamma_w
  FitQuality quality;
  /// The fitted curve at t (NaN when not usable).
  double at(double t) const;
};

/// Fits the exponential by gsl_multifit_nlinear in the parameters (A, 1/tau[, c]), so a
/// growing signal shows as a negative rate (kNotDecaying) instead of a runaway tau; the
/// start comes from a scan of 1/tau with A (and c) solved linearly at each value (variable
/// projection; Golub & Pereyra, SIAM J. Numer. Anal. 10, 413 (1973)). tau's error is
/// sigma(1/tau) tau^2 (first order). kNotExponential by the test of ExponentialOptions.
ExponentialFit fit_exponential(const std::vector<double>& t, const std::vector<double>& y,
                               const std::vector<double>& y_error = {},
                               const ExponentialOptions& options = {});

/// The maximum of a sampled series.
struct PeakEstimate {
  std::size_t index = 0;                           ///< sample with the largest value
  double sample_time = kNaN, sample_value = kNaN;  ///< that sample
  double time = kNaN;   ///< vertex of the parabola through the top three samples
  double value = kNaN;  ///< the parabola's value there
  FitQuality quality;   ///< kNoMaximum when the largest sample is the first or the last
};

/// Largest sample and its sub-sample refinement: the vertex of the parabola through the
/// samples i-1, i, i+1 (any spacing; Press et al., Numerical Recipes, 2nd ed., eq. 10.2.1).
PeakEstimate find_maximum(const std::vector<double>& t, const std::vector<double>& y);

/// What the tail of phi_c(t) relaxes to.
enum class TailAsymptote {
  kFitted,  ///< phi_c(t) = A exp(-(t - t_max) / tau_2) + c with c free (the default)
  kGiven,   ///< c given with its error (e.g. the late plateau of the same series)
};

struct RelaxationOptions {
  ExponentialOptions first_phase;  ///< tau_1 fit (its time_origin is set to 0)
  ExponentialOptions tail;         ///< tau_2 fit (time_origin: the maximum; offset: asymptote)
  /// Delay of the tail fit after the maximum of phi_c, in units of this relaxation's tau_1
  /// (the fast term must have died out: at 3 tau_1 it is 5 % of its value at the maximum).
  /// 0: the tail starts at the maximum. With a positive delay and no usable tau_1, tau_2
  /// is not fitted (kIllPosed, with the reason).
  double tail_delay = 0.0;
  TailAsymptote asymptote = TailAsymptote::kFitted;
  Estimate given_asymptote;  ///< kGiven: the relaxed phi_c and its error
  /// First sample of the tau_1 fit (index into t), e.g. shear_turned_index(); samples with
  /// t <= 0 are skipped in any case.
  std::size_t first_phase_start = 0;
};

/// The first sample at which the flow in the centre has turned to the new direction for
/// good before the maximum: the sample after the last one up to \a until (the peak index)
/// with I_c <= 0 or mu_c <= 0 (folded series: the new drive is positive). Before it mu(I_c)
/// lies on the other branch of the odd law mu(-I) = -mu(I), which jumps by 2 mu1 at I = 0, so
/// Delta mu(t) there is not a relaxation towards the law but an artefact of the sign change.
/// Returns \a until + 1 when the centre has not turned by then.
std::size_t shear_turned_index(const std::vector<double>& i_c, const std::vector<double>& mu_c,
                               std::size_t until);

/// tau_1: fits Delta mu(t) over the samples with t > 0 from \a start up to and including the
/// maximum of phi_c (peak.index). Fails with the peak's status when the peak is not usable,
/// and with kTooFewPoints when fewer than three samples remain.
ExponentialFit fit_first_phase(const std::vector<double>& t, const std::vector<double>& delta_mu,
                               const std::vector<double>& delta_mu_error, const PeakEstimate& peak,
                               const ExponentialOptions& options = {}, std::size_t start = 0);

/// tau_2: fits phi_c(t) over the samples from peak.sample_time + \a delay (a strain) on.
/// kFitted: A exp(-(t - t_max) / tau) + c, c free (the result's offset). kGiven: A exp(...)
/// towards the given c, whose error enters tau's in quadrature (half the change of tau
/// between refits at c +- its error).
ExponentialFit fit_tail(const std::vector<double>& t, const std::vector<double>& phi_c,
                        const std::vector<double>& phi_c_error, const PeakEstimate& peak,
                        double delay = 0.0, TailAsymptote asymptote = TailAsymptote::kFitted,
                        const Estimate& given = {}, const ExponentialOptions& options = {});

/// Both phases of one relaxation.
struct RelaxationFits {
  PeakEstimate peak;         ///< maximum of phi_c(t): the end of the first phase
  ExponentialFit tau1;       ///< Delta mu(t) in the first phase
  ExponentialFit tau2;       ///< the tail of phi_c(t) after the maximum (offset: its asymptote)
  double tail_start = kNaN;  ///< first time of the tail fit, in 1/gamma_w
};

/// The maximum of phi_c(t), then tau_1, then tau_2 from t_max + tail_delay tau_1. Errors may
/// be empty (unweighted fits).
RelaxationFits fit_relaxation(const std::vector<double>& t, const std::vector<double>& delta_mu,
                              const std::vector<double>& phi_c,
                              const std::vector<double>& delta_mu_error = {},
                              const std::vector<double>& phi_c_error = {},
                              const RelaxationOptions& options = {});

}  // namespace granflow::analysis
