// The cluster profile of the Slurm executor: its schema (keys, the forms of their values, the
// sbatch options make sets itself) and its parsing.
#include <algorithm>
#include <nlohmann/json.hpp>
#include <regex>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/manifest.hpp"
#include "granflow/workflow/slurm.hpp"
#include "granflow/workflow/task_kinds.hpp"
#include "strings.hpp"

namespace granflow::workflow {
namespace {

using json = nlohmann::json;

[[noreturn]] void profile_error(const std::string& source, const std::string& pointer,
                                const std::string& what) {
  throw InputError(source + ": " + pointer + ": " + what);
}

std::string profile_string(const json& v, const std::string& source, const std::string& pointer,
                           const std::regex& pattern, const std::string& allowed) {
  if (!v.is_string())
    profile_error(source, pointer, v.dump() + " has the wrong type; allowed: a string");
  const std::string s = v.get<std::string>();
  if (!std::regex_match(s, pattern))
    profile_error(source, pointer, "'" + s + "' is not " + allowed);
  return s;
}

const std::regex kTime(R"(\d+-\d+(:\d{1,2}){0,2}|\d+(:\d{1,2}){0,2})");
const char* kTimeAllowed =
    "a Slurm time limit; allowed: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (e.g. "
    "2:00:00)";

/// Options the executor sets itself (or that have their own key), with their short forms.
struct Reserved {
  const char* long_name;
  const char* short_name;
  const char* instead;
};
// clang-format off
const Reserved kReserved[] = {
  {"--dependency", "-d", "set by make from the task graph"},
  {"--array", "-a", "set by make for replicas"},
  {"--output", "-o", "the log is <partial dir>/log.txt"},
  {"--error", "-e", "the log is <partial dir>/log.txt"},
  {"--open-mode", nullptr, "the log is appended to"},
  {"--chdir", "-D", "jobs run in the directory of make"},
  {"--job-name", "-J", "set by make from the task"},
  {"--hold", "-H", "make holds and releases its jobs itself"},
  {"--parsable", nullptr, "set by make"},
  {"--wrap", nullptr, "make writes the script"},
  {"--wait", "-W", "make submits and exits"},
  {"--kill-on-invalid-dep", nullptr, "set by make"},
  {"--partition", "-p", "use the key /partition"},
  {"--account", "-A", "use the key /account"},
  {"--time", "-t", "use the key /time"},
  {"--mem", nullptr, "use the key /mem"},
};
// clang-format on

}  // namespace

SlurmProfile parse_profile(const std::string& text, const std::string& source) {
  const json doc = parse_user_json(text, source);
  if (!doc.is_object()) profile_error(source, "", "a profile is a JSON object");
  static const std::vector<std::string> keys = {"partition", "account",     "time",
                                                "mem",       "sbatch_args", "granflow"};
  static const std::vector<std::string> kinds = slurm_time_keys();
  const std::string allowed_kinds = joined(kinds, ", ");
  SlurmProfile p;
  for (const auto& [key, v] : doc.items()) {
    const std::string ptr = "/" + key;
    if (key == "partition") {
      p.partition = profile_string(v, source, ptr, std::regex(R"([A-Za-z0-9_.,-]+)"),
                                   "a partition name (or a comma-separated list)");
    } else if (key == "account") {
      p.account =
          profile_string(v, source, ptr, std::regex(R"([A-Za-z0-9_.-]+)"), "an account name");
    } else if (key == "mem") {
      p.mem = profile_string(v, source, ptr, std::regex(R"(\d+[KMGT]?)"),
                             "a Slurm memory size; allowed: an integer with an optional unit K, M, "
                             "G or T (default M), e.g. 500M or 4G");
    } else if (key == "time") {
      if (v.is_string()) {
        const std::string t = profile_string(v, source, ptr, kTime, kTimeAllowed);
        p.time["default"] = t;
      } else if (v.is_object()) {
        for (const auto& [kind, t] : v.items()) {
          if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
            profile_error(
                source, ptr + "/" + kind,
                "unknown task kind; allowed in /time: " + allowed_kinds + " (every other kind)");
          p.time[kind] = profile_string(t, source, ptr + "/" + kind, kTime, kTimeAllowed);
        }
      } else {
        profile_error(source, ptr,
                      v.dump() +
                          " has the wrong type; allowed: a time limit for every kind, or an "
                          "object of them by kind (prepare, steady, reversal, default)");
      }
    } else if (key == "sbatch_args") {
      if (!v.is_array())
        profile_error(source, ptr, v.dump() + " has the wrong type; allowed: an array of strings");
      for (std::size_t i = 0; i < v.size(); ++i) {
        const std::string ip = ptr + "/" + std::to_string(i);
        const std::string a = profile_string(v[i], source, ip, std::regex(R"(-\S+)"),
                                             "one sbatch option without whitespace, e.g. "
                                             "--qos=short or --constraint=skylake");
        // sbatch takes any unambiguous prefix of a long option (getopt_long): --out= is
        // --output. A name that starts a reserved one is refused (an ambiguous one would
        // be refused by sbatch anyway).
        const std::string name = a.substr(0, a.find('='));
        for (const Reserved& r : kReserved) {
          const std::string l = r.long_name;
          const bool hit = (name.size() > 2 && name[1] == '-' && l.rfind(name, 0) == 0) ||
                           (r.short_name && a.rfind(r.short_name, 0) == 0 && a[1] != '-');
          if (hit) profile_error(source, ip, "'" + a + "' is not allowed here: " + r.instead);
        }
        p.sbatch_args.push_back(a);
      }
    } else if (key == "granflow") {
      p.granflow = profile_string(v, source, ptr, std::regex(R"(/[^\s'"%\\]+)"),
                                  "an absolute path without whitespace, quotes, '\\' or '%'");
    } else {
      profile_error(source, ptr, "unknown key; allowed: " + joined(keys, ", "));
    }
  }
  return p;
}

SlurmProfile load_profile(const FileSystem& fs, const std::string& path) {
  std::string text;
  try {
    text = fs.read(path);
  } catch (const std::exception& e) {
    throw InputError(std::string("--profile: ") + e.what());
  }
  return parse_profile(text, path);
}

}  // namespace granflow::workflow
