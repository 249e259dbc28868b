add_library(granflow_eddm
  src/collision_rule.cpp
  src/eos.cpp
  src/gas.cpp
  src/event_loop.cpp
  src/event_queue.cpp
  src/growth.cpp
  src/measure.cpp
  src/scheduler.cpp
  src/sheared_cell.cpp
  src/simulation.cpp
  src/streaming.cpp
)
add_library(granflow::eddm ALIAS granflow_eddm)
target_include_directories(granflow_eddm PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(granflow_eddm PUBLIC granflow::geometry nlohmann_json::nlohmann_json)
target_link_libraries(granflow_eddm PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
