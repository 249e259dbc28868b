#include "granflow/geometry/lammps_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/geometry/exact_text.hpp"

namespace granflow {

void check_lammps_types(const LammpsTypes& t) {
  if (t.flowing <= 0 || t.bottom_wall <= 0 || t.top_wall <= 0 || t.flowing == t.bottom_wall ||
      t.flowing == t.top_wall || t.bottom_wall == t.top_wall)
    throw InputError("LAMMPS atom types must be positive and distinct, got " +
                     describe_lammps_types(t));
}

int lammps_type(Body body, const LammpsTypes& t) {
  switch (body) {
    case Body::kFlowing:
      return t.flowing;
    case Body::kBottomWall:
      return t.bottom_wall;
    case Body::kTopWall:
      return t.top_wall;
  }
  return t.flowing;
}

std::string describe_lammps_types(const LammpsTypes& t) {
  return "flowing=" + std::to_string(t.flowing) + " bottom_wall=" + std::to_string(t.bottom_wall) +
         " top_wall=" + std::to_string(t.top_wall);
}

LammpsBox lammps_box(const Cell& cell) {
  LammpsBox b;
  b.xhi = cell.length;
  if (cell.periodic_y) {
    b.yhi = cell.box_height;
  } else {
    b.ylo = cell.wall_bottom - cell.wall_thickness;
    b.yhi = cell.wall_top + cell.wall_thickness;
  }
  return b;
}

double lammps_mass(double diameter, double density) {
  const double r = 0.5 * diameter;
  return (kLammps4Pi3 * r * r * r) * density;
}

namespace {

/// Title and the `# granflow` metadata lines. Each stays well below LAMMPS's old 256
/// character line buffer, which is why the metadata is not all on the title line.
std::string data_header(const Configuration& c, const LammpsTypes& types) {
  const Cell& cell = c.cell;
  std::string out = "LAMMPS data file written by granflow (atom_style sphere, dimension 2)\n";
  out += "# granflow cell L=" + exact_text(cell.length) +
         " periodic_y=" + (cell.periodic_y ? "1" : "0") +
         " box_height=" + exact_text(cell.box_height) +
         " wall_bottom=" + exact_text(cell.wall_bottom) + " wall_top=" + exact_text(cell.wall_top) +
         " wall_thickness=" + exact_text(cell.wall_thickness) + "\n";
  out += "# granflow material diameters=" + c.diameters.to_string() +
         " rho=" + exact_text(c.density) + "\n";
  out += "# granflow state time=" + exact_text(c.time) + " step=" + std::to_string(c.step) +
         " top_vx=" + exact_text(c.walls.top_vx) + " top_vy=" + exact_text(c.walls.top_vy) +
         " bottom_vx=" + exact_text(c.walls.bottom_vx) + "\n";
  for (const auto& [key, value] : c.properties)
    out += "# granflow property " + key + " " + value + "\n";
  out += "# granflow id = LAMMPS id - 1; types " + describe_lammps_types(types) + "\n";
  out += "# LAMMPS mass = density * 4/3 pi r^3 (a sphere's volume, also in 2d) = disk mass\n";
  out += "# inertia: use fix nve/sphere disc (or set density/disc) for m r^2 / 2\n\n";
  const LammpsBox b = lammps_box(cell);
  const int ntypes = std::max({types.flowing, types.bottom_wall, types.top_wall});
  out +=
      std::to_string(c.particles.size()) + " atoms\n" + std::to_string(ntypes) + " atom types\n\n";
  out += exact_text(b.xlo) + " " + exact_text(b.xhi) + " xlo xhi\n" + exact_text(b.ylo) + " " +
         exact_text(b.yhi) + " ylo yhi\n" + exact_text(b.zlo) + " " + exact_text(b.zhi) +
         " zlo zhi\n";
  return out;
}

}  // namespace

std::string format_lammps_data(const Configuration& c, const LammpsTypes& types) {
  check_lammps_types(types);
  std::string out = data_header(c, types);
  const Particles& p = c.particles;
  out += "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double diameter = 2.0 * p.radius[i];
    const double density = p.mass[i] / (kLammps4Pi3 * p.radius[i] * p.radius[i] * p.radius[i]);
    out += std::to_string(std::uint64_t{p.id[i]} + 1) + " " +
           std::to_string(lammps_type(p.body[i], types)) + " " + exact_text(diameter) + " " +
           exact_text(density) + " " + exact_text(p.x[i]) + " " + exact_text(p.y[i]) + " 0";
    // LAMMPS's product cannot reach every double: carry the exact mass in a comment.
    if (lammps_mass(diameter, density) != p.mass[i]) out += " # mass=" + exact_text(p.mass[i]);
    out += '\n';
  }
  out += "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    out += std::to_string(std::uint64_t{p.id[i]} + 1) + " " + exact_text(p.vx[i]) + " " +
           exact_text(p.vy[i]) + " 0 0 0 " + exact_text(p.omega[i]) + "\n";
  return out;
}

