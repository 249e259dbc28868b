// The granflow configuration format: exact round trip, clear rejection of bad files.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/packing.hpp"

using namespace granflow;

namespace {
Configuration sample() {
  WallCellSpec spec;
  spec.flowing = 50;
  spec.length = 10.0;
  Configuration c = make_wall_cell(spec);
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    c.particles.vx[i] = 0.1 * static_cast<double>(i) + 1.0 / 3.0;
    c.particles.omega[i] = -1.0 / 7.0 * static_cast<double>(i);
  }
  c.history.push_back({1, 2, 1e-5 / 3.0});
  c.time = 1.0 / 3.0;
  c.step = 12345678901ull;
  c.set_property("material.kn", "1000");
  return c;
}
}  // namespace

TEST_CASE("granflow configurations round-trip bit for bit", "[io]") {
  const Configuration c = sample();
  const Configuration back = parse_configuration(format_configuration(c), "memory");
  CHECK(back.particles.x == c.particles.x);
  CHECK(back.particles.y == c.particles.y);
  CHECK(back.particles.vx == c.particles.vx);
  CHECK(back.particles.omega == c.particles.omega);
  CHECK(back.particles.radius == c.particles.radius);
  CHECK(back.particles.mass == c.particles.mass);
  CHECK(back.particles.id == c.particles.id);
  CHECK(back.history.size() == 1);
  CHECK(back.history[0].xi == c.history[0].xi);
  CHECK(back.time == c.time);
  CHECK(back.step == c.step);
  CHECK(back.rng_state == c.rng_state);
  CHECK(back.property("material.kn") == "1000");
  CHECK(format_configuration(back) == format_configuration(c));
}

TEST_CASE("bad configuration files are rejected with the line and the cause", "[io]") {
  const std::string good = format_configuration(sample());
  CHECK_THROWS_WITH(parse_configuration("hello\n", "f"),
                    Catch::Contains("not a granflow configuration"));
  std::string v2 = good;
  v2.replace(0, v2.find('\n'), "granflow-configuration 99");
  CHECK_THROWS_WITH(parse_configuration(v2, "f"), Catch::Contains("version 99"));
  const std::string truncated = good.substr(0, good.size() / 2);
  CHECK_THROWS_AS(parse_configuration(truncated, "f"), InputError);
  const std::string no_end = good.substr(0, good.rfind("end"));
  CHECK_THROWS_WITH(parse_configuration(no_end, "f"), Catch::Contains("end"));
  std::string bad_number = good;
  bad_number.replace(bad_number.find("density ") + 8, 3, "x.y");
  CHECK_THROWS_WITH(parse_configuration(bad_number, "f.gfc"),
                    Catch::Contains("f.gfc:") && Catch::Contains("not a number"));
  CHECK_THROWS_AS(load_configuration("/nonexistent/granflow/file.gfc"), InputError);
}

TEST_CASE("atomic writes leave the old file or the complete new one", "[io]") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("granflow-atomic-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "a.txt").string();
  auto temporaries = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir))
      n += e.path().filename().string().find(".tmp.") != std::string::npos;
    return n;
  };
  write_file_atomic(path, "first\n");
  write_file_atomic(path, "second\n");
  CHECK(read_file(path) == "second\n");
  CHECK_THROWS_AS(write_file_atomic("/nonexistent-dir/x/y.txt", "z"), InputError);
  // A write that fails half way (here: an exception unwinds before the commit) leaves the
  // old file whole and no temporary.
  try {
    AtomicFileWriter w(path);
    w.append("thi");
    throw std::runtime_error("killed half way");
  } catch (const std::runtime_error&) {
  }
  CHECK(read_file(path) == "second\n");
  CHECK(temporaries() == 0);
  // A commit that fails at the rename (the target is a non-empty directory) names the path,
  // leaves the target as it was and removes its temporary.
  const fs::path blocked = dir / "blocked";
  fs::create_directories(blocked / "inside");
  CHECK_THROWS_WITH(write_file_atomic(blocked.string(), "new\n"),
                    Catch::Contains("cannot write '" + blocked.string() + "'"));
  CHECK(fs::is_directory(blocked / "inside"));
  CHECK(temporaries() == 0);
  fs::remove_all(dir);
}
