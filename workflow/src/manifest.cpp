#include "granflow/workflow/manifest.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <utility>

#include "granflow/engine/material.hpp"
#include "granflow/engine/protocols.hpp"
#include "granflow/engine/reversal.hpp"
#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/execute.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

const SchemaKey* find_key(const std::string& schema_pointer) {
  for (const SchemaKey& k : manifest_schema())
    if (k.pointer == schema_pointer) return &k;
  return nullptr;
}

/// Names allowed directly below an object pointer, for "allowed here" messages.
std::string children_of(const std::string& parent) {
  std::string out;
  for (const SchemaKey& k : manifest_schema()) {
    if (k.pointer.size() <= parent.size() + 1 ||
        k.pointer.compare(0, parent.size() + 1, parent + "/") != 0)
      continue;
    const std::string rest = k.pointer.substr(parent.size() + 1);
    if (rest.find('/') != std::string::npos || rest == "*") continue;
    out += (out.empty() ? "" : ", ") + rest;
  }
  return out;
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// "a number > 0 and <= 1, in d"-style description of what a key allows.
std::string allowed(const SchemaKey& k) {
  std::string text = k.type == "integer"  ? "an integer"
                     : k.type == "number" ? "a number"
                                          : "a " + k.type;
  if (k.type == "integer" || k.type == "number") {
    if (k.min > -1e299) text += std::string(k.min_exclusive ? " > " : " >= ") + number_text(k.min);
    if (k.max < 1e299) text += (k.min > -1e299 ? " and <= " : " <= ") + number_text(k.max);
  }
  if (k.type == "array" && k.max < 1e299)
    text += " of " + number_text(k.min) + " to " + number_text(k.max) + " elements";
  if (!k.choices.empty()) text += ": one of " + k.choices;
  if (k.pattern == "name")
    text += " of letters, digits, '_', '.', '-' (1 to 64, not starting with '.' or '-')";
  if (k.pattern == "diameters") text += " like uniform:0.5:1.5, mono, binary:1:1.4:0.5";
  if (!k.unit.empty()) text += ", in " + k.unit;
  return text;
}

class Validator {
 public:
  explicit Validator(std::string source) : source_(std::move(source)) {}

  void walk(const json& v, const std::string& real, const std::string& schema) {
    const SchemaKey* k = find_key(schema.empty() ? "/" : schema);
    if (!schema.empty()) {
      if (!k)
        fail(real,
             "unknown key; allowed in " + parent(real) + ": " + children_of(parent_schema(schema)));
      check(v, *k, real);
    }
    // The keys of /variants/*/set and /sweep are JSON pointers into the manifest, checked by
    // applying them (apply_variant).
    if (schema == "/variants/*/set" || schema == "/sweep") return;
    if (v.is_object()) {
      for (const SchemaKey& key : manifest_schema()) {  // required keys present?
        if (!key.required || parent_schema(key.pointer) != schema) continue;
        const std::string name = key.pointer.substr(schema.size() + 1);
        if (!v.contains(name))
          fail(real + "/" + name, "required key missing; it is " + allowed(key) + ": " + key.doc);
      }
      for (const auto& [name, child] : v.items())
        walk(child, real + "/" + name, schema + "/" + name);
    } else if (v.is_array()) {
      for (std::size_t i = 0; i < v.size(); ++i)
        walk(v[i], real + "/" + std::to_string(i), schema + "/*");
    }
  }

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw InputError(source_ + ": " + pointer + ": " + what);
  }

 private:
  static std::string parent(const std::string& p) {
    const auto cut = p.rfind('/');
    return cut == 0 ? "the top level" : p.substr(0, cut);
  }
  static std::string parent_schema(const std::string& p) { return p.substr(0, p.rfind('/')); }

  void check(const json& v, const SchemaKey& k, const std::string& real) const {
    const std::string got = v.dump();
    const bool ok_type =
        (k.type == "integer" && v.is_number_integer()) || (k.type == "number" && v.is_number()) ||
        (k.type == "string" && v.is_string()) || (k.type == "boolean" && v.is_boolean()) ||
        (k.type == "object" && v.is_object()) || (k.type == "array" && v.is_array());
    if (!ok_type) fail(real, got.substr(0, 40) + " has the wrong type; allowed: " + allowed(k));
    if (v.is_number()) {
      const double x = v.get<double>();
      const bool low = k.min_exclusive ? !(x > k.min) : !(x >= k.min);
      if (!std::isfinite(x) || low || !(x <= k.max))
        fail(real, got + " is out of range; allowed: " + allowed(k));
    }
    if (v.is_array() &&
        (static_cast<double>(v.size()) < k.min || static_cast<double>(v.size()) > k.max))
      fail(real, std::to_string(v.size()) + " elements; allowed: " + allowed(k));
    if (v.is_string()) {
      const std::string s = v.get<std::string>();
      if (!k.choices.empty() && ("|" + k.choices + "|").find("|" + s + "|") == std::string::npos)
        fail(real, "'" + s + "' is not allowed; allowed: " + allowed(k));
      static const std::regex name("[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}");
      if (k.pattern == "name" && !std::regex_match(s, name))
        fail(real, "'" + s + "' is not a name; allowed: " + allowed(k));
      if (k.pattern == "diameters") {
        try {
          DiameterDistribution::parse(s, "diameters");
        } catch (const InputError& e) {
          fail(real, e.what());
        }
      }
    }
  }

  std::string source_;
};