namespace {

/// One line of the file: fields before any `#`, and the comment after it (trimmed).
struct Line {
  int number = 0;
  std::vector<std::string> fields;
  std::string comment;
  bool blank() const { return fields.empty(); }
  /// A section keyword line (`Atoms`, `Velocities`, `Pair Coeffs`, ...) starts with a letter.
  bool keyword() const {
    return !blank() && std::isalpha(static_cast<unsigned char>(fields[0][0]));
  }
  std::string joined() const {
    std::string s;
    for (const auto& f : fields) s += (s.empty() ? "" : " ") + f;
    return s;
  }
};

/// The lines of a data file, with the number parsing and error messages of the reader.
class DataReader {
 public:
  DataReader(const std::string& text, const std::string& source) : source_(source) {
    std::istringstream in(text);
    std::string raw;
    for (int n = 1; std::getline(in, raw); ++n) lines_.push_back(split(raw, n));
  }

  const std::string& source() const { return source_; }
  bool at_end() const { return next_ >= lines_.size(); }
  /// The next line (blank or not); call only when !at_end().
  const Line& take() { return lines_[next_++]; }
  /// Looks at the next line without taking it; call only when !at_end().
  const Line& peek() const { return lines_[next_]; }
  /// Number of the last line of the file (for "file ends" messages).
  int last_line() const { return lines_.empty() ? 0 : lines_.back().number; }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(source_ + ":" + std::to_string(line) + ": " + what);
  }
  double number(const Line& l, const std::string& text, const std::string& what) const {
    const char* begin = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
    const char* end = text.data() + text.size();
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ec != std::errc() || ptr != end || !std::isfinite(v))
      fail(l.number, what + " '" + text + "' is not a finite number");
    return v;
  }
  long long integer(const Line& l, const std::string& text, const std::string& what) const {
    long long v = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, v);
    if (ec != std::errc() || ptr != end) fail(l.number, what + " '" + text + "' is not an integer");
    return v;
  }

 private:
  static Line split(std::string raw, int number) {
    Line l;
    l.number = number;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const std::size_t hash = raw.find('#');
    if (hash != std::string::npos) {
      l.comment = raw.substr(hash + 1);
      raw.resize(hash);
      const auto first = l.comment.find_first_not_of(" \t");
      const auto last = l.comment.find_last_not_of(" \t");
      l.comment = first == std::string::npos ? "" : l.comment.substr(first, last - first + 1);
    }
    std::istringstream s(raw);
    for (std::string f; s >> f;) l.fields.push_back(f);
    return l;
  }

  std::string source_;
  std::vector<Line> lines_;
  std::size_t next_ = 1;  // line 1 is the title, which LAMMPS always skips
};

/// A `key=value` of the `# granflow` metadata lines, with the line it came from.
struct MetaValue {
  std::string text;
  int line = 0;
};
/// The `# granflow` comment lines of the header.
struct Metadata {
  std::map<std::string, MetaValue> values;  ///< from the cell, material and state lines
  std::vector<std::pair<std::string, std::string>> properties;  ///< Configuration::properties
  bool empty() const { return values.empty() && properties.empty(); }
};

