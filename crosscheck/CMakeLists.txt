# The stiff-limit cross-check: the one library that uses both engines (docs/crosscheck.md).
add_library(granflow_crosscheck
  src/cell_part.cpp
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
target_link_libraries(granflow_crosscheck
  PUBLIC granflow::geometry nlohmann_json::nlohmann_json
  PRIVATE granflow::engine granflow::eddm GSL::gsl)
target_link_libraries(granflow_crosscheck PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