/// Fills in the defaults of every optional key whose parent is present.
void fill_defaults(json& doc) {
  for (const SchemaKey& k : manifest_schema()) {
    if (k.fallback.empty()) continue;
    // Expand '*' over array elements.
    std::vector<std::string> parents{""};
    std::string rest = k.pointer.substr(0, k.pointer.rfind('/'));
    std::vector<std::string> segments;
    for (std::size_t pos = 1; pos <= rest.size();) {
      const std::size_t next = rest.find('/', pos);
      segments.push_back(
          rest.substr(pos, next == std::string::npos ? std::string::npos : next - pos));
      if (next == std::string::npos) break;
      pos = next + 1;
    }
    for (const std::string& seg : segments) {
      std::vector<std::string> expanded;
      for (const std::string& p : parents) {
        const json::json_pointer ptr(p);
        if (!doc.contains(ptr)) continue;
        if (seg == "*") {
          for (std::size_t i = 0; i < doc.at(ptr).size(); ++i)
            expanded.push_back(p + "/" + std::to_string(i));
        } else {
          expanded.push_back(p + "/" + seg);
        }
      }
      parents.swap(expanded);
    }
    const std::string name = k.pointer.substr(k.pointer.rfind('/') + 1);
    for (const std::string& p : parents) {
      const json::json_pointer ptr(p);
      if (!doc.contains(ptr) || !doc.at(ptr).is_object()) continue;
      json& parent = doc.at(ptr);
      if (!parent.contains(name)) parent[name] = json::parse(k.fallback);
    }
  }
}

}  // namespace

std::vector<double> SamplingSpec::times(double half_period) const {
  const double end = last > 0.0 ? last : half_period;
  std::vector<double> t(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double f = count > 1 ? static_cast<double>(k) / static_cast<double>(count - 1) : 0.0;
    t[k] = spacing == "log" ? first * std::pow(end / first, f) : first + (end - first) * f;
  }
  return t;
}

double Study::stiffness_for(double pressure) const {
  if (stiffness_number <= 0.0) return material.stiffness;
  return stiffness_number * (reference_pressure > 0.0 ? reference_pressure : pressure);
}