/// What the header of the data file says.
struct DataHeader {
  long long atoms = -1;
  bool has_x = false, has_y = false;
  double xlo = 0.0, xhi = 0.0, ylo = 0.0, yhi = 0.0;
  int end_line = 0;  ///< last header line, for messages about missing items
};

/// Reads the `key=value` words of a `# granflow cell|material|state` comment, or the key
/// and value of a `# granflow property KEY VALUE` comment, into `meta`.
void read_metadata(const DataReader& r, const Line& l, Metadata& meta) {
  std::istringstream in(l.comment);
  std::string word, group;
  in >> word >> group;
  if (word != "granflow") return;
  if (group == "property") {
    std::string key, value, extra;
    if (!(in >> key >> value) || in >> extra)
      r.fail(l.number, "granflow property line needs exactly a key and a value");
    meta.properties.emplace_back(key, value);
    return;
  }
  if (group != "cell" && group != "material" && group != "state") return;
  while (in >> word) {
    const auto eq = word.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == word.size())
      r.fail(l.number, "granflow metadata '" + word + "' is not key=value");
    const std::string key = word.substr(0, eq);
    if (meta.values.count(key)) r.fail(l.number, "granflow metadata '" + key + "' appears twice");
    meta.values[key] = {word.substr(eq + 1), l.number};
  }
}

/// One header line `VALUES keyword...`; unknown keywords and triclinic boxes are refused.
void read_header_line(const DataReader& r, const Line& l, DataHeader& h) {
  std::size_t k = 0;
  while (k < l.fields.size() && !std::isalpha(static_cast<unsigned char>(l.fields[k][0]))) ++k;
  std::string key;
  for (std::size_t j = k; j < l.fields.size(); ++j) key += (j > k ? " " : "") + l.fields[j];
  const bool box = key == "xlo xhi" || key == "ylo yhi" || key == "zlo zhi";
  if (key == "xy xz yz")
    r.fail(l.number, "triclinic boxes are not supported (2D, periodic x only)");
  if (k != (box ? 2u : 1u))
    r.fail(l.number, "header line '" + key + "' needs " + (box ? "2 values" : "1 value") +
                         ", has " + std::to_string(k));
  if (key == "atoms") {
    h.atoms = r.integer(l, l.fields[0], "atom count");
    if (h.atoms < 0) r.fail(l.number, "atom count must not be negative");
  } else if (key == "xlo xhi" || key == "ylo yhi") {
    const double lo = r.number(l, l.fields[0], key), hi = r.number(l, l.fields[1], key);
    if (!(hi > lo)) r.fail(l.number, "'" + key + "' needs lo < hi");
    (key[0] == 'x' ? h.xlo : h.ylo) = lo;
    (key[0] == 'x' ? h.xhi : h.yhi) = hi;
    (key[0] == 'x' ? h.has_x : h.has_y) = true;
  } else if (key != "zlo zhi") {
    // Counts of things atom_style sphere does not have, or that this reader skips.
    static const std::string kIgnored =
        "|atom types|bonds|angles|dihedrals|impropers|bond types|angle types|dihedral types"
        "|improper types|extra bond per atom|extra angle per atom|extra dihedral per atom"
        "|extra improper per atom|extra special per atom|ellipsoids|lines|triangles|bodies|";
    if (kIgnored.find("|" + key + "|") == std::string::npos)
      r.fail(l.number, "unknown header line '" + l.joined() + "'");
    r.integer(l, l.fields[0], "'" + key + "' count");
  }
}

/// The header: everything up to the first section keyword.
DataHeader read_header(DataReader& r, Metadata& meta) {
  DataHeader h;
  while (!r.at_end() && !r.peek().keyword()) {
    const Line& l = r.take();
    h.end_line = l.number;
    read_metadata(r, l, meta);
    if (!l.blank()) read_header_line(r, l, h);
  }
  if (h.atoms < 0) r.fail(h.end_line, "the header has no 'N atoms' line");
  if (!h.has_x) r.fail(h.end_line, "the header has no 'xlo xhi' line");
  if (!h.has_y) r.fail(h.end_line, "the header has no 'ylo yhi' line");
  return h;
}

