#pragma once
/// \file steady_sampler.hpp
/// The one sampler of a steady shear, shared by both engines' measurements (the soft
/// engine's run_shear, engine/protocols.hpp; the cross-check's soft_shear; eddm's
/// run_hard_shear, eddm/sheared_cell.hpp), and its typed result with its one JSON form.
///
/// The sampler owns the schedule (which ticks of the engine's clock are sampled), the
/// per-sample series (wall P and tau; the central band's P, tau and phi; the global phi_G, T
/// and optionally Z; strip profiles; an engine's own further scalars) and their block
/// statistics (statistics.hpp). An engine supplies only two callables: `advance(tick)`, which
/// brings the run to the tick of the next sample (its own stepping: time steps of the soft
/// engine, sampling intervals of eddm), and `measure(SteadySample&)`, which fills one sample
/// with its instantaneous (or interval-averaged) measurement.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granflow/geometry/fields.hpp"
#include "granflow/geometry/statistics.hpp"

namespace granflow {

/// When a steady shear is sampled, on an engine's integer clock (time steps of the soft
/// engine; for eddm, sampling intervals): \a count samples at the ticks first, first + every,
/// ... The run starts at tick 0.
struct SampleSchedule {
  std::uint64_t first = 1;  ///< tick of the first sample (>= 1)
  std::uint64_t every = 1;  ///< ticks between samples (>= 1)
  std::size_t count = 0;    ///< number of samples

  /// The tick of sample \a k (0-based).
  std::uint64_t at(std::size_t k) const { return first + static_cast<std::uint64_t>(k) * every; }

  /// Every multiple of \a every in [max(discard, 1), total] (run_shear: a sample at each step
  /// that is a multiple of the sampling interval, from the end of the discard to the end).
  static SampleSchedule multiples(std::uint64_t total, std::uint64_t discard, std::uint64_t every);
  /// \a count samples \a every ticks apart after \a discard ticks: the first at discard +
  /// every (soft_shear; eddm's run_hard_shear with discard 0 and every 1).
  static SampleSchedule after(std::uint64_t discard, std::uint64_t every, std::size_t count);
};

/// What an engine measures beyond the standard series of SteadySample.
struct SteadyLayout {
  std::size_t bins = 0;               ///< y-strips of the profiles
  std::vector<std::string> profiles;  ///< names of the profiles, in the engine's order
  std::size_t extras = 0;             ///< further scalar series of the engine's own
  bool coordination = false;          ///< whether the sample's coordination (global Z) counts
};

/// One sample, filled by the engine's measurement (stresses in m_p gamma_w^2, signs of
/// units.hpp, the shear stress along the drive). The sampler sizes profiles and extras.
struct SteadySample {
  WallStress walls;           ///< wall pressure and shear stress
  double central_p = 0.0;     ///< sigma_yy in the central band |y - y_c| <= H/6
  double central_tau = 0.0;   ///< shear stress along the drive in the central band
  double central_phi = 0.0;   ///< area fraction of the central band
  double phi_g = 0.0;         ///< global area fraction (mean over the profile strips)
  double temperature = 0.0;   ///< global T (mean over the profile strips)
  double coordination = 0.0;  ///< global Z (only with SteadyLayout::coordination)
  std::vector<std::vector<double>> profiles;  ///< [profile][strip], the layout's order
  std::vector<double> extras;                 ///< the engine's own scalars, its order
};

/// The mean over strips of one sampled profile (the sum in strip order over the count): the
/// global phi_G and T of a sample from its profiles.
double strip_mean(const std::vector<double>& strips);
/// The centres of the strips with edges \a edges, relative to \a centre_y.
std::vector<double> strip_centres(const std::vector<double>& edges, double centre_y);

/// The per-sample series of a steady shear (one value per sample, in sample order).
struct SteadySeries {
  std::vector<double> wall_p, wall_tau, central_p, central_tau, central_phi, phi_g, temperature,
      coordination;
  std::vector<std::vector<std::vector<double>>> profiles;  ///< [profile][strip][sample]
  std::vector<std::vector<double>> extras;                 ///< [extra][sample]

  std::size_t size() const { return wall_p.size(); }
  /// Appends one sample (its coordination only if \a layout counts it).
  void append(const SteadySample& s, const SteadyLayout& layout);
};

/// The statistics of a steady shear that both engines give, each {mean, sem} over blocks of
/// the samples; the optional members are those only one measurement gives.
struct SteadyShearResult {
  struct Walls {
    MeanSem P, tau, mu;
    std::optional<MeanSem> tau_top, tau_bottom;  ///< each wall's own drag (eddm)
  } walls;
  struct Central {
    MeanSem P, tau, mu, phi;
    std::optional<MeanSem> I, shear_rate;  ///< from the block-mean u(y) (run_shear)
  } central;
  struct Global {
    MeanSem phi_G, T;
    std::optional<MeanSem> Z;              ///< coordination (the soft engine)
    std::optional<MeanSem> I_G;            ///< the walls' inertial number (run_shear)
    std::optional<MeanSem> sigma_xy_bulk;  ///< mean strip shear stress (eddm)
  } global;
  /// One profile: block mean and standard error per strip.
  struct Profile {
    std::string name;
    std::vector<double> mean, sem;
  };
  std::vector<double> y;          ///< strip centres relative to y_c, in d
  std::vector<Profile> profiles;  ///< in the layout's order
  /// The profile named \a name; std::out_of_range naming it if there is none.
  const Profile& profile(std::string_view name) const;

