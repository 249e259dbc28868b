add_library(granflow_workflow
  src/aggregate.cpp
  src/crosscheck_task.cpp
  src/csv.cpp
  src/execute.cpp
  src/fit_task.cpp
  src/graph.cpp
  src/manifest.cpp
  src/manifest_schema.cpp
  src/report.cpp
  src/report_data.cpp
  src/report_html.cpp
  src/runner.cpp
  src/sha256.cpp
  src/slurm.cpp
  src/system.cpp
  src/workspace.cpp
)
add_library(granflow::workflow ALIAS granflow_workflow)
target_include_directories(granflow_workflow PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(granflow_workflow PUBLIC granflow::engine granflow::eddm granflow::analysis nlohmann_json::nlohmann_json PRIVATE md4c::md4c-html)