/// One Atoms row of atom_style sphere, before conversion.
struct AtomRow {
  long long id = 0;
  long long type = 0;
  double diameter = 0.0, density = 0.0, x = 0.0, y = 0.0;
  long long ix = 0, iy = 0;
  std::optional<double> exact_mass;  ///< from a `# mass=M` comment
  int line = 0;
};

/// Per-atom data of the sections this reader uses.
struct DataBody {
  std::vector<AtomRow> atoms;
  std::unordered_map<long long, std::size_t> index;  ///< LAMMPS id -> row
  std::vector<double> vx, vy, omega;                 ///< by row, zero without Velocities
  bool has_atoms = false, has_velocities = false;
};

/// The next `count` data lines of the section `name` (blank lines between are skipped).
std::vector<const Line*> section_lines(DataReader& r, const std::string& name, long long count) {
  std::vector<const Line*> rows;
  while (static_cast<long long>(rows.size()) < count) {
    if (r.at_end())
      r.fail(r.last_line(), "file ends in the " + name + " section after " +
                                std::to_string(rows.size()) + " of " + std::to_string(count) +
                                " lines (truncated?)");
    const Line& l = r.take();
    if (l.blank()) continue;
    if (l.keyword())
      r.fail(l.number, "the " + name + " section has " + std::to_string(rows.size()) +
                           " lines, the header says " + std::to_string(count) + " atoms");
    rows.push_back(&l);
  }
  return rows;
}

/// The id column: a LAMMPS id, 1 .. 2^32 (granflow ids are 32-bit, id - 1).
long long atom_id(const DataReader& r, const Line& l) {
  const long long id = r.integer(l, l.fields[0], "atom id");
  if (id < 1 || id > (1LL << 32)) r.fail(l.number, "atom id " + l.fields[0] + " is not in 1..2^32");
  return id;
}

/// A `mass=M` comment of an Atoms line, if there is one.
std::optional<double> mass_comment(const DataReader& r, const Line& l) {
  if (l.comment.rfind("mass=", 0) != 0) return std::nullopt;
  return r.number(l, l.comment.substr(5), "mass comment");
}

AtomRow atom_row(const DataReader& r, const Line& l, std::size_t columns) {
  if (l.fields.size() != columns)
    r.fail(l.number, "Atoms line has " + std::to_string(l.fields.size()) + " columns, expected " +
                         std::to_string(columns) +
                         " (atom_style sphere: id type diameter density x y z [ix iy iz]," +
                         " as many as on the first Atoms line)");
  AtomRow a;
  a.line = l.number;
  a.id = atom_id(r, l);
  a.type = r.integer(l, l.fields[1], "atom type");
  a.diameter = r.number(l, l.fields[2], "diameter");
  a.density = r.number(l, l.fields[3], "density");
  a.x = r.number(l, l.fields[4], "x");
  a.y = r.number(l, l.fields[5], "y");
  if (r.number(l, l.fields[6], "z") != 0.0)
    r.fail(l.number, "z = " + l.fields[6] + ", a 2D data file has z = 0 for every atom");
  if (!(a.diameter > 0.0)) r.fail(l.number, "diameter must be positive, got " + l.fields[2]);
  if (!(a.density > 0.0)) r.fail(l.number, "density must be positive, got " + l.fields[3]);
  if (columns == 10) {
    a.ix = r.integer(l, l.fields[7], "image flag ix");
    a.iy = r.integer(l, l.fields[8], "image flag iy");
    r.integer(l, l.fields[9], "image flag iz");
  }
  a.exact_mass = mass_comment(r, l);
  return a;
}

