add_library(granflow_geometry
  src/atomic_file.cpp
  src/config_io.cpp
  src/configuration.cpp
  src/diameters.cpp
  src/fabric.cpp
  src/field_rule.cpp
  src/fields.cpp
  src/json_reader.cpp
  src/lammps_io.cpp
  src/neighbour_grid.cpp
  src/packing.cpp
  src/particles.cpp
  src/snapshot_io.cpp
  src/statistics.cpp
  src/steady_sampler.cpp
  src/strip.cpp
)
add_library(granflow::geometry ALIAS granflow_geometry)
target_include_directories(granflow_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(granflow_geometry PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_link_libraries(granflow_geometry PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