namespace {

Study study_of(json doc, const std::string& source) {
  Validator v(source);
  if (!doc.is_object()) v.fail("/", "the manifest must be a JSON object");
  if (doc.contains("schema") && doc["schema"].is_number_integer() &&
      doc["schema"].get<int>() != kManifestSchema)
    v.fail("/schema", "version " + doc["schema"].dump() +
                          " is not supported; this granflow reads schema " +
                          std::to_string(kManifestSchema));
  v.walk(doc, "", "");
  const bool has_kn = doc.contains("material") && doc["material"].contains("kn");
  const bool has_number = doc.contains("material") && doc["material"].contains("stiffness_number");
  if (has_kn && has_number)
    v.fail("/material/kn", "excludes /material/stiffness_number; give one (docs/manifest.md)");
  if (has_kn && doc["material"].contains("reference_pressure"))
    v.fail("/material/reference_pressure",
           "goes with /material/stiffness_number, not with /material/kn");
  if (!doc.contains("cells") && !doc.contains("crosscheck"))
    v.fail("/cells",
           "required key missing: a study needs cells (with /state_points) or a "
           "/crosscheck");
  if (doc.contains("state_points") && !doc.contains("cells"))
    v.fail("/cells", "required key missing: /state_points needs /cells");
  if (doc.contains("cells") && !doc.contains("state_points"))
    for (std::size_t i = 0; i < doc["cells"].size(); ++i)
      if (!doc["cells"][i].contains("state_points"))
        v.fail("/state_points", "required key missing: cell " + std::to_string(i) +
                                    " has no /cells/" + std::to_string(i) +
                                    "/state_points of its own");
  fill_defaults(doc);
  if (has_kn) doc["material"].erase("stiffness_number");

  Study s;
  s.canonical = doc;
  s.name = doc["study"].get<std::string>();
  s.title = doc["title"].get<std::string>();
  s.seed = doc["seed"].get<std::uint64_t>();
  std::set<std::string> names;
  const std::size_t cell_count = doc.contains("cells") ? doc["cells"].size() : 0;
  for (std::size_t i = 0; i < cell_count; ++i) {
    const json& c = doc["cells"][i];
    CellSpec cell;
    cell.name = c["name"].get<std::string>();
    if (!names.insert(cell.name).second)
      v.fail("/cells/" + std::to_string(i) + "/name", "'" + cell.name + "' appears twice");
    cell.flowing = c["N"].get<std::size_t>();
    cell.length = c["L"].get<double>();
    cell.wall_thickness = c["W"].get<double>();
    cell.walls = c["walls"].get<std::string>();
    cell.diameters = DiameterDistribution::parse(c["diameters"].get<std::string>(), "diameters");
    cell.initial_phi = c["initial_phi"].get<double>();
    const double d_max = cell.diameters.max_diameter();
    const double height = static_cast<double>(cell.flowing) * cell.diameters.mean_area() /
                          (cell.initial_phi * cell.length);
    if (cell.length <= 3.0 * d_max)
      v.fail("/cells/" + std::to_string(i) + "/L",
             "the cell must be longer than three largest diameters");
    if (height < 4.0 * d_max)
      v.fail(
          "/cells/" + std::to_string(i) + "/N",
          "the cell cannot hold a flowing region: N disks at initial_phi fill a height of only " +
              number_text(height) + " d (at least 4 largest diameters)");
    if (cell.wall_thickness < 0.5 * d_max)
      v.fail("/cells/" + std::to_string(i) + "/W",
             "walls thinner than half the largest diameter let grains through");
    s.cells.push_back(cell);
  }
  // The state points of one set (/state_points, or its steady_only): by P_e, or by target
  // phi_G with one preparation pressure each (or /protocol/prepare_pressure for all).
  auto read_points = [&](const json& sp, const std::string& key, std::vector<double>& pressures,
                         std::vector<double>& targets, bool steady_only) {
    if (!sp.contains("P_e") && !sp.contains("phi_G"))
      v.fail(key + "/P_e", "required key missing: give P_e or phi_G (or both)" +
                               std::string(steady_only ? "" : ", or only steady_only"));
    if (sp.contains("P_e"))
      for (const json& p : sp["P_e"]) pressures.push_back(p.get<double>());
    if (sp.contains("phi_G")) {
      for (const json& p : sp["phi_G"]) targets.push_back(p.get<double>());
      if (pressures.empty())
        pressures.assign(targets.size(), doc["protocol"]["prepare_pressure"].get<double>());
      if (pressures.size() != targets.size())
        v.fail(key + "/P_e", std::to_string(pressures.size()) + " values for " +
                                 std::to_string(targets.size()) + " targets in " + key +
                                 "/phi_G; allowed: one per target");
    }
  };
  // One set of state points (/state_points or a cell's own), with its steady-only ones; no
  // two of them may share a label (a steady-only one included).
  auto read_set = [&](const json& sp, const std::string& key) {
    StatePointSet set;
    // A study (or variant) of steady-only state points has none of its own.
    if (!sp.contains("steady_only") || sp.contains("P_e") || sp.contains("phi_G"))
      read_points(sp, key, set.pressures, set.target_phis, false);
    if (sp.contains("steady_only"))
      read_points(sp["steady_only"], key + "/steady_only", set.steady_pressures,
                  set.steady_target_phis, true);
    std::vector<std::pair<std::string, double>> seen;
    auto check_repeats = [&](const std::vector<double>& pressures,
                             const std::vector<double>& targets, const std::string& at) {
      const bool by_target = !targets.empty();
      const std::vector<double>& points = by_target ? targets : pressures;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const std::pair<std::string, double> label{by_target ? "phi_G" : "P_e", points[i]};
        if (std::find(seen.begin(), seen.end(), label) != seen.end())
          v.fail(at + (by_target ? "/phi_G/" : "/P_e/") + std::to_string(i),
                 "repeats a state point");
        seen.push_back(label);
      }
    };
    check_repeats(set.pressures, set.target_phis, key);
    check_repeats(set.steady_pressures, set.steady_target_phis, key + "/steady_only");
    return set;
  };
  if (doc.contains("state_points")) s.points = read_set(doc["state_points"], "/state_points");
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    const json& c = doc["cells"][i];
    s.cells[i].points =
        c.contains("state_points")
            ? read_set(c["state_points"], "/cells/" + std::to_string(i) + "/state_points")
            : s.points;
  }
  const json& m = doc["material"];
  s.stiffness_number = has_kn ? 0.0 : m["stiffness_number"].get<double>();
  s.reference_pressure =
      m.contains("reference_pressure") ? m["reference_pressure"].get<double>() : 0.0;
  s.material.stiffness = has_kn ? m["kn"].get<double>() : 0.0;
  s.material.stiffness_ratio = m["kt_ratio"].get<double>();
  s.material.restitution = m["restitution"].get<double>();
  s.material.damping = parse_damping(m["damping"].get<std::string>(), "/material/damping");
  s.material.friction = m["friction"].get<double>();
  s.material.tangential_damping = m["tangential_damping"].get<double>();
  s.material.dt_fraction = m["dt_fraction"].get<double>();
  // A time step too large for the stiffness: the lightest pair's collision must last 5 steps.
  for (const CellSpec& cell : s.cells) {
    const double lightest =
        cell.diameters.kind == DiameterDistribution::Kind::kMono
            ? 1.0
            : cell.diameters.lo * cell.diameters.lo / cell.diameters.mean_square();
    Material probe = s.material;
    probe.stiffness =
        s.stiffness_for(cell.points.pressures.empty() ? cell.points.steady_pressures.front()
                                                      : cell.points.pressures.front());
    const ContactModel model = ContactModel::make(probe);
    if (model.dt > 0.2 * model.pair_collision_time(0.5 * lightest))
      v.fail("/material/dt_fraction", number_text(s.material.dt_fraction) +
                                          " is too large for the lightest grains of cell " +
                                          cell.name +
                                          ": their collisions would last fewer than 5 steps");
  }
  const json& pr = doc["protocol"];
  s.protocol.prepare_strain = pr["prepare_strain"].get<double>();
  s.protocol.wall_speed_limit = pr["wall_speed_limit"].get<double>();
  s.protocol.steady_strain = pr["steady_strain"].get<double>();
  s.protocol.steady_only_strain = pr["steady_only_strain"].get<double>();
  s.protocol.half_period = pr["half_period"].get<double>();
  s.protocol.cycles = pr["cycles"].get<std::size_t>();
  s.protocol.cycles_per_chunk = pr["cycles_per_chunk"].get<std::size_t>();
  s.protocol.replicas = pr["replicas"].get<std::size_t>();
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    const json& c = doc["cells"][i];
    const json own = c.contains("protocol") ? c["protocol"] : json::object();
    CellSpec& cell = s.cells[i];
    cell.half_period = own.value("half_period", s.protocol.half_period);
    cell.cycles = own.value("cycles", s.protocol.cycles);
    cell.cycles_per_chunk = own.value("cycles_per_chunk", s.protocol.cycles_per_chunk);
  }
  s.protocol.phi_tolerance = pr["phi_G_tolerance"].get<double>();
  s.protocol.gap_speed = pr["gap_speed"].get<double>();
  const json& sa = doc["sampling"];
  s.sampling.first = sa["first"].get<double>();
  s.sampling.last = sa["last"].get<double>();
  s.sampling.count = sa["count"].get<std::size_t>();
  s.sampling.spacing = sa["spacing"].get<std::string>();
  s.sampling.bins = sa["bins"].get<std::size_t>();
  // The pointer of a cell's half period: its own key, or /protocol's.
  auto half_period_key = [&](std::size_t i) {
    const json& c = doc["cells"][i];
    return c.contains("protocol") && c["protocol"].contains("half_period")
               ? "/cells/" + std::to_string(i) + "/protocol/half_period"
               : std::string("/protocol/half_period");
  };
  // Each cell's half period against the sampling (a study without cells: /protocol's).
  std::vector<std::pair<double, std::string>> halves;
  for (std::size_t i = 0; i < s.cells.size(); ++i)
    halves.emplace_back(s.cells[i].half_period, half_period_key(i));
  if (halves.empty()) halves.emplace_back(s.protocol.half_period, "/protocol/half_period");
  for (const auto& [half, key] : halves) {
    const double last = s.sampling.last > 0.0 ? s.sampling.last : half;
    if (last > half)
      v.fail(key, number_text(half) +
                      " is shorter than the sampling, which lasts until /sampling/last = " +
                      number_text(last));
    if (s.sampling.first >= last)
      v.fail("/sampling/first", "must come before the last sample time " + number_text(last));
  }
  // What the steady and reversal tasks check against the time step of each state point
  // (shear rate 1): refused here, not in the middle of `make`.
  {
    ReversalSpec reversal;
    reversal.bins = s.sampling.bins;
    auto check_steps = [&](double pe, bool steady_only, const std::string& half_key) {
      Material probe = s.material;
      probe.stiffness = s.stiffness_for(pe);
      const std::string at = " (at P_e = " + number_text(pe) + ")";
      try {  // k_n from the stiffness number: the material's range (the prepare task's check)
        rule_of(material_rules(), "stiffness").check(probe.stiffness);
      } catch (const InputError& e) {
        v.fail("/material/stiffness_number", e.what() + at);
      }
      const double dt = ContactModel::make(probe).dt;
      try {
        steady_shear_spec(steady_only ? s.protocol.steady_only_strain : s.protocol.steady_strain,
                          s.sampling.bins)
            .validate(1.0, dt);
      } catch (const InputError& e) {
        v.fail(steady_only ? "/protocol/steady_only_strain" : "/protocol/steady_strain",
               e.what() + at);
      }
      if (steady_only) return;
      try {
        reversal.validate(1.0, dt);
      } catch (const InputError& e) {
        v.fail(half_key, e.what() + at);
      }
    };
    for (std::size_t i = 0; i < s.cells.size(); ++i) {
      const CellSpec& cell = s.cells[i];
      reversal.half_period = cell.half_period;
      reversal.times = s.sampling.times(cell.half_period);
      for (double pe : cell.points.pressures) check_steps(pe, false, half_period_key(i));
      for (double pe : cell.points.steady_pressures) check_steps(pe, true, half_period_key(i));
    }
  }
  s.analysis = doc["analysis"];
  const json& range = s.analysis["phi_G_range"];
  if (!(range[0].get<double>() < range[1].get<double>()))
    v.fail("/analysis/phi_G_range",
           range.dump() + " is empty; allowed: [low, high] with low < high");
  s.report = doc["report"];
  if (doc.contains("crosscheck")) s.crosscheck = doc["crosscheck"];
  return s;
}