void read_atoms(DataReader& r, const Line& head, long long count, DataBody& b) {
  if (b.has_atoms) r.fail(head.number, "second Atoms section");
  if (!head.comment.empty() && head.comment != "sphere")
    r.fail(head.number, "Atoms section is for atom_style '" + head.comment +
                            "', this reader needs atom_style sphere");
  b.has_atoms = true;
  const auto rows = section_lines(r, "Atoms", count);
  if (rows.empty()) return;
  const std::size_t columns = rows[0]->fields.size();
  if (columns != 7 && columns != 10)
    r.fail(rows[0]->number, "Atoms line has " + std::to_string(columns) +
                                " columns; atom_style sphere has 7 (id type diameter density x" +
                                " y z) or 10 (with image flags ix iy iz)");
  for (const Line* l : rows) {
    b.atoms.push_back(atom_row(r, *l, columns));
    if (!b.index.emplace(b.atoms.back().id, b.atoms.size() - 1).second)
      r.fail(l->number, "atom id " + l->fields[0] + " appears twice in Atoms");
  }
  b.vx.assign(b.atoms.size(), 0.0);
  b.vy.assign(b.atoms.size(), 0.0);
  b.omega.assign(b.atoms.size(), 0.0);
}

void read_velocities(DataReader& r, const Line& head, long long count, DataBody& b) {
  if (!b.has_atoms) r.fail(head.number, "Velocities section before the Atoms section");
  if (b.has_velocities) r.fail(head.number, "second Velocities section");
  b.has_velocities = true;
  std::vector<bool> seen(b.atoms.size(), false);
  for (const Line* l : section_lines(r, "Velocities", count)) {
    if (l->fields.size() != 7)
      r.fail(l->number, "Velocities line has " + std::to_string(l->fields.size()) +
                            " columns, expected 7 (atom_style sphere: id vx vy vz wx wy wz)");
    const auto it = b.index.find(atom_id(r, *l));
    if (it == b.index.end())
      r.fail(l->number, "Velocities for atom id " + l->fields[0] + ", not in Atoms");
    if (seen[it->second])
      r.fail(l->number, "atom id " + l->fields[0] + " appears twice in Velocities");
    seen[it->second] = true;
    b.vx[it->second] = r.number(*l, l->fields[1], "vx");
    b.vy[it->second] = r.number(*l, l->fields[2], "vy");
    for (int k : {3, 4, 5})
      if (r.number(*l, l->fields[k], k == 3 ? "vz" : k == 4 ? "wx" : "wy") != 0.0)
        r.fail(l->number, "vz, wx and wy must be 0 in a 2D data file, got " + l->fields[k]);
    b.omega[it->second] = r.number(*l, l->fields[6], "wz");
  }
}

/// The sections: Atoms and Velocities are read, any other is skipped to the next keyword.
DataBody read_sections(DataReader& r, long long atoms) {
  DataBody b;
  while (!r.at_end()) {
    const Line& head = r.take();
    if (head.blank()) continue;
    if (!head.keyword())
      r.fail(head.number, "expected a section keyword, found '" + head.joined() +
                              "' (more lines than the header's atom count?)");
    const std::string name = head.joined();
    if (name == "Atoms") {
      read_atoms(r, head, atoms, b);
    } else if (name == "Velocities") {
      read_velocities(r, head, atoms, b);
    } else {
      while (!r.at_end() && !r.peek().keyword()) r.take();
    }
  }
  if (!b.has_atoms) r.fail(r.last_line(), "file ends without an Atoms section");
  return b;
}

/// Granflow body of a LAMMPS type, or InputError naming the type and the mapping.
Body body_of(const DataReader& r, const AtomRow& a, const LammpsTypes& t) {
  if (a.type == t.flowing) return Body::kFlowing;
  if (a.type == t.bottom_wall) return Body::kBottomWall;
  if (a.type == t.top_wall) return Body::kTopWall;
  r.fail(a.line, "atom type " + std::to_string(a.type) + " is not mapped to a granflow body (" +
                     describe_lammps_types(t) + ")");
}

