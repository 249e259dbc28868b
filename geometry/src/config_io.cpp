#include "granflow/geometry/config_io.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>
#include <vector>

#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"

namespace granflow {
namespace {

template <typename... T>
void line(std::string& out, const char* key, T... values) {
  out += key;
  ((out += ' ', append_exact(out, static_cast<double>(values))), ...);
  out += '\n';
}

/// Reads the file line by line with whitespace-separated fields, naming the line in errors.
class Reader {
 public:
  Reader(const std::string& text, const std::string& source) : in_(text), source_(source) {}

  /// Next non-empty, non-comment line split into fields; false at the end of the text.
  bool next(std::vector<std::string>& fields) {
    std::string text;
    while (std::getline(in_, text)) {
      ++line_;
      if (text.empty() || text[0] == '#') continue;
      fields.clear();
      std::istringstream s(text);
      for (std::string f; s >> f;) fields.push_back(f);
      if (!fields.empty()) return true;
    }
    return false;
  }
  /// Next line, which must start with `key` and have `count` values after it.
  std::vector<std::string> expect(const std::string& key, std::size_t count) {
    std::vector<std::string> f;
    if (!next(f)) fail("file ends before '" + key + "' (truncated?)");
    if (f[0] != key) fail("expected '" + key + "', found '" + f[0] + "'");
    if (count != static_cast<std::size_t>(-1) && f.size() != count + 1)
      fail("'" + key + "' needs " + std::to_string(count) + " values, has " +
           std::to_string(f.size() - 1));
    return f;
  }
  double number(const std::string& text) {
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || ptr != text.data() + text.size())
      fail("'" + text + "' is not a number");
    return v;
  }
  unsigned long long integer(const std::string& text) {
    unsigned long long v = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || ptr != text.data() + text.size())
      fail("'" + text + "' is not a non-negative integer");
    return v;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(source_ + ":" + std::to_string(line_) + ": " + what);
  }

 private:
  std::istringstream in_;
  std::string source_;
  int line_ = 0;
};

}  // namespace

std::string format_configuration(const Configuration& c) {
  std::string out = "granflow-configuration " + std::to_string(kConfigFormatVersion) + "\n";
  out += "# lengths in d, masses in m_p, times in 1/gamma_w (see docs/units.md)\n";
  line(out, "cell", c.cell.length, c.cell.periodic_y ? 1 : 0, c.cell.box_height, c.cell.wall_bottom,
       c.cell.wall_top, c.cell.wall_thickness);
  out += "diameters " + c.diameters.to_string() + "\n";
  line(out, "density", c.density);
  line(out, "time", c.time);
  out += "step " + std::to_string(c.step) + "\n";
  const WallState& w = c.walls;
  line(out, "walls", w.top_vx, w.bottom_vx, w.top_vy, w.top_fx, w.top_fy, w.bottom_fx, w.bottom_fy);
  out += "rng " + (c.rng_state.empty() ? std::string("none") : c.rng_state) + "\n";
  for (const auto& [key, value] : c.properties) out += "property " + key + " " + value + "\n";
  const Particles& p = c.particles;
  const bool forces = !c.fx.empty(), list = !c.list_x.empty();
  out += "disks " + std::to_string(p.size()) + " " + (forces ? "1" : "0") + " " +
         (list ? "1" : "0") + "\n";
  out += "# id body radius mass x y vx vy omega angle";
  out += forces ? " fx fy torque" : "";
  out += list ? " list_x list_y\n" : "\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    out += std::to_string(p.id[i]) + " " + std::to_string(static_cast<int>(p.body[i]));
    for (double v :
         {p.radius[i], p.mass[i], p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], p.angle[i]}) {
      out += ' ';
      append_exact(out, v);
    }
    if (forces)
      for (double v : {c.fx[i], c.fy[i], c.torque[i]}) {
        out += ' ';
        append_exact(out, v);
      }
    if (list)
      for (double v : {c.list_x[i], c.list_y[i]}) {
        out += ' ';
        append_exact(out, v);
      }
    out += '\n';
  }
  out += "history " + std::to_string(c.history.size()) + "\n";
  for (const ContactHistory& h : c.history) {
    out += std::to_string(h.lo) + " " + std::to_string(h.hi) + " ";
    append_exact(out, h.xi);
    out += '\n';
  }
  out += "end\n";
  return out;
}

