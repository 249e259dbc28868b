#include "cli.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/progress.hpp"

namespace granflow::cli {

namespace {

/// The counts of the command line and what each allows: a count is parsed as a signed
/// integer first, so "-5" is refused instead of wrapping to 2^64 - 5.
struct CountRange {
  const char* option;
  double min, max;
};
constexpr CountRange kCounts[] = {{"n", 1, 1e7},       {"cell-n", 1, 1e7}, {"blocks", 1, 1e6},
                                  {"samples", 2, 1e8}, {"bins", 0, 10000}, {"collisions", 1, 1e15},
                                  {"jobs", 1, 4096}};

void check_counts(const po::parsed_options& parsed, const po::options_description& options) {
  for (const po::option& o : parsed.options) {
    const po::option_description* d = options.find_nothrow(o.string_key, false);
    if (!d) continue;
    const auto* semantic = d->semantic().get();
    const bool unsigned_value = dynamic_cast<const po::typed_value<std::size_t>*>(semantic) ||
                                dynamic_cast<const po::typed_value<unsigned>*>(semantic);
    const bool is_int = dynamic_cast<const po::typed_value<int>*>(semantic) != nullptr;
    if (!unsigned_value && !is_int) continue;
    for (const std::string& token : o.value) {
      std::size_t used = 0;
      long long v = 0;
      try {
        v = std::stoll(token, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      const std::string name = "--" + o.string_key;
      if (used == 0 || used != token.size())
        throw InputError(name + ": '" + token + "' is not an integer");
      if (unsigned_value && v < 0)
        throw InputError(name + ": " + token + " is negative; allowed: an integer >= 0");
      for (const CountRange& r : kCounts)
        if (o.string_key == r.option &&
            (static_cast<double>(v) < r.min || static_cast<double>(v) > r.max)) {
          char buf[128];
          std::snprintf(buf, sizeof buf, "%s: %s is out of range; allowed: %g to %g", name.c_str(),
                        token.c_str(), r.min, r.max);
          throw InputError(buf);
        }
    }
  }
}

}  // namespace

bool parse(const std::vector<std::string>& args, const po::options_description& options,
           po::variables_map& vm, const std::string& usage) {
  try {
    const po::parsed_options parsed = po::command_line_parser(args).options(options).run();
    check_counts(parsed, options);
    po::store(parsed, vm);
    if (vm.count("help")) {
      std::cout << usage << "\n\n" << options << "\n";
      return false;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw InputError(std::string(e.what()) + " (see --help)");
  }
  return true;
}

po::options_description material_options() {
  po::options_description o("Material (units: d, m_p, 1/gamma_w; see docs/units.md)");
  // clang-format off
  o.add_options()
    ("kn", po::value<double>(), "normal stiffness k_n, in m_p gamma_w^2 (force per overlap length)")
    ("stiffness-number", po::value<double>(), "k_n / (P d) at the pressure P (--pressure); instead of --kn")
    ("kt-ratio", po::value<double>(), "k_t / k_n [0.5]")
    ("restitution", po::value<double>(), "normal restitution e_n of a binary collision, clip included [0.5]")
    ("damping", po::value<std::string>(), "damping convention: restitution (every pair bounces with e_n) | lammps (gran/hooke/history: gamma_n per unit reduced mass) [restitution]")
    ("friction", po::value<double>(), "Coulomb friction coefficient mu_p [0.4]")
    ("tangential-damping", po::value<double>(), "eta_t / eta_n, tangential damping [0]")
    ("dt-fraction", po::value<double>(), "time step dt / t_c, t_c the collision time of two mean grains [0.04]");
  // clang-format on
  return o;
}

Material material_from(const po::variables_map& vm, const Material& base, double pressure) {
  Material m = base;
  if (vm.count("kn") && vm.count("stiffness-number"))
    throw InputError("--kn and --stiffness-number exclude each other; give one");
  if (vm.count("kn")) m.stiffness = vm["kn"].as<double>();
  if (vm.count("stiffness-number")) {
    if (!(pressure > 0.0))
      throw InputError(
          "--stiffness-number needs --pressure P > 0 (the pressure k_n / (P d) refers to)");
    m.stiffness = vm["stiffness-number"].as<double>() * pressure * 1.0;  // d = 1
  }
  if (vm.count("kt-ratio")) m.stiffness_ratio = vm["kt-ratio"].as<double>();
  if (vm.count("restitution")) m.restitution = vm["restitution"].as<double>();
  if (vm.count("damping")) m.damping = parse_damping(vm["damping"].as<std::string>(), "--damping");
  if (vm.count("friction")) m.friction = vm["friction"].as<double>();
  if (vm.count("tangential-damping")) m.tangential_damping = vm["tangential-damping"].as<double>();
  if (vm.count("dt-fraction")) m.dt_fraction = vm["dt-fraction"].as<double>();
  if (!(m.stiffness > 0.0))
    throw InputError("no stiffness: give --kn K or --stiffness-number S with --pressure P");
  m.validate();
  return m;
}

void emit_json(const nlohmann::json& doc, const std::string& path) {
  const std::string text = doc.dump(2) + "\n";
  if (!path.empty()) write_file_atomic(path, text);
  std::cout << text << std::flush;
}

ProgressFn terminal_progress(const std::string& label) {
  struct State {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point last{};
    workflow::Eta eta;
    bool log = !::isatty(STDERR_FILENO);  // into a log: a line every 30 s, with the ETA
  };
  auto state = std::make_shared<State>();
  if (state->log) state->last = state->start;  // the first line after 30 s
  return [state, label](double fraction) {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - state->start).count();
    const double eta = state->eta.update(elapsed, fraction).value_or(0.0);
    if (state->log) {
      if (now - state->last < std::chrono::seconds(30) || !(fraction > 0.0 && fraction < 1.0))
        return;
      state->last = now;
      std::fprintf(stderr, "%s: %.1f %% after %.0f s, ETA %.0f s\n", label.c_str(),
                   100.0 * fraction, elapsed, eta);
      return;
    }
    if (fraction < 1.0 && now - state->last < std::chrono::milliseconds(500)) return;
    state->last = now;
    std::fprintf(stderr, "\r%s %5.1f%%  elapsed %6.0f s  ETA %6.0f s", label.c_str(),
                 100.0 * fraction, elapsed, eta);
    if (fraction >= 1.0) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
}

}  // namespace granflow::cli
