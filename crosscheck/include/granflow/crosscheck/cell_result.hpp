#pragma once
/// \file cell_result.hpp
/// The result of parts 2 and 3 of the cross-check (the sheared cell) as types: the part
/// (CellPart) of its cases (CrosscheckCase), each with its common start, its single hard
/// reference, the t_c / 10 check of that reference and its ladder of soft rungs (Rung), each
/// rung with its own hard reference (HardRung). run_crosscheck_part (crosscheck.hpp) fills a
/// CellPart and returns its to_json, the part's document (part.json of the crosscheck task,
/// `granflow crosscheck --json`); the Markdown and the conclusion read a part's JSON back
/// once (cell_part_from_json) and work on the fields. JSON appears only at these edges; the
/// keys are those of run_crosscheck_part's documentation and docs/cli.md. The hard runs are
/// eddm's typed HardShearResult, the soft rungs' statistics the shared SteadyShearResult.
///
/// Conventions: a NaN is written as null and read back as NaN (a part's JSON in memory keeps
/// the NaN, its dump writes null). Documents of a granflow from before the per-rung
/// references (they have no match_tc_per_rung) read with these defaults: the spec's
/// match_tc_per_rung and tc_friction false (every rung against the single reference, smooth
/// TC collisions: what that granflow did), a case's match_tc_per_rung false, its hard
/// reference not collapsed (no "collapsed" key), a rung's reference "single", its
/// agrees_2sem and its comparison with the single reference absent. Any other missing key is
/// an InputError naming the document and the key's JSON pointer.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "granflow/eddm/sheared_cell.hpp"
#include "granflow/geometry/json_reader.hpp"
#include "granflow/geometry/steady_sampler.hpp"