Configuration parse_configuration(const std::string& text, const std::string& source) {
  Reader r(text, source);
  std::vector<std::string> f;
  if (!r.next(f) || f[0] != "granflow-configuration" || f.size() != 2)
    r.fail("not a granflow configuration (first line must be 'granflow-configuration VERSION')");
  if (f[1] != std::to_string(kConfigFormatVersion))
    r.fail("configuration format version " + f[1] + " is not supported (this granflow reads " +
           std::to_string(kConfigFormatVersion) + ")");
  Configuration c;
  f = r.expect("cell", 6);
  c.cell.length = r.number(f[1]);
  c.cell.periodic_y = r.number(f[2]) != 0.0;
  c.cell.box_height = r.number(f[3]);
  c.cell.wall_bottom = r.number(f[4]);
  c.cell.wall_top = r.number(f[5]);
  c.cell.wall_thickness = r.number(f[6]);
  f = r.expect("diameters", 1);
  c.diameters = DiameterDistribution::parse(f[1], source + ": diameters");
  c.density = r.number(r.expect("density", 1)[1]);
  c.time = r.number(r.expect("time", 1)[1]);
  c.step = r.integer(r.expect("step", 1)[1]);
  f = r.expect("walls", 7);
  WallState& w = c.walls;
  w.top_vx = r.number(f[1]);
  w.bottom_vx = r.number(f[2]);
  w.top_vy = r.number(f[3]);
  w.top_fx = r.number(f[4]);
  w.top_fy = r.number(f[5]);
  w.bottom_fx = r.number(f[6]);
  w.bottom_fy = r.number(f[7]);
  f = r.expect("rng", static_cast<std::size_t>(-1));
  if (!(f.size() == 2 && f[1] == "none")) {
    for (std::size_t k = 1; k < f.size(); ++k) c.rng_state += (k > 1 ? " " : "") + f[k];
  }
  for (;;) {
    if (!r.next(f)) r.fail("file ends before 'disks' (truncated?)");
    if (f[0] != "property") break;
    if (f.size() != 3) r.fail("'property' needs a key and a value");
    c.properties.emplace_back(f[1], f[2]);
  }
  if (f[0] != "disks" || f.size() != 4) r.fail("expected 'disks N FORCES LIST'");
  const std::size_t n = r.integer(f[1]);
  const bool forces = r.integer(f[2]) != 0, list = r.integer(f[3]) != 0;
  const std::size_t columns = 10 + (forces ? 3 : 0) + (list ? 2 : 0);
  Particles& p = c.particles;
  for (std::size_t i = 0; i < n; ++i) {
    if (!r.next(f))
      r.fail("file ends after " + std::to_string(i) + " of " + std::to_string(n) + " disks");
    if (f.size() != columns)
      r.fail("disk row has " + std::to_string(f.size()) + " columns, expected " +
             std::to_string(columns));
    const auto body = r.integer(f[1]);
    if (body > 2) r.fail("body must be 0 (flowing), 1 (bottom wall) or 2 (top wall), got " + f[1]);
    p.id.push_back(static_cast<std::uint32_t>(r.integer(f[0])));
    p.body.push_back(static_cast<Body>(body));
    p.radius.push_back(r.number(f[2]));
    p.mass.push_back(r.number(f[3]));
    p.inertia.push_back(disk_inertia(p.mass.back(), p.radius.back()));
    p.x.push_back(r.number(f[4]));
    p.y.push_back(r.number(f[5]));
    p.vx.push_back(r.number(f[6]));
    p.vy.push_back(r.number(f[7]));
    p.omega.push_back(r.number(f[8]));
    p.angle.push_back(r.number(f[9]));
    std::size_t k = 10;
    if (forces) {
      c.fx.push_back(r.number(f[k++]));
      c.fy.push_back(r.number(f[k++]));
      c.torque.push_back(r.number(f[k++]));
    }
    if (list) {
      c.list_x.push_back(r.number(f[k++]));
      c.list_y.push_back(r.number(f[k++]));
    }
  }
  f = r.expect("history", 1);
  const std::size_t m = r.integer(f[1]);
  for (std::size_t k = 0; k < m; ++k) {
    if (!r.next(f) || f.size() != 3) r.fail("history row needs: lo hi xi");
    c.history.push_back({static_cast<std::uint32_t>(r.integer(f[0])),
                         static_cast<std::uint32_t>(r.integer(f[1])), r.number(f[2])});
  }
  r.expect("end", 0);
  c.validate(source);
  return c;
}

void save_configuration(const Configuration& config, const std::string& path) {
  write_file_atomic(path, format_configuration(config));
}

Configuration load_configuration(const std::string& path) {
  return parse_configuration(read_file(path), path);
}

}  // namespace granflow
