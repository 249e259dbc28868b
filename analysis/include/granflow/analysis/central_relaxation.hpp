#pragma once
/// \file central_relaxation.hpp
/// The relaxation of one state point from its per-half-period series in the central band:
/// the one estimator of the fit task, applied to all half periods for the reported fit and
/// to every bootstrap resample of them alike (docs/report.md, "Relaxation"), and the relaxed
/// plateau of the same half periods, which gives the state point's steady values.
///
/// A half period is one sample of the relaxation (both directions folded: u and tau along
/// the new drive). At each sample time the estimator averages the half periods' phi_c, P_c,
/// tau_c and gamma_c, forms mu_c = <tau_c> / <P_c> and I_c = <gamma_c> d / sqrt(<P_c> / rho)
/// (ratios of means), takes their errors from the half-period scatter of the per-half ratios,
/// forms Delta mu = (mu(I_c) - mu_c) / mu(I_c) with errors propagated (derived.hpp), and fits
/// both phases weighted by those errors (relaxation.hpp).
#include <cstddef>
#include <vector>

#include "granflow/analysis/bootstrap.hpp"
#include "granflow/analysis/derived.hpp"
#include "granflow/analysis/relaxation.hpp"

namespace granflow::analysis {

/// Per-half-period series in the central band (row = half period, in the order they were
/// run; column = sample time since the reversal), as the aggregate task tabulates them.
struct CentralCycles {
  CycleMatrix phi_c;          ///< packing fraction of the band
  CycleMatrix pressure;       ///< P_c = sigma_yy, in m_p gamma_w^2
  CycleMatrix shear_stress;   ///< tau_c along the drive, in m_p gamma_w^2
  CycleMatrix shear_rate;     ///< gamma_c along the drive, in gamma_w
  CycleMatrix wall_pressure;  ///< P on the walls, in m_p gamma_w^2 (may be empty: no I_G)
};

/// The channels the bootstrap resamples together, in this order: phi_c, P_c, tau_c,
/// gamma_c, and the per-half ratios tau_c / P_c and gamma_c / sqrt(P_c / rho) (0 where
/// P_c <= 0), whose scatter gives the errors of mu_c and I_c. \a density rho in m_p / d^2.
std::vector<CycleMatrix> central_channels(const CentralCycles& cycles, double density);

/// Cycle-mean series of one state point, one value per sample time.
struct CentralSeries {
  std::vector<double> phi, phi_sem;            ///< phi_c
  std::vector<double> mu, mu_sem;              ///< mu_c = <tau_c> / <P_c>
  std::vector<double> inertial, inertial_sem;  ///< I_c
  std::vector<double> delta_mu, delta_mu_sem;  ///< (mu(I_c) - mu_c) / mu(I_c)
};

/// The series from the cycle means of central_channels() (as bootstrap_cycles passes them).
CentralSeries central_series(const std::vector<std::vector<MeanSem>>& means, const MuOfI& law,
                             double density);

/// One state point's relaxation: the series, where the first phase starts, and the fits.
struct CentralRelaxation {
  CentralSeries series;
  std::size_t first_phase_start = 0;  ///< shear_turned_index() of the series
  RelaxationFits fits;
};

/// The estimator: central_series, the start of the first phase (the centre flows the new
/// way), then fit_relaxation weighted by the series' errors. \a options.first_phase_start is
/// replaced by the turn of this series.
CentralRelaxation estimate_relaxation(const std::vector<double>& t,
                                      const std::vector<std::vector<MeanSem>>& means,
                                      const MuOfI& law, double density,
                                      const RelaxationOptions& options = {});

/// estimate_relaxation on all half periods of \a cycles (every row once).
CentralRelaxation estimate_relaxation(const std::vector<double>& t, const CentralCycles& cycles,
                                      const MuOfI& law, double density,
                                      const RelaxationOptions& options = {});

/// tau_1, tau_2 and the peak time bootstrapped over half periods: each replicate applies
/// estimate_relaxation to the resampled half periods, so the full-data value is exactly
/// the reported fit. The steady law is held fixed. The replicates' fits skip the shape test
/// (ExponentialOptions::without_shape_test), which judges the full-data fit only: applied to
/// the replicates it would discard the noisier resamples and shrink the error. When the
/// full-data fit fails its test, the bootstrap's value is NaN and its quality says so.
RelaxationBootstrap bootstrap_relaxation(const std::vector<double>& t, const CentralCycles& cycles,
                                         const MuOfI& law, double density,
                                         const RelaxationOptions& fit_options = {},
                                         const BootstrapOptions& options = {});

/// Samples [begin, end) of a series.
struct SampleRange {
  std::size_t begin = 0, end = 0;
  std::size_t size() const { return end > begin ? end - begin : 0; }
};

/// The samples of \a t (increasing) with from <= t < to.
SampleRange samples_between(const std::vector<double>& t, double from, double to);

/// The steady laws a relaxation is held against: mu(I) and phi(I) = phi_star - m I.
struct LocalLaws {
  MuOfI mu;
  double phi_star = kNaN, m = kNaN;
};

/// How far the central band lies off the steady laws during the relaxation: the paper's
/// fig. 3 and its claim that after the maximum of phi_c, mu_c follows mu(I) while phi_c does
/// not follow phi(I). For x = mu or phi and a window W of samples, the departure is
///   D_x(W) = <x_c - x(I_c)>_W - <x_c - x(I_c)>_plateau,
/// plain means over the samples of the cycle-mean series (central_series: ratios of means).
/// Measured from the relaxed plateau, the law's own misfit at this state point (which the
/// steady state has, however well the law fits the other state points) cancels: a relaxation
/// that moves along the law has D_x = 0. Beside each departure, the quantity's own change
/// over the window, R_x = <x_c>_W - <x_c>_plateau: D_x = 0 means "follows the law" only where
/// R_x is resolved (a quantity that hardly moves lies near any law through its plateau).
/// Errors: the bootstrap over half periods, with the windows and the laws held fixed (their
/// parameters' errors are not propagated); the ratios are bootstrapped as ratios.
struct LawDepartures {
  BootstrapEstimate mu_first;    ///< D_mu over the first phase: the departure the paper shows
  BootstrapEstimate mu_second;   ///< D_mu over the second-phase window
  BootstrapEstimate phi_second;  ///< D_phi over the second-phase window
  /// R_phi over the second-phase window: phi_c's own relaxation, all of which phi(I_c) would
  /// explain if phi_c followed it (D_phi = 0), none if I_c stayed put.
  BootstrapEstimate phi_relaxation;
  BootstrapEstimate mu_relaxation;  ///< R_mu over the second-phase window
  BootstrapEstimate mu_ratio;       ///< D_mu(second) / D_mu(first)
  BootstrapEstimate phi_share;      ///< D_phi / R_phi: the share of phi_c's relaxation off phi(I)
};

/// The departures of one state point over the windows \a first (the first phase), \a second
/// (the second-phase window) and \a plateau (the relaxed plateau). An estimate whose window
/// has no samples is kInvalidInput and says which; samples beyond the series make all of
/// them kInvalidInput.
LawDepartures law_departures(const std::vector<double>& t, const CentralCycles& cycles,
                             const LocalLaws& laws, double density, SampleRange first,
                             SampleRange second, SampleRange plateau,
                             const BootstrapOptions& options = {});

/// The hypothesis that independent estimates are all zero (departures from a law at several
/// state points): chi^2 = sum (value / error)^2 over those with a finite positive error,
/// dof = their number less \a fitted (the parameters of a law fitted to the same data),
/// p_value = Q(chi^2 | dof) (gsl_cdf_chisq_Q). kTooFewPoints when dof would be 0.
FitQuality consistent_with_zero(const std::vector<Estimate>& estimates, std::size_t fitted = 0);

/// The relaxed end of every half period: the samples with t >= \a from, averaged within each
/// half period, then over half periods with block errors (blocks of consecutive half periods,
/// at most 16 blocks; statistics.hpp). mu_c and I_c are ratios of the means, their errors the
/// scatter over blocks; I_G = gamma_w d / sqrt(P_wall / rho) with \a wall_shear_rate gamma_w.
struct RelaxedPlateau {
  double from = kNaN;       ///< first time of the window, in 1/gamma_w
  std::size_t samples = 0;  ///< sample times per half period in the window
  std::size_t halves = 0;   ///< half periods
  std::size_t blocks = 0;   ///< blocks of the error estimate
  MeanSem phi_c, mu_c, inertial_c, pressure_c;
  MeanSem wall_pressure, inertial_g;  ///< zero sem and NaN when there is no wall pressure
  bool usable() const { return samples > 0 && halves >= 2; }
};

RelaxedPlateau relaxed_plateau(const std::vector<double>& t, const CentralCycles& cycles,
                               double from, double density, double wall_shear_rate = 1.0);

}  // namespace granflow::analysis
