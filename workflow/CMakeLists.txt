# The git revision and dirty flag, checked at every build; the file is rewritten (and
# recompiled) only when they change.
set(GRANFLOW_REVISION_CPP ${PROJECT_BINARY_DIR}/generated-src/build_revision.cpp)
add_custom_target(granflow_build_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${GRANFLOW_REVISION_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_revision.cmake
  BYPRODUCTS ${GRANFLOW_REVISION_CPP}
  COMMENT "granflow: git revision of the source tree")
# The code identity of each task kind (task_kinds.hpp): a hash of the sources its results
# depend on, computed at every build and part of every task identity, so a code change
# reruns exactly the tasks of the kinds it touches (docs/manifest.md, "Code changes").
# The file lists are globbed at configure time (CONFIGURE_DEPENDS: a new source re-globs).
set(_layers geometry engine eddm analysis crosscheck)
foreach(layer IN LISTS _layers)
  file(GLOB_RECURSE _files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}
       ${PROJECT_SOURCE_DIR}/${layer}/*.hpp ${PROJECT_SOURCE_DIR}/${layer}/*.cpp)
  set(_layer_${layer} ${_files})
endforeach()
set(_sim ${_layer_geometry} ${_layer_engine} workflow/src/execute.cpp
         workflow/src/simulation_tasks.hpp workflow/include/granflow/workflow/execute.hpp)
set(_csv workflow/src/csv.cpp workflow/include/granflow/workflow/csv.hpp)
set(GRANFLOW_CODE_prepare ${_sim})
set(GRANFLOW_CODE_steady ${_sim})
set(GRANFLOW_CODE_reversal ${_sim})
# steady.json's type: written by the aggregate task, read by the fit and report tasks.
set(_steady_document workflow/src/steady_document.cpp
                     workflow/include/granflow/workflow/steady_document.hpp)
set(GRANFLOW_CODE_aggregate ${_sim} ${_csv} ${_steady_document} workflow/src/aggregate.cpp
                            workflow/include/granflow/workflow/aggregate.hpp)
set(_fits_document workflow/src/fits_document.cpp
                   workflow/include/granflow/workflow/fits_document.hpp)
set(GRANFLOW_CODE_fit ${_layer_geometry} ${_layer_analysis} ${_csv} ${_fits_document}
                      ${_steady_document} workflow/src/fit_task.cpp
                      workflow/include/granflow/workflow/fit_task.hpp)
set(GRANFLOW_CODE_crosscheck ${_layer_geometry} ${_layer_engine} ${_layer_eddm}
                             ${_layer_crosscheck} workflow/src/crosscheck_task.cpp
                             workflow/include/granflow/workflow/crosscheck_task.hpp)
set(GRANFLOW_CODE_report ${_layer_geometry} ${_layer_analysis} ${_layer_crosscheck} ${_csv}
                         ${_fits_document} ${_steady_document} workflow/src/report.cpp workflow/src/report_parts.hpp
                         workflow/src/report_tables.cpp workflow/src/report_figures.cpp
                         workflow/src/report_joint.cpp
                         workflow/src/report_data.cpp
                         workflow/src/report_html.cpp workflow/src/crosscheck_task.cpp
                         workflow/include/granflow/workflow/report.hpp
                         workflow/include/granflow/workflow/report_data.hpp
                         workflow/include/granflow/workflow/report_html.hpp
                         data/paper-reference.json)
set(_kinds prepare steady reversal aggregate fit crosscheck report)
set(_inputs "set(GRANFLOW_CODE_KINDS \"${_kinds}\")\n")
foreach(kind IN LISTS _kinds)
  string(APPEND _inputs "set(GRANFLOW_CODE_${kind} \"${GRANFLOW_CODE_${kind}}\")\n")
endforeach()
set(GRANFLOW_CODE_INPUTS ${PROJECT_BINARY_DIR}/generated-src/code_identity_inputs.cmake)
file(WRITE ${GRANFLOW_CODE_INPUTS} "${_inputs}")
set(GRANFLOW_CODE_CPP ${PROJECT_BINARY_DIR}/generated-src/code_identity.cpp)
add_custom_target(granflow_code_identity
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DINPUTS=${GRANFLOW_CODE_INPUTS}
          -DOUT=${GRANFLOW_CODE_CPP} -P ${PROJECT_SOURCE_DIR}/cmake/code_identity.cmake
  BYPRODUCTS ${GRANFLOW_CODE_CPP}
  COMMENT "granflow: code identity of each task kind")
add_library(granflow_workflow
  ${GRANFLOW_REVISION_CPP}
  ${GRANFLOW_CODE_CPP}
  src/aggregate.cpp
  src/build_info.cpp
  src/crosscheck_task.cpp
  src/csv.cpp
  src/execute.cpp
  src/fit_task.cpp
  src/fits_document.cpp
  src/graph.cpp
  src/manifest.cpp
  src/manifest_schema.cpp
  src/progress.cpp
  src/report.cpp
  src/report_data.cpp
  src/report_figures.cpp
  src/report_joint.cpp
  src/report_tables.cpp
  src/report_html.cpp
  src/runner.cpp
  src/sha256.cpp
  src/slurm.cpp
  src/slurm_profile.cpp
  src/slurm_scheduler.cpp
  src/steady_document.cpp
  src/system.cpp
  src/task_kinds.cpp
  src/workspace.cpp
)
add_library(granflow::workflow ALIAS granflow_workflow)
target_include_directories(granflow_workflow PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# Public: what workflow's headers include (the engine's material, JSON); the rest private.
target_link_libraries(granflow_workflow PUBLIC granflow::engine nlohmann_json::nlohmann_json
                      PRIVATE granflow::eddm granflow::analysis granflow::crosscheck md4c::md4c-html)
add_dependencies(granflow_workflow granflow_build_revision granflow_code_identity)
target_link_libraries(granflow_workflow PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