  std::vector<MeanSem> extras;  ///< block averages of the engine's own series (not serialised)
  std::size_t samples = 0;      ///< samples taken
  std::size_t blocks = 0;       ///< blocks of the standard errors (min(blocks asked, samples))
};

/// The one JSON form of the result: {"walls": {P, tau, mu[, tau_top, tau_bottom]},
/// "central": {P, tau, mu, phi[, I, shear_rate]}, "global": {phi_G, T[, Z, I_G,
/// sigma_xy_bulk]}, "profiles": {"y": [...], name: {"mean": [...], "sem": [...]}}}; the
/// engines add their own keys beside these.
nlohmann::json to_json(const SteadyShearResult& r);
/// Its sections one by one, for documents that keep some of them or keep them elsewhere
/// (the cross-check's t_c / 10 check: walls and global; an aggregate's steady.json: the
/// profiles beside the other three): to_json(r) is {"walls": to_json(r.walls), "central":
/// to_json(r.central), "global": to_json(r.global), "profiles": profiles_to_json(r)}.
nlohmann::json to_json(const SteadyShearResult::Walls& w);
nlohmann::json to_json(const SteadyShearResult::Central& c);
nlohmann::json to_json(const SteadyShearResult::Global& g);
nlohmann::json profiles_to_json(const SteadyShearResult& r);

class JsonReader;  // json_reader.hpp
/// The sections read back, strictly (json_reader.hpp: a missing key is an InputError naming
/// its JSON pointer; null reads as NaN); an optional member is read when its key is there.
SteadyShearResult::Walls steady_walls_from_json(const JsonReader& walls);
SteadyShearResult::Central steady_central_from_json(const JsonReader& central);
SteadyShearResult::Global steady_global_from_json(const JsonReader& global);
/// r.y and r.profiles from a "profiles" object: every key but y is a profile, read in the
/// object's order (by name, not the layout's order: the JSON form keeps no other).
void steady_profiles_from_json(const JsonReader& profiles, SteadyShearResult& r);
/// The result read back from the sections of its JSON form (walls, central, global, and
/// profiles if present); samples, blocks and extras are not in it.
SteadyShearResult steady_shear_result_from_json(const JsonReader& sections);
/// steady_shear_result_from_json of a JSON value, the errors naming "steady-shear result" as
/// their document.
SteadyShearResult steady_shear_result(const nlohmann::json& sections);

/// Block statistics of \a series: means over all samples, standard errors from
/// min(\a blocks, samples) block means (block_average; mu = tau / P by block_ratio);
/// \a y: the profiles' strip centres. Global Z only with layout.coordination.
SteadyShearResult steady_statistics(const SteadySeries& series, const SteadyLayout& layout,
                                    std::size_t blocks, std::vector<double> y);

/// Runs the schedule from sample series.size() on: for each sample k, advance(schedule.at(k)),
/// then measure(sample) and the sample appended to \a series. A new run starts from an
/// empty series; a resumed one (a checkpoint of run_shear) from the samples it had taken.
/// The engine's stepping and measurement are its own; the sampler decides only when and
/// what is kept.
template <typename Advance, typename Measure>
void sample_steady(const SampleSchedule& schedule, const SteadyLayout& layout, SteadySeries& series,
                   Advance&& advance, Measure&& measure) {
  SteadySample sample;
  sample.profiles.assign(layout.profiles.size(), std::vector<double>(layout.bins, 0.0));
  sample.extras.assign(layout.extras, 0.0);
  for (std::size_t k = series.size(); k < schedule.count; ++k) {
    advance(schedule.at(k));
    measure(sample);
    series.append(sample, layout);
  }
}

/// The whole schedule from its first sample, returning the series.
template <typename Advance, typename Measure>
SteadySeries sample_steady(const SampleSchedule& schedule, const SteadyLayout& layout,
                           Advance&& advance, Measure&& measure) {
  SteadySeries series;
  sample_steady(schedule, layout, series, advance, measure);
  return series;
}

/// The series as text that reads back to the same bits (every value exact_text, NaN and
/// infinities included): the samples of a steady-shear checkpoint.
std::string format_steady_series(const SteadySeries& series);
/// The series of format_steady_series; InputError naming \a where and the line if the text
/// is not one (truncated, garbled, series of different lengths).
SteadySeries parse_steady_series(const std::string& text, const std::string& where);

}  // namespace granflow