/// Where a variant may change the manifest: what defines the simulations and the analysis.
bool variable_pointer(const std::string& p) {
  for (const char* prefix :
       {"/material/", "/protocol/", "/cells/", "/state_points/", "/sampling/", "/analysis/"})
    if (p.rfind(prefix, 0) == 0) return true;
  return p == "/seed";
}

/// The manifest \a doc with a variant's settings applied ("/cells/*/..." to every cell).
json apply_variant(json doc, const json& set, const std::string& where, const Validator& v) {
  for (const auto& [pointer, value] : set.items()) {
    const std::string& at = where;
    if (pointer.empty() || pointer[0] != '/' || !variable_pointer(pointer))
      v.fail(at, "'" + pointer +
                     "' cannot vary; allowed: JSON pointers below /material, /protocol, "
                     "/cells, /state_points, /sampling, /analysis, or /seed");
    std::vector<std::string> targets{pointer};
    const auto star = pointer.find("/*/");
    if (star != std::string::npos) {
      targets.clear();
      const std::string array = pointer.substr(0, star);
      const json::json_pointer ap(array);
      const std::size_t n = doc.contains(ap) && doc.at(ap).is_array() ? doc.at(ap).size() : 0;
      for (std::size_t i = 0; i < n; ++i)
        targets.push_back(array + "/" + std::to_string(i) + pointer.substr(star + 2));
    }
    for (const std::string& t : targets) {
      try {
        const json::json_pointer ptr(t);
        if (value.is_null()) {
          if (doc.contains(ptr) && doc.at(ptr.parent_pointer()).is_object())
            doc.at(ptr.parent_pointer()).erase(ptr.back());
        } else {
          doc[ptr] = value;
        }
      } catch (const json::exception&) {  // not a pointer, or through a number or a string
        v.fail(at, "'" + pointer + "' is not a JSON pointer to a key of this manifest");
      }
    }
  }
  return doc;
}

