// The crosscheck task (crosscheck_task.hpp).
#include "granflow/workflow/crosscheck_task.hpp"

#include <cmath>
#include <sstream>

#include "granflow/crosscheck/crosscheck.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

std::vector<double> numbers(const json& a) {
  std::vector<double> v;
  for (const json& x : a) v.push_back(x.get<double>());
  return v;
}

}  // namespace

json crosscheck_params(int part, const json& section, std::uint64_t seed) {
  json p = {{"part", part}, {"seed", seed}};
  if (part == 1) {
    p["gas"] = section["gas"];
  } else {
    // Each part gets only its own cases and material: part 2 the binary-collision cell with
    // its restitution, TC choice and strain; part 3 the paper's e_n with TC per rung.
    json c = section["cell"];
    if (part == 2) {
      c["restitution"] = c["restitution_binary"];
      c["strain"] = c["strain_binary"];
      c["tc"] = c["tc_binary"];
      c.erase("phi_dense");
    } else {
      c.erase("phi_binary");
    }
    for (const char* k : {"restitution_binary", "strain_binary", "tc_binary"}) c.erase(k);
    p["cell"] = c;
  }
  return p;
}

double crosscheck_cost(const json& params) {
  // t_c of two mean grains (reduced mass m_p / 2) without damping: pi sqrt(m / (2 k_n)).
  auto steps_per_time = [](double kn) { return 25.0 * std::sqrt(2.0 * kn) / M_PI; };
  double cost = 0.0;
  if (params["part"] == 1) {
    const json& g = params["gas"];
    for (double s : numbers(g["stiffness"]))  // k_n = S k T / d^2 with k T = 1
      cost += static_cast<double>(g["phi"].size()) * g["N"].get<double>() *
              g["duration"].get<double>() * steps_per_time(s);
  } else {
    const json& c = params["cell"];
    const json& phis = c[params["part"] == 2 ? "phi_binary" : "phi_dense"];
    for (double s : numbers(c["stiffness"]))
      cost += static_cast<double>(phis.size() * c["friction"].size()) * c["N"].get<double>() *
              c["strain"].get<double>() * steps_per_time(s * 30.0);
  }
  return cost;
}

void run_crosscheck_task(const json& task, const std::string& dir, FileSystem& fs) {
  const json& p = task["params"];
  const int part = p["part"].get<int>();
  crosscheck::CrosscheckSpec gas;
  crosscheck::ShearedCrosscheckSpec cell;
  if (part == 1) {
    const json& g = p["gas"];
    gas.count = g["N"].get<std::size_t>();
    gas.packing_fractions = numbers(g["phi"]);
    gas.stiffness = numbers(g["stiffness"]);
    gas.duration = g["duration"].get<double>();
    gas.hard_collisions = g["collisions"].get<double>();
    gas.seed = p["seed"].get<std::uint64_t>();
  } else {
    const json& c = p["cell"];
    cell.count = c["N"].get<std::size_t>();
    cell.length = c["L"].get<double>();
    cell.diameters = DiameterDistribution::parse(c["diameters"].get<std::string>(),
                                                 "/crosscheck/cell/diameters");
    cell.packing_fractions = numbers(c[part == 2 ? "phi_binary" : "phi_dense"]);
    cell.frictions = numbers(c["friction"]);
    cell.restitution = c["restitution"].get<double>();
    cell.stiffness = numbers(c["stiffness"]);
    cell.equilibrate = c["equilibrate"].get<double>();
    cell.strain = c["strain"].get<double>();
    if (c.contains("tc") && !c["tc"].get<bool>()) {
      // TC off: its duration is the soft contact time at S = 1e12, some 1e-6 of the mean free
      // time, so no collision falls within it (docs/crosscheck.md: the TC model heats eddm).
      cell.tc_stiffness = 1e12;
      cell.match_tc_per_rung = false;
    }
    cell.seed = p["seed"].get<std::uint64_t>();
  }
  const json result = crosscheck::run_crosscheck_part(part, gas, cell);
  fs.write_atomic(dir + "/part.json", result.dump(2) + "\n");
  fs.write_atomic(dir + "/part.md", crosscheck::crosscheck_markdown_parts(json::array({result})));
}

std::string crosscheck_report_section(const json& parts) {
  // One heading level down: the document's title becomes the report's section.
  std::string out, line;
  std::istringstream in(crosscheck::crosscheck_markdown_parts(parts));
  while (std::getline(in, line)) out += (line.rfind('#', 0) == 0 ? "#" : "") + line + "\n";
  return out;
}

}  // namespace granflow::workflow