/// Fills the particles from the rows; x (and y for a periodic box) relative to the box.
void fill_particles(const DataReader& r, const DataHeader& h, const DataBody& b,
                    const LammpsTypes& t, Configuration& c) {
  Particles& p = c.particles;
  const double lx = h.xhi - h.xlo, ly = h.yhi - h.ylo;
  for (std::size_t k = 0; k < b.atoms.size(); ++k) {
    const AtomRow& a = b.atoms[k];
    double m = lammps_mass(a.diameter, a.density);
    if (a.exact_mass && std::abs(*a.exact_mass - m) <= 1e-12 * m) m = *a.exact_mass;
    double x = h.xlo != 0.0 ? a.x - h.xlo : a.x;
    double y = c.cell.periodic_y && h.ylo != 0.0 ? a.y - h.ylo : a.y;
    if (a.ix != 0) x += static_cast<double>(a.ix) * lx;
    if (a.iy != 0) y += static_cast<double>(a.iy) * ly;
    p.id.push_back(static_cast<std::uint32_t>(a.id - 1));
    p.body.push_back(body_of(r, a, t));
    p.radius.push_back(0.5 * a.diameter);
    p.mass.push_back(m);
    p.inertia.push_back(disk_inertia(m, p.radius.back()));
    p.x.push_back(x);
    p.y.push_back(y);
    p.vx.push_back(b.vx[k]);
    p.vy.push_back(b.vy[k]);
    p.omega.push_back(b.omega[k]);
    p.angle.push_back(0.0);
  }
}

/// Typed access to the `# granflow` metadata, naming the line of a bad or missing value.
class MetaAccess {
 public:
  /// `fallback_line` is named when a key is missing and no metadata line comes later.
  MetaAccess(const DataReader& r, const Metadata& meta, int fallback_line)
      : r_(r), meta_(meta), last_(fallback_line) {
    static const char* const kKeys[] = {
        "L",   "periodic_y", "box_height", "wall_bottom", "wall_top", "wall_thickness", "diameters",
        "rho", "time",       "step",       "top_vx",      "top_vy",   "bottom_vx"};
    for (const auto& [key, value] : meta.values) {
      if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys))
        r.fail(value.line, "unknown granflow metadata '" + key + "'");
      last_ = std::max(last_, value.line);
    }
  }
  const MetaValue& get(const std::string& key) const {
    const auto it = meta_.values.find(key);
    if (it == meta_.values.end()) r_.fail(last_, "granflow metadata lacks '" + key + "'");
    return it->second;
  }
  double number(const std::string& key) const {
    return r_.number(line_of(key), get(key).text, "granflow " + key);
  }
  std::uint64_t count(const std::string& key) const {
    const long long n = r_.integer(line_of(key), get(key).text, "granflow " + key);
    if (n < 0) r_.fail(get(key).line, "granflow " + key + " must not be negative");
    return static_cast<std::uint64_t>(n);
  }

 private:
  Line line_of(const std::string& key) const {
    Line l;
    l.number = get(key).line;
    return l;
  }
  const DataReader& r_;
  const Metadata& meta_;
  int last_;
};

/// Applies the `# granflow` metadata; the box must agree with it.
void apply_metadata(const DataReader& r, const Metadata& meta, const DataHeader& h,
                    Configuration& c) {
  const MetaAccess m(r, meta, h.end_line);
  Cell& cell = c.cell;
  cell.length = m.number("L");
  const std::uint64_t periodic = m.count("periodic_y");
  if (periodic > 1) r.fail(m.get("periodic_y").line, "granflow periodic_y must be 0 or 1");
  cell.periodic_y = periodic == 1;
  cell.box_height = m.number("box_height");
  cell.wall_bottom = m.number("wall_bottom");
  cell.wall_top = m.number("wall_top");
  cell.wall_thickness = m.number("wall_thickness");
  const MetaValue& d = m.get("diameters");
  c.diameters = DiameterDistribution::parse(
      d.text, r.source() + ":" + std::to_string(d.line) + ": diameters");
  c.density = m.number("rho");
  c.time = m.number("time");
  c.step = m.count("step");
  c.walls.top_vx = m.number("top_vx");
  c.walls.top_vy = m.number("top_vy");
  c.walls.bottom_vx = m.number("bottom_vx");
  c.properties = meta.properties;
  if (cell.length != h.xhi - h.xlo)
    r.fail(m.get("L").line,
           "granflow L=" + exact_text(cell.length) +
               " disagrees with the box, xhi - xlo = " + exact_text(h.xhi - h.xlo));
  if (cell.periodic_y && cell.box_height != h.yhi - h.ylo)
    r.fail(m.get("box_height").line,
           "granflow box_height=" + exact_text(cell.box_height) +
               " disagrees with the box, yhi - ylo = " + exact_text(h.yhi - h.ylo));
}