/// "stiffness_number-1e5" for one axis value of a sweep.
std::string axis_name(const std::string& pointer, const json& value) {
  std::string name = pointer.substr(pointer.rfind('/') + 1) + "-";
  if (value.is_number()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", value.get<double>());
    for (const char* c = buf; *c; ++c)
      if (*c != '+') name += *c;
  } else {
    name += value.is_string() ? value.get<std::string>() : value.dump();
  }
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
  return name;
}

}  // namespace

std::size_t json_depth(const json& doc) {
  std::size_t deepest = 0;
  std::vector<std::pair<const json*, std::size_t>> todo{{&doc, 0}};
  while (!todo.empty()) {
    const auto [node, depth] = todo.back();
    todo.pop_back();
    deepest = std::max(deepest, depth);
    if (node->is_structured())
      for (const json& child : *node) todo.emplace_back(&child, depth + 1);
  }
  return deepest;
}

std::size_t task_count(const Study& study) {
  std::size_t n = 1 + (study.crosscheck.is_null() ? 0 : study.crosscheck["parts"].size());
  std::vector<const Study*> runs{&study};
  for (const Study& v : study.variants) runs.push_back(&v);
  for (const Study* s : runs) {
    const ProtocolSpec& p = s->protocol;
    // Saturating: a study this large is refused anyway.
    double total = 0.0;
    for (const CellSpec& c : s->cells) {
      const std::size_t chunks = (c.cycles + c.cycles_per_chunk - 1) / c.cycles_per_chunk;
      const double per_point = 3.0 + static_cast<double>(chunks) * static_cast<double>(p.replicas);
      total += 1.0 + static_cast<double>(c.points.pressures.size()) * per_point +
               3.0 * static_cast<double>(c.points.steady_pressures.size());
    }
    n += total > 1e15 ? static_cast<std::size_t>(1e15) : static_cast<std::size_t>(total);
  }
  return n;
}

