#include "cli.hpp"
#include "granflow/geometry/error.hpp"
namespace granflow::cli {
int cmd_bench(const std::vector<std::string>&) { throw InputError("bench: not built yet"); }
}  // namespace granflow::cli