namespace granflow::crosscheck {

/// The parameters a part ran with ("spec"): ShearedCrosscheckSpec's, with the part's target
/// phi_G, the ladder sorted and beta_0 as used.
struct CellPartSpec {
  std::size_t N = 0;          ///< "N": flowing disks
  double L = 0.0, W = 0.0;    ///< cell length and wall thickness, in d
  std::string diameters;      ///< the diameter law (DiameterDistribution::to_string)
  std::vector<double> phi_G;  ///< target global area fractions, one case each with every friction
  double restitution = 0.0;   ///< e_n of both engines
  std::vector<double> frictions;      ///< mu_p of both engines
  double kt_ratio = 0.0;              ///< soft k_t / k_n
  double tangential_restitution = 0;  ///< Walton's beta_0 used
  std::vector<double> stiffness;      ///< the ladder of S, sorted
  bool match_tc_per_rung = false;     ///< each rung against eddm at its own t_c (older: false)
  bool tc_friction = false;  ///< eddm's TC collisions keep Walton's friction (older: false)
  double equilibrate = 0.0, strain = 0.0, discard = 0.0, sample_every = 0.0;
  std::size_t blocks = 0;
  std::uint64_t seed = 0;
};

/// The common start of both engines ("start").
struct CaseStart {
  double phi_G = 0.0;    ///< global area fraction of the start
  double H = 0.0;        ///< flow height, in d
  std::size_t N = 0;     ///< flowing disks
  double L = 0.0;        ///< cell length, in d
  double min_gap = 0.0;  ///< smallest surface gap of the start (>= 0: no overlap)
};

/// The single hard reference of a case ("hard"): eddm's run at the case's t_c (to_json of
/// the HardShearResult with "collapsed": false), or, when the collapse guard stopped the
/// equilibration or the run, {"collapsed": true, "message"}.
struct HardReference {
  std::optional<eddm::HardShearResult> result;  ///< empty: collapsed
  std::string message;                          ///< the guard's message, when collapsed
  bool collapsed() const { return !result.has_value(); }
};

/// How much the single reference moves with t_c / 10 ("hard_tc_check"): the same start over
/// a shorter strain, {tc, strain, collapsed} and either the run's walls, global,
/// collision_rate and tc_fraction or, when it collapsed, the guard's message.
struct TcCheck {
  double tc = 0.0;      ///< t_c / 10
  double strain = 0.0;  ///< strain measured
  bool collapsed = false;
  std::string message;  ///< when collapsed
  /// When not collapsed: the run's wall and global statistics, collision rate, TC fraction.
  SteadyShearResult::Walls walls;
  SteadyShearResult::Global global;
  MeanSem collision_rate, tc_fraction;
};

/// A rung's own hard reference ("hard_rung"): eddm from the common start at the rung's own
/// t_c, {tc, tc_stiffness, discard, collapsed} with either to_json of its HardShearResult
/// beside them or the guard's message.
struct HardRung {
  double tc = 0.0;                              ///< the rung's soft mean-pair collision time
  double tc_stiffness = 0.0;                    ///< the rung's S
  double discard = 0.0;                         ///< strain run before measuring
  std::optional<eddm::HardShearResult> result;  ///< empty: collapsed (the rate guard)
  std::string message;                          ///< when collapsed
  bool collapsed() const { return !result.has_value(); }
};

/// Relative errors (soft - hard) / hard of a rung, or their standard errors ("errors",
/// "errors_sem", ...: {P, mu, T, mu_c}).
struct RelativeErrors {
  double P = 0.0, mu = 0.0, T = 0.0, mu_c = 0.0;
};

/// Largest deviations of the soft profiles from the hard ones ("profile_deviation"): max
/// |d phi|, max |d u| / U_w, the rms relative deviation of T.
struct ProfileDeviation {
  double phi = 0.0, u = 0.0, T = 0.0;
};

/// Where the hard limit stops applying ("indicators").
struct Indicators {
  double Z = 0.0;                              ///< soft coordination number
  double contact_over_free_time = 0.0;         ///< soft contact duration / hard mean free time
  double collision_time_over_free_time = 0.0;  ///< soft t_c / hard mean free time
};

/// A rung against the single reference besides its own ("errors_single",
/// "errors_sem_single", "agrees_single").
struct SingleComparison {
  RelativeErrors errors, errors_sem;
  bool agrees = false;
};

/// One soft rung of the ladder.
struct Rung {
  double S = 0.0;               ///< k_n / (P d), P the single reference's wall pressure
  double kn = 0.0;              ///< k_n
  double dt = 0.0;              ///< the soft time step
  double collision_time = 0.0;  ///< the soft mean-pair collision time
  std::uint64_t steps = 0;      ///< soft steps measured
  /// The soft statistics: walls, central, global (with Z), profiles (keys beside the rest).
  SteadyShearResult steady;
  double contact_duration = 0.0;                 ///< by Little's law, in 1/gamma_w
  double overlap_mean = 0.0, overlap_max = 0.0;  ///< "overlap": {mean, max}
  /// What the rung is compared with: "own_tc", "single", "single (own collapsed)".
  std::string reference = "single";
  RelativeErrors errors, errors_sem;  ///< against the reference
  ProfileDeviation profile_deviation;
  Indicators indicators;
  bool agrees = false;                     ///< |err P|, |err mu| <= 1 %
  std::optional<bool> agrees_2sem;         ///< each |err| <= 1 % + 2 sem (absent: older documents)
  std::optional<SingleComparison> single;  ///< against the single reference (absent: older)
  std::optional<HardRung> hard_rung;       ///< with match_tc_per_rung
};

/// One case of a part: a target phi_G with one friction.
struct CrosscheckCase {
  double phi_target = 0.0;
  double friction = 0.0;
  double tc_stiffness = 0.0;       ///< S whose soft collision time is eddm's TC duration
  bool match_tc_per_rung = false;  ///< rungs against their own references (older: false)
  CaseStart start;
  double tc = 0.0;                       ///< eddm's TC duration of the single reference
  HardReference hard;                    ///< the single reference
  std::optional<TcCheck> hard_tc_check;  ///< absent when the single reference collapsed
  std::vector<Rung> ladder;              ///< empty when the single reference collapsed
};

/// A part 2 or 3 as run_crosscheck_part returns it.
struct CellPart {
  int part = 2;
  std::string title;
  CellPartSpec spec;
  std::vector<CrosscheckCase> cases;
};

nlohmann::json to_json(const CellPartSpec& s);
nlohmann::json to_json(const HardReference& h);
nlohmann::json to_json(const TcCheck& c);
nlohmann::json to_json(const HardRung& h);
nlohmann::json to_json(const RelativeErrors& e);
nlohmann::json to_json(const Rung& r);
nlohmann::json to_json(const CrosscheckCase& c);
nlohmann::json to_json(const CellPart& p);

/// The inverses of to_json, strict (json_reader.hpp; the defaults of older documents above).
CellPartSpec cell_part_spec_from_json(const JsonReader& j);
HardReference hard_reference_from_json(const JsonReader& j);
TcCheck tc_check_from_json(const JsonReader& j);
HardRung hard_rung_from_json(const JsonReader& j);
Rung rung_from_json(const JsonReader& j);
CrosscheckCase crosscheck_case_from_json(const JsonReader& j);
CellPart cell_part_from_json(const JsonReader& j);
/// The same from a document; \a source names it in errors.
CrosscheckCase crosscheck_case_from_json(const nlohmann::json& j, const std::string& source);
CellPart cell_part_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace granflow::crosscheck