json parse_user_json(const std::string& text, const std::string& source) {
  // The parser's callback sees every object open and close and every key, in order: one
  // set of keys per open object; the depth is checked as the document is read.
  std::vector<std::set<std::string>> open;
  std::string repeated;
  int deepest = 0;
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    deepest = std::max(deepest, depth);
    if (depth > static_cast<int>(kMaxJsonDepth)) throw InputError("too deep");
    if (event == json::parse_event_t::object_start) open.emplace_back();
    if (event == json::parse_event_t::object_end && !open.empty()) open.pop_back();
    if (event == json::parse_event_t::key && !open.empty() &&
        !open.back().insert(parsed.get<std::string>()).second && repeated.empty())
      repeated = parsed.get<std::string>();
    return true;
  };
  json doc;
  try {
    doc = json::parse(text, check, true, /*ignore_comments=*/true);
  } catch (const InputError&) {
    throw InputError(source + ": nested more than " + std::to_string(kMaxJsonDepth) +
                     " levels deep; allowed: at most " + std::to_string(kMaxJsonDepth));
  } catch (const json::exception& e) {  // parse errors, and numbers beyond a double
    throw InputError(source + ": not valid JSON (comments are allowed): " + e.what());
  }
  if (!repeated.empty())
    throw InputError(source + ": the key \"" + repeated +
                     "\" appears twice in one object; allowed: each key once");
  if (json_depth(doc) > kMaxJsonDepth)
    throw InputError(source + ": nested " + std::to_string(json_depth(doc)) +
                     " levels deep; allowed: at most " + std::to_string(kMaxJsonDepth));
  return doc;
}

