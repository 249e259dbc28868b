// granflow's Python module (docs/python.md): configurations, the preparation, steady shear
// and reversal cycles of the CLI, with results as dicts and NumPy arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <set>
#include <string>

#include "granflow/engine/protocols.hpp"
#include "granflow/engine/reversal.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"

namespace py = pybind11;
using json = nlohmann::json;

namespace granflow {
namespace {

py::array_t<double> array_of(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// JSON as Python: objects dicts, arrays of numbers NumPy arrays, other arrays lists.
py::object to_python(const json& j) {
  switch (j.type()) {
    case json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    case json::value_t::array: {
      bool numbers = !j.empty();
      for (const json& v : j) numbers = numbers && v.is_number();
      if (numbers) return array_of(j.get<std::vector<double>>());
      py::list l;
      for (const json& v : j) l.append(to_python(v));
      return l;
    }
    case json::value_t::string:
      return py::str(j.get<std::string>());
    case json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return py::int_(j.get<long long>());
    case json::value_t::number_float:
      return py::float_(j.get<double>());
    default:
      return py::none();
  }
}

/// Keyword options, checked against what is allowed (a misspelt key is an error naming it).
class Options {
 public:
  Options(const py::kwargs& kw, std::set<std::string> allowed, std::string where)
      : allowed_(std::move(allowed)), where_(std::move(where)) {
    for (const auto& [k, v] : kw) {
      const std::string key = py::str(k);
      if (!allowed_.count(key)) {
        std::string list;
        for (const std::string& a : allowed_) list += (list.empty() ? "" : ", ") + a;
        throw InputError(where_ + ": unknown option '" + key + "'; allowed: " + list);
      }
      values_[key] = py::reinterpret_borrow<py::object>(v);
    }
  }
  bool has(const std::string& k) const { return values_.count(k) > 0; }
  template <typename T>
  T get(const std::string& k, T fallback) const {
    if (!has(k)) return fallback;
    try {
      return values_.at(k).cast<T>();
    } catch (const py::cast_error&) {
      throw InputError(where_ + ": option '" + k + "' has the wrong type");
    }
  }

 private:
  std::set<std::string> allowed_;
  std::string where_;
  std::map<std::string, py::object> values_;
};

const std::set<std::string> kMaterialKeys = {
    "kn",      "stiffness_number", "kt_ratio",           "restitution",
    "damping", "friction",         "tangential_damping", "dt_fraction"};

/// Runs \a check, an InputError prefixed with \a where (the function the keywords went to).
template <typename Check>
void checked(const std::string& where, Check check) {
  try {
    check();
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
}

/// The material options of the CLI (docs/cli.md), as keywords.
Material material_of(const Options& o, Material m, double pressure, const std::string& where) {
  if (o.has("kn") && o.has("stiffness_number"))
    throw InputError(where + ": kn and stiffness_number exclude each other; give one");
  if (o.has("kn")) m.stiffness = o.get<double>("kn", 0.0);
  if (o.has("stiffness_number")) m.stiffness = o.get<double>("stiffness_number", 0.0) * pressure;
  m.stiffness_ratio = o.get<double>("kt_ratio", m.stiffness_ratio);
  m.restitution = o.get<double>("restitution", m.restitution);
  if (o.has("damping"))
    m.damping = parse_damping(o.get<std::string>("damping", ""), where + ": damping");
  m.friction = o.get<double>("friction", m.friction);
  m.tangential_damping = o.get<double>("tangential_damping", m.tangential_damping);
  m.dt_fraction = o.get<double>("dt_fraction", m.dt_fraction);
  if (!(m.stiffness > 0.0))
    throw InputError(where + ": no stiffness: give kn or stiffness_number (with pressure)");
  checked(where, [&] { m.validate(); });
  return m;
}

/// A configuration and what made it.
struct State {
  Configuration config;
  py::dict summary;
};

py::dict arrays(const State& s) {
  const Particles& p = s.config.particles;
  py::dict d;
  d["x"] = array_of(p.x);
  d["y"] = array_of(p.y);
  d["vx"] = array_of(p.vx);
  d["vy"] = array_of(p.vy);
  d["omega"] = array_of(p.omega);
  d["radius"] = array_of(p.radius);
  d["mass"] = array_of(p.mass);
  py::array_t<std::uint32_t> id(static_cast<py::ssize_t>(p.size()));
  py::array_t<int> body(static_cast<py::ssize_t>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    id.mutable_data()[i] = p.id[i];
    body.mutable_data()[i] = static_cast<int>(p.body[i]);
  }
  d["id"] = id;
  d["body"] = body;  // 0 flowing, 1 bottom wall, 2 top wall
  return d;
}

py::dict cell_of(const State& s) {
  const Cell& c = s.config.cell;
  py::dict d;
  d["L"] = c.length;
  d["wall_bottom"] = c.wall_bottom;
  d["wall_top"] = c.wall_top;
  d["W"] = c.wall_thickness;
  d["H"] = c.flow_height();
  d["N"] = s.config.particles.count(Body::kFlowing);
  d["time"] = s.config.time;
  return d;
}

State prepare(const py::kwargs& kw) {
  std::set<std::string> keys = {"n",          "length", "phi",        "wall_thickness",
                                "diameters",  "seed",   "pressure",   "strain",
                                "shear_rate", "walls",  "target_phi", "wall_speed_limit"};
  keys.insert(kMaterialKeys.begin(), kMaterialKeys.end());
  const Options o(kw, keys, "prepare");
  WallCellSpec spec;
  spec.flowing = o.get<std::size_t>("n", 800);
  spec.length = o.get<double>("length", 45.0);
  spec.packing_fraction = o.get<double>("phi", 0.45);
  spec.wall_thickness = o.get<double>("wall_thickness", 1.5);
  spec.diameters =
      DiameterDistribution::parse(o.get<std::string>("diameters", "uniform:0.5:1.5"), "diameters");
  spec.seed = o.get<std::uint64_t>("seed", 1);
  PrepareSpec prep;
  prep.pressure = o.get<double>("pressure", 100.0);
  prep.strain = o.get<double>("strain", 30.0);
  prep.shear_rate = o.get<double>("shear_rate", 1.0);
  prep.wall_speed_limit = o.get<double>("wall_speed_limit", 2.0);
  prep.target_phi = o.get<double>("target_phi", 0.0);
  checked("prepare", [&] { prep.validate(); });
  const Material m = material_of(o, Material{}, prep.pressure, "prepare");
  const WallModel walls = parse_wall_model(o.get<std::string>("walls", "bulk"), "walls");
  State s;
  json summary;
  {
    py::gil_scoped_release release;
    PreparedCell prepared = prepare_wall_cell(spec, m, prep, walls);
    s.config = std::move(prepared.config);
    summary = std::move(prepared.summary);
  }
  s.summary = to_python(summary);
  return s;
}

py::dict shear(State& s, const py::kwargs& kw) {
  std::set<std::string> keys = {"strain", "discard", "shear_rate",
                                "bins",   "blocks",  "sample_every"};
  keys.insert(kMaterialKeys.begin(), kMaterialKeys.end());
  const Options o(kw, keys, "shear");
  Material m = stored_material(s.config, Material{});
  if (o.has("kn") || o.has("stiffness_number") || o.has("restitution") || o.has("friction") ||
      o.has("damping") || o.has("tangential_damping") || o.has("kt_ratio") || o.has("dt_fraction"))
    m = material_of(o, m, 0.0, "shear");
  ShearSpec spec;
  spec.strain = o.get<double>("strain", 10.0);
  spec.discard = o.get<double>("discard", 2.0);
  spec.bins = o.get<std::size_t>("bins", 0);
  spec.blocks = o.get<std::size_t>("blocks", 10);
  spec.sample_every = o.get<double>("sample_every", 0.02);
  const double rate = o.get<double>("shear_rate", 1.0);
  checked("shear", [&] {
    spec.validate();
    rule_of(shear_rules(), "wall_speed").check(0.5 * rate * s.config.cell.flow_height());
  });
  json result;
  {
    py::gil_scoped_release release;
    Simulation sim(s.config, ContactModel::make(m));
    sim.set_wall_speed(0.5 * rate * sim.cell().flow_height());
    result = run_shear(sim, spec);
    result.erase("seconds");
    s.config = sim.configuration();
  }
  return to_python(result);
}

py::dict reversals(State& s, double half_period, std::size_t cycles, std::vector<double> times,
                   std::size_t bins) {
  const Material m = stored_material(s.config, Material{});
  ReversalSpec spec;
  spec.half_period = half_period;
  spec.cycles = cycles;
  spec.times = std::move(times);
  spec.bins = bins;
  checked("reversals", [&] { spec.validate(); });
  std::vector<double> half, direction, time, phi, p, tau, wall_p, wall_tau, y;
  std::vector<std::vector<double>> prof_phi, prof_u;
  spec.sample = [&](const ReversalSample& r) {
    half.push_back(static_cast<double>(r.half));
    direction.push_back(r.direction);
    time.push_back(r.time);
    phi.push_back(r.band.phi[0]);
    p.push_back(r.band.sigma_yy(0));
    tau.push_back(-r.direction * r.band.sigma_xy(0));
    wall_p.push_back(r.walls.pressure);
    wall_tau.push_back(r.walls.shear);
    prof_phi.push_back(r.bins.phi);
    std::vector<double> u;
    for (double v : r.bins.u) u.push_back(r.direction * v);
    prof_u.push_back(u);
    if (y.empty())
      for (std::size_t k = 0; k + 1 < r.bins.edges.size(); ++k)
        y.push_back(0.5 * (r.bins.edges[k] + r.bins.edges[k + 1]));
  };
  {
    py::gil_scoped_release release;
    Simulation sim(s.config, ContactModel::make(m));
    if (sim.walls().top_vx == 0.0) sim.set_wall_speed(0.5 * sim.cell().flow_height());
    run_reversals(sim, spec);
    s.config = sim.configuration();
  }
  auto matrix = [](const std::vector<std::vector<double>>& rows) {
    const std::size_t n = rows.size(), k = rows.empty() ? 0 : rows[0].size();
    py::array_t<double> a({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(k)});
    for (std::size_t i = 0; i < n; ++i)
      std::copy(rows[i].begin(), rows[i].end(), a.mutable_data() + i * k);
    return a;
  };
  py::dict d;
  d["half"] = array_of(half);
  d["direction"] = array_of(direction);
  d["time"] = array_of(time);
  d["phi_c"] = array_of(phi);
  d["P_c"] = array_of(p);
  d["tau_c"] = array_of(tau);
  d["wall_P"] = array_of(wall_p);
  d["wall_tau"] = array_of(wall_tau);
  d["y"] = array_of(y);
  d["phi"] = matrix(prof_phi);
  d["u"] = matrix(prof_u);
  return d;
}

}  // namespace
}  // namespace granflow

PYBIND11_MODULE(_granflow, mod) {
  using namespace granflow;
  mod.doc() = "granflow: the soft-contact DEM of the shear-reversal study (docs/python.md)";
  py::register_exception<InputError>(mod, "InputError", PyExc_ValueError);
  py::register_exception<RunError>(mod, "RunError", PyExc_RuntimeError);
  py::class_<State>(mod, "State", "A configuration (cell, disks, walls, contacts, clock, material)")
      .def_property_readonly(
          "summary", [](const State& s) { return s.summary; },
          "the JSON summary of the run that made it, as a dict")
      .def_property_readonly("cell", &cell_of, "L, wall_bottom, wall_top, W, H, N, time")
      .def("arrays", &arrays,
           "the disks as NumPy arrays: x, y, vx, vy, omega, radius, mass, id, body")
      .def(
          "save",
          [](const State& s, const std::string& path) { save_configuration(s.config, path); },
          py::arg("path"), "writes the configuration (granflow format, restartable)");
  mod.def(
      "load",
      [](const std::string& path) {
        State s;
        s.config = load_configuration(path);
        return s;
      },
      py::arg("path"), "reads a configuration written by save or by the CLI");
  mod.def("prepare", &prepare,
          "builds a wall cell and prepares it under P_e, like `granflow prepare`; keywords: n, "
          "length, phi, wall_thickness, diameters, seed, pressure, strain, shear_rate, walls, "
          "target_phi, wall_speed_limit and the material (kn | stiffness_number, kt_ratio, "
          "restitution, damping, friction, tangential_damping, dt_fraction)");
  mod.def("shear", &shear, py::arg("state"),
          "shears at constant volume like `granflow shear` (the state advances); keywords: "
          "strain, discard, shear_rate, bins, blocks, sample_every, material overrides");
  mod.def("reversals", &reversals, py::arg("state"), py::arg("half_period"), py::arg("cycles"),
          py::arg("times"), py::arg("bins") = 0,
          "reversal cycles from the state's shear: per sample (half period, time after the "
          "reversal) the central band's phi_c, P_c, tau_c (along the drive), the wall stresses, "
          "and the profiles phi, u over y");
}
