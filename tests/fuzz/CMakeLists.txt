# The manifest fuzzer: configure with clang and -DGRANFLOW_FUZZ=ON (see .ci/run).
add_executable(fuzz_manifest fuzz_manifest.cpp)
target_link_libraries(fuzz_manifest PRIVATE granflow::workflow)
target_link_options(fuzz_manifest PRIVATE -fsanitize=fuzzer,address)
target_link_libraries(fuzz_manifest PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