Study parse_manifest(const std::string& text, const std::string& source) {
  const json doc = parse_user_json(text, source);
  Study s = study_of(doc, source);
  // Variants: the manifest with each one's settings, validated as a manifest of its own.
  std::vector<std::pair<std::string, json>> variants;
  const Validator v(source);
  if (doc.contains("variants"))
    for (std::size_t i = 0; i < doc["variants"].size(); ++i)
      variants.emplace_back(doc["variants"][i]["name"].get<std::string>(),
                            doc["variants"][i]["set"]);
  if (doc.contains("sweep")) {
    std::vector<std::pair<std::string, json>> grid{{"", json::object()}};
    for (const auto& [pointer, values] : doc["sweep"].items()) {
      if (!values.is_array() || values.empty())
        v.fail("/sweep/" + pointer, "must be a non-empty array of values");
      if (grid.size() * values.size() > 256)  // before the grid is made
        v.fail("/sweep", "more than 256 variants; allowed: at most 256");
      std::vector<std::pair<std::string, json>> next;
      for (const auto& [name, set] : grid)
        for (const json& value : values) {
          json more = set;
          more[pointer] = value;
          next.emplace_back(name + (name.empty() ? "" : "_") + axis_name(pointer, value), more);
        }
      grid.swap(next);
    }
    for (auto& [name, set] : grid) variants.emplace_back(name.size() > 64 ? "" : name, set);
  }
  if (variants.size() > 256)
    v.fail(doc.contains("sweep") ? "/sweep" : "/variants",
           std::to_string(variants.size()) + " variants; allowed: at most 256");
  std::set<std::string> names{"default"};
  for (std::size_t i = 0; i < variants.size(); ++i) {
    auto& [name, set] = variants[i];
    if (name.empty()) name = "variant-" + std::to_string(i);
    const std::string where = i < (doc.contains("variants") ? doc["variants"].size() : 0)
                                  ? "/variants/" + std::to_string(i)
                                  : "/sweep";
    if (!names.insert(name).second)
      v.fail(where + "/name", "'" + name + "' names two variants (or is \"default\")");
    json vdoc = doc;
    vdoc.erase("variants");
    vdoc.erase("sweep");
    vdoc = apply_variant(vdoc, set, where + "/set", v);
    Study vs = study_of(vdoc, source + ": variant '" + name + "' (" + where + "/set)");
    vs.variant = name;
    vs.variant_set = set;
    s.variants.push_back(std::move(vs));
  }
  if (s.report.contains("ladder")) {  // its rungs are the study's variants
    std::string allowed;
    for (const std::string& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
    std::set<std::string> seen;
    const json& ladder = s.report["ladder"];
    for (std::size_t k = 0; k < ladder.size(); ++k) {
      const std::string rung = ladder[k].get<std::string>();
      if (!names.count(rung))
        v.fail("/report/ladder/" + std::to_string(k),
               "'" + rung + "' is not a variant of the study; allowed: " + allowed);
      if (!seen.insert(rung).second)
        v.fail("/report/ladder/" + std::to_string(k), "'" + rung + "' is on the ladder twice");
    }
  }
  const std::size_t tasks = task_count(s);
  if (tasks > kMaxTasks)
    v.fail("/protocol", "the study would have " + std::to_string(tasks) +
                            " tasks; allowed: at most " + std::to_string(kMaxTasks) +
                            " (more cycles per chunk, fewer state points or variants)");
  return s;
}

Study load_manifest(const std::string& path) {
  Study s = parse_manifest(read_file(path), path);
  // /report/discussion: the file's text travels in the report options, so editing it reruns
  // the report task (and nothing else).
  const std::string name = s.report["discussion"].get<std::string>();
  if (!name.empty()) {
    namespace fs = std::filesystem;
    // Confined to the manifest's folder (symbolic links resolved): a manifest cannot publish
    // a file from elsewhere (/etc/passwd) into its report.
    std::error_code ec;
    const fs::path base = fs::weakly_canonical(fs::absolute(fs::path(path)).parent_path(), ec);
    const fs::path file = fs::weakly_canonical(base / name, ec);
    const fs::path rel = file.lexically_relative(base);
    if (fs::path(name).is_absolute() || ec || rel.empty() || *rel.begin() == "..")
      throw InputError(path + ": /report/discussion: '" + name +
                       "' is outside the manifest's folder; allowed: a file in it or below it");
    if (!fs::is_regular_file(file))
      throw InputError(path + ": /report/discussion: no such file " + file.string() +
                       " (a Markdown file, relative to the manifest)");
    s.report["discussion_text"] = read_file(file.string());
  }
  return s;
}

}  // namespace granflow::workflow
