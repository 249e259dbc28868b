// libFuzzer target for the manifest parser and validator: any input must either give a
// Study (and then a task graph) or an InputError; never a crash, a hang or another exception.
// Built by .ci/run with clang -fsanitize=fuzzer,address (CMake option GRANFLOW_FUZZ).
#include <cstddef>
#include <cstdint>
#include <string>

#include "granflow/geometry/error.hpp"
#include "granflow/workflow/graph.hpp"
#include "granflow/workflow/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const granflow::workflow::Study study = granflow::workflow::parse_manifest(text, "fuzz.json");
    // parse_manifest refuses studies of more than kMaxTasks tasks (variants included).
    (void)granflow::workflow::build_graph(study);
  } catch (const granflow::InputError&) {
  }
  return 0;
}
