#pragma once
/// \file manifest.hpp
/// Study manifests: JSON (comments allowed) with a schema version. Every key has a type, a
/// unit, a default and an allowed range in one table (`manifest_schema()`), which both the
/// validator and the reference page docs/manifest.md follow (a test keeps them in step).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/engine/material.hpp"
#include "granflow/geometry/diameters.hpp"

namespace granflow::workflow {

/// The manifest schema version this code reads.
inline constexpr int kManifestSchema = 1;

/// One key of the schema. Pointers use `*` for "every element of an array".
struct SchemaKey {
  std::string pointer;   ///< JSON pointer, e.g. /material/restitution or /cells/*/N
  std::string type;      ///< integer | number | string | boolean | object | array
  std::string unit;      ///< unit in granflow units (docs/units.md), or "" if dimensionless
  std::string fallback;  ///< default as JSON text, "" if required or none
  double min = -1e300;   ///< smallest allowed value (numbers, integers; array lengths)
  double max = 1e300;    ///< largest allowed value
  bool min_exclusive = false;
  std::string choices;  ///< allowed strings, "a|b|c" ("" = any, see `pattern`)
  std::string pattern;  ///< for strings: "name" = [A-Za-z0-9_.-]{1,64}; "diameters"
  std::string doc;      ///< one line for docs/manifest.md
  bool required = false;
};
const std::vector<SchemaKey>& manifest_schema();

/// The state points of a cell: reversal ones by P_e or by target phi_G (one P_e each),
/// and steady-only ones (/state_points/steady_only) by the same rules: only prepared and
/// sheared steadily, their steady values enter the fits of mu(I), phi(I) and phi_G(I_G),
/// not the tau laws.
struct StatePointSet {
  std::vector<double> pressures;    ///< P_e of the reversal state points, in m_p gamma_w^2
  std::vector<double> target_phis;  ///< their target phi_G (empty: placed by P_e alone)
  std::vector<double> steady_pressures, steady_target_phis;  ///< the steady-only ones
  bool operator==(const StatePointSet&) const = default;
};

/// A cell height of the study (the paper's H1: N = 800, L = 45).
struct CellSpec {
  std::string name;
  std::size_t flowing = 800;       ///< N
  double length = 45.0;            ///< L, in d
  double wall_thickness = 1.5;     ///< W, in d
  std::string walls = "bulk";      ///< wall model: deposit | bulk (engine/protocols.hpp)
  DiameterDistribution diameters;  ///< uniform [0.5, 1.5] d by default
  double initial_phi = 0.45;       ///< area fraction of the random start
  /// Its state points: /cells/*/state_points if it has them, else the study's.
  StatePointSet points;
  /// Its reversal protocol: /cells/*/protocol's keys where given, else /protocol's (the
  /// paper's rule, a half period above 10 tau_2, is per cell: tau_2 grows with H).
  double half_period = 20.0;         ///< strain between reversals
  std::size_t cycles = 10;           ///< reversal cycles per state point
  std::size_t cycles_per_chunk = 5;  ///< cycles per reversal task
};

/// Times after each reversal at which profiles are sampled, in 1/gamma_w (strain).
struct SamplingSpec {
  double first = 0.01;
  double last = 0.0;  ///< 0: the half period
  std::size_t count = 40;
  std::string spacing = "log";  ///< log | linear
  std::size_t bins = 0;         ///< y-bins over H (0: about one per d)
  /// The sample times, increasing, after \a half_period has resolved `last`.
  std::vector<double> times(double half_period) const;
};

struct ProtocolSpec {
  double prepare_strain = 30.0;       ///< strain of the preparation under P_e
  double wall_speed_limit = 2.0;      ///< cap on the compressing wall's speed, in d gamma_w
  double steady_strain = 20.0;        ///< constant-volume shear before the first reversal
  double steady_only_strain = 100.0;  ///< constant-volume shear of a steady-only state point
  double half_period = 20.0;          ///< strain between reversals
  std::size_t cycles = 10;            ///< reversal cycles per state point (two half periods each)
  std::size_t cycles_per_chunk = 5;
  std::size_t replicas = 1;     ///< independent replicas per state point (own seeds)
  double phi_tolerance = 2e-4;  ///< of a target phi_G after the gap phase
  double gap_speed = 0.02;      ///< of the wall moving to a target gap, in d gamma_w
};

/// The immutable study description built from a manifest.
struct Study {
  std::string name;
  std::string title;
  std::uint64_t seed = 1;
  std::vector<CellSpec> cells;
  /// /state_points: those of every cell without its own (each cell's are in CellSpec).
  StatePointSet points;
  Material material;                ///< stiffness resolved per state point by `stiffness_for`
  double stiffness_number = 0.0;    ///< k_n / (P d) if the manifest gives it (0 if k_n given)
  double reference_pressure = 0.0;  ///< P of the stiffness number (0: each state point's P_e)
  ProtocolSpec protocol;
  SamplingSpec sampling;
  nlohmann::json analysis;    ///< analysis options (validated, with defaults)
  nlohmann::json report;      ///< report options (validated, with defaults)
  nlohmann::json crosscheck;  ///< the stiff-limit cross-check (with defaults); null if none
  nlohmann::json canonical;   ///< the whole manifest with defaults filled in
  /// The variants (/variants and /sweep), each the whole study with its settings applied;
  /// the study itself is the variant "default". Empty: no variants.
  std::vector<Study> variants;
  std::string variant;         ///< this variant's name ("" for the study itself)
  nlohmann::json variant_set;  ///< what it changes: JSON pointer -> value

  /// k_n for a state point of imposed stress \a pressure, in m_p gamma_w^2.
  double stiffness_for(double pressure) const;
};

/// Nesting depth of \a doc (a scalar: 0), computed without recursion.
std::size_t json_depth(const nlohmann::json& doc);
/// The deepest nesting a manifest or profile may have (ours need 4): deeper documents are
/// refused before anything recurses over them (a dump of a 1e5-deep title overflowed the
/// stack).
inline constexpr std::size_t kMaxJsonDepth = 32;

/// Parses a user's JSON document (a manifest, a Slurm profile): comments allowed; refused
/// with an InputError naming \a source when it is not JSON, nests deeper than kMaxJsonDepth
/// or repeats a key within one object (nlohmann would keep the last one silently).
nlohmann::json parse_user_json(const std::string& text, const std::string& source);

/// The number of tasks the study's graph will have (before sharing between variants), and
/// the most a manifest may ask for: beyond it parse_manifest refuses the study.
std::size_t task_count(const Study& study);
inline constexpr std::size_t kMaxTasks = 100000;

/// Parses and validates a manifest. Unknown keys, wrong types, values out of range and
/// impossible combinations throw InputError naming the JSON pointer and what is allowed.
Study parse_manifest(const std::string& text, const std::string& source);
Study load_manifest(const std::string& path);

}  // namespace granflow::workflow

namespace granflow::workflow {
/// The schema as a Markdown table (docs/manifest.md holds exactly this between its markers).
std::string schema_markdown();
}  // namespace granflow::workflow
