# The git revision and dirty flag, checked at every build; the file is rewritten (and
# recompiled) only when they change.
set(GRANFLOW_REVISION_CPP ${PROJECT_BINARY_DIR}/generated-src/build_revision.cpp)
add_custom_target(granflow_build_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${GRANFLOW_REVISION_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_revision.cmake
  BYPRODUCTS ${GRANFLOW_REVISION_CPP}
  COMMENT "granflow: git revision of the source tree")
add_library(granflow_workflow
  ${GRANFLOW_REVISION_CPP}
  src/aggregate.cpp
  src/build_info.cpp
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
  src/task_kinds.cpp
  src/workspace.cpp
)
add_library(granflow::workflow ALIAS granflow_workflow)
target_include_directories(granflow_workflow PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(granflow_workflow PUBLIC granflow::engine granflow::eddm granflow::analysis nlohmann_json::nlohmann_json PRIVATE granflow::crosscheck md4c::md4c-html)
add_dependencies(granflow_workflow granflow_build_revision)