/// Mean of `v` over the disks of one body (0 if there are none).
double body_mean(const Particles& p, const std::vector<double>& v, Body body) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == body) sum += v[i], ++n;
  return n ? sum / static_cast<double>(n) : 0.0;
}

/// The cell, rho and diameters of a file without `# granflow` metadata (see the header).
void infer_cell(const DataReader& r, const DataHeader& h, Configuration& c) {
  const Particles& p = c.particles;
  const std::size_t bottom = p.count(Body::kBottomWall), top = p.count(Body::kTopWall);
  if ((bottom == 0) != (top == 0))
    r.fail(h.end_line, std::string("the file has ") + (bottom ? "bottom" : "top") +
                           "-wall atoms but no " + (bottom ? "top" : "bottom") +
                           "-wall atoms: cannot infer the walls");
  c.cell.length = h.xhi - h.xlo;
  c.cell.periodic_y = bottom == 0;
  c.cell.box_height = c.cell.periodic_y ? h.yhi - h.ylo : 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, yb = -lo, yt = lo;
  double mass = 0.0, area = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo = std::min(lo, 2.0 * p.radius[i]);
    hi = std::max(hi, 2.0 * p.radius[i]);
    if (p.body[i] == Body::kBottomWall) yb = std::max(yb, p.y[i]);
    if (p.body[i] == Body::kTopWall) yt = std::min(yt, p.y[i]);
    mass += p.mass[i];
    area += kPi * p.radius[i] * p.radius[i];
  }
  if (!c.cell.periodic_y) {
    c.cell.wall_bottom = yb;
    c.cell.wall_top = yt;
    c.walls.bottom_vx = body_mean(p, p.vx, Body::kBottomWall);
    c.walls.top_vx = body_mean(p, p.vx, Body::kTopWall);
    c.walls.top_vy = body_mean(p, p.vy, Body::kTopWall);
  }
  if (p.size() > 0) {
    c.density = mass / area;
    c.diameters.kind =
        lo == hi ? DiameterDistribution::Kind::kMono : DiameterDistribution::Kind::kUniform;
    c.diameters.lo = lo;
    c.diameters.hi = hi;
  }
}

}  // namespace

Configuration parse_lammps_data(const std::string& text, const std::string& source,
                                const LammpsTypes& types) {
  check_lammps_types(types);
  DataReader r(text, source);
  if (text.empty()) r.fail(1, "empty file, not a LAMMPS data file");
  Metadata meta;
  const DataHeader h = read_header(r, meta);
  const DataBody b = read_sections(r, h.atoms);
  if (!meta.empty() && !b.has_velocities)
    r.fail(r.last_line(), "file written by granflow but without a Velocities section (truncated?)");
  Configuration c;
  if (!meta.empty()) {
    apply_metadata(r, meta, h, c);
  } else {
    // Decided before filling, as it decides whether y is shifted: no wall atoms, periodic.
    bool walls = false;
    for (const AtomRow& a : b.atoms)
      walls |= a.type == types.bottom_wall || a.type == types.top_wall;
    c.cell.periodic_y = !walls;
  }
  fill_particles(r, h, b, types, c);
  if (meta.empty()) infer_cell(r, h, c);
  c.validate(source);
  return c;
}

void save_lammps_data(const Configuration& config, const std::string& path,
                      const LammpsTypes& types) {
  write_file_atomic(path, format_lammps_data(config, types));
}

Configuration load_lammps_data(const std::string& path, const LammpsTypes& types) {
  return parse_lammps_data(read_file(path), path, types);
}

}  // namespace granflow
