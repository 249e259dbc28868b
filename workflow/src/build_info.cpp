#include "granflow/workflow/build_info.hpp"

#include <gsl/gsl_version.h>

#include <Eigen/Core>
#include <boost/version.hpp>

#include "granflow/build_config.hpp"
#include "granflow/version.hpp"

namespace granflow::workflow {

using nlohmann::json;

namespace {

std::string dotted(long a, long b, long c) {
  return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
}

}  // namespace

json build_info() {
  const std::string dirty = build::git_dirty();
  return {{"version", std::string("granflow ") + kVersion},
          {"git_revision", build::git_revision()},
          {"git_dirty", dirty == "true"    ? json(true)
                        : dirty == "false" ? json(false)
                                           : json(dirty)},
          {"compiler", build::kCompiler},
          {"build_type", build::kBuildType},
          {"flags", build::kFlags},
          {"libraries",
           {
               // The GSL that runs (shared library) beside the one compiled against.
               {"GSL", std::string(gsl_version) +
                           (std::string(gsl_version) == GSL_VERSION
                                ? ""
                                : std::string(" (compiled against ") + GSL_VERSION + ")")},
               {"Boost",
                dotted(BOOST_VERSION / 100000, BOOST_VERSION / 100 % 1000, BOOST_VERSION % 100)},
               {"nlohmann_json", dotted(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                                        NLOHMANN_JSON_VERSION_PATCH)},
               {"Eigen", dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
               {"md4c", build::kMd4cVersion},
           }}};
}

std::string build_summary(const json& b) {
  if (!b.is_object() || !b.contains("git_revision")) return "not recorded";
  const auto text = [&](const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
  std::string rev = text(b.value("git_revision", json("unknown")));
  if (rev.size() > 12) rev.resize(12);
  const json dirty = b.value("git_dirty", json("unknown"));
  std::string s = text(b.value("version", json("?"))) + ", git " + rev +
                  (dirty == json(true)    ? " (uncommitted changes)"
                   : dirty == json(false) ? ""
                                          : " (changes unknown)") +
                  ", " + text(b.value("compiler", json("?"))) + " " +
                  text(b.value("build_type", json(""))) + " " + text(b.value("flags", json("")));
  if (b.contains("libraries") && b["libraries"].is_object())
    for (const auto& [name, v] : b["libraries"].items()) s += ", " + name + " " + text(v);
  return s;
}

}  // namespace granflow::workflow
