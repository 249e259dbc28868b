// granflow convert: configurations between formats. (LAMMPS formats: lammps_io.hpp.)
#include "cli.hpp"
#include "granflow/geometry/config_io.hpp"
#include "granflow/geometry/error.hpp"

namespace granflow::cli {

Configuration load_any(const std::string& path, const std::string& format) {
  if (format == "granflow") return load_configuration(path);
  throw InputError("--format: '" + format + "' is not an input format; allowed: granflow, lammps");
}

int cmd_convert(const std::vector<std::string>&) { throw InputError("convert: not built yet"); }

}  // namespace granflow::cli
