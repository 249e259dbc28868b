# The stiff-limit cross-check: the one library that uses both engines (docs/crosscheck.md).
add_library(granflow_crosscheck
  src/cell_part.cpp
  src/cell_result.cpp
  src/compare.cpp
  src/conclusion.cpp
  src/gas_part.cpp
  src/markdown.cpp
  src/model.cpp
  src/soft_shear.cpp
  src/validate.cpp
)
add_library(granflow::crosscheck ALIAS granflow_crosscheck)
target_include_directories(granflow_crosscheck PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# Public: eddm, whose HardShearResult the typed result of parts 2 and 3 holds (cell_result.hpp).
target_link_libraries(granflow_crosscheck
  PUBLIC granflow::geometry granflow::eddm nlohmann_json::nlohmann_json
  PRIVATE granflow::engine GSL::gsl)
target_link_libraries(granflow_crosscheck PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
