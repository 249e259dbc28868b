add_library(granflow_engine
  src/damping.cpp
  src/forces.cpp
  src/integrator.cpp
  src/material.cpp
  src/measure.cpp
  src/pair_kernel.cpp
  src/protocols.cpp
  src/reference.cpp
  src/reversal.cpp
  src/simulation.cpp
  src/verlet_list.cpp
  src/walls.cpp
)
add_library(granflow::engine ALIAS granflow_engine)
target_include_directories(granflow_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(granflow_engine PUBLIC granflow::geometry nlohmann_json::nlohmann_json PRIVATE GSL::gsl)
target_link_libraries(granflow_engine PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
