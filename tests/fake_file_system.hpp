#pragma once
// An in-memory FileSystem for the workflow tests (the real one is RealFileSystem).
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/sha256.hpp"
#include "granflow/workflow/system.hpp"

namespace granflow::test {

using workflow::FileStat;
using workflow::FileSystem;

/// Files and directories in maps; a clock that ticks on every write gives the mtimes.
class FakeFileSystem : public FileSystem {
 public:
  std::map<std::string, std::string> files;
  std::set<std::string> dirs;
  std::int64_t clock = 1;
  std::map<std::string, std::int64_t> mtimes;

  bool exists(const std::string& p) const override { return files.count(p) || dirs.count(p); }
  std::optional<FileStat> stat(const std::string& p) const override {
    if (!files.count(p)) return std::nullopt;
    return FileStat{files.at(p).size(), mtimes.at(p)};
  }
  std::string read(const std::string& p) const override {
    if (!files.count(p)) throw InputError("no file " + p);
    return files.at(p);
  }
  void write_atomic(const std::string& p, const std::string& c) override {
    files[p] = c;
    mtimes[p] = ++clock;
  }
  void make_dirs(const std::string& p) override { dirs.insert(p); }
  void rename(const std::string& from, const std::string& to) override {
    std::map<std::string, std::string> moved;
    for (auto it = files.begin(); it != files.end();) {
      if (it->first.rfind(from + "/", 0) == 0) {
        const std::string n = to + it->first.substr(from.size());
        moved[n] = it->second;
        mtimes[n] = mtimes[it->first];
        it = files.erase(it);
      } else {
        ++it;
      }
    }
    files.insert(moved.begin(), moved.end());
    dirs.erase(from);
    dirs.insert(to);
  }
  void remove_all(const std::string& p) override {
    for (auto it = files.begin(); it != files.end();)
      it = it->first.rfind(p, 0) == 0 ? files.erase(it) : ++it;
    dirs.erase(p);
  }
  std::vector<std::string> list(const std::string& dir) const override {
    // Files and directories, like RealFileSystem::list (directory_iterator), sorted.
    std::set<std::string> names;
    auto child = [&](const std::string& p) {
      if (p.rfind(dir + "/", 0) == 0 && p.find('/', dir.size() + 1) == std::string::npos)
        names.insert(p.substr(dir.size() + 1));
    };
    for (const std::string& d : dirs) child(d);
    for (const auto& f : files) child(f.first);
    return {names.begin(), names.end()};
  }
  std::string hash(const std::string& p) const override { return workflow::sha256_hex(read(p)); }
};

}  // namespace granflow::test
