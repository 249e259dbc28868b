find_package(Catch2 2 REQUIRED)
add_executable(granflow_tests
  main.cpp
  test_aggregate.cpp
  test_allocation.cpp
  test_analysis_bootstrap.cpp
  test_analysis_central.cpp
  test_analysis_local.cpp
  test_analysis_nonlocal.cpp
  test_analysis_relaxation.cpp
  test_analysis_steady.cpp
  test_collisions.cpp
  test_config_io.cpp
  test_damping.cpp
  test_eddm_core.cpp
  test_crosscheck.cpp
  test_eddm_dissipation.cpp
  test_eddm_eos.cpp
  test_eddm_reference.cpp
  test_eddm_stiff_limit.cpp
  test_eddm_walls.cpp
  test_fit_task.cpp
  test_fits_document.cpp
  test_engine.cpp
  test_geometry.cpp
  test_lammps_io.cpp
  test_report.cpp
  test_slurm.cpp
  test_steady_checkpoint.cpp
  test_prepare_checkpoint.cpp
  test_steady_sampler.cpp
  test_validation.cpp
  test_workflow.cpp
)
target_link_libraries(granflow_tests PRIVATE granflow::analysis granflow::engine granflow::eddm granflow::crosscheck granflow::workflow Catch2::Catch2)
target_compile_definitions(granflow_tests PRIVATE GRANFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The per-kind source lists of the code identities (workflow/CMakeLists.txt).
target_compile_definitions(granflow_tests PRIVATE
  GRANFLOW_CODE_INPUTS="${PROJECT_BINARY_DIR}/generated-src/code_identity_inputs.cmake")
include(Catch)
catch_discover_tests(granflow_tests)

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:granflow>
         ${PROJECT_SOURCE_DIR}/manifests)
add_test(NAME workflow_make COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow/test_make.sh
         $<TARGET_FILE:granflow> ${PROJECT_SOURCE_DIR}/manifests)
set_tests_properties(cli workflow_make PROPERTIES LABELS script)
# Installed and embedded: cmake --install, a project using the package, add_subdirectory.
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake/test_install.sh
         ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install PROPERTIES LABELS script)
# The build's dirty flag: source changes count, the pipeline's reports/ and runs/ do not.
add_test(NAME build_revision COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake/test_build_revision.sh
         ${PROJECT_SOURCE_DIR})
set_tests_properties(build_revision PROPERTIES LABELS script SKIP_RETURN_CODE 77)
# The layering check of ARCHITECTURE.md can fail (an engine linking or including the other).
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmake/test_layering.sh
         ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS script)
# The Slurm executor on a real one-node cluster: only with GRANFLOW_TEST_SLURM=1 (else
# skipped); .ci/run starts the cluster (scripts/slurm-local) and runs `ctest -L slurm`.
add_test(NAME workflow_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow/test_slurm.sh
         $<TARGET_FILE:granflow> ${PROJECT_SOURCE_DIR}/manifests)
set_tests_properties(workflow_slurm PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 900)
# An independent re-fit (SciPy, Debian's python3-scipy) of tau_2 from the committed quick
# report's series: it must agree with the report at every state point (skipped without SciPy).
find_program(GRANFLOW_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GRANFLOW_PYTHON3)
  find_program(GRANFLOW_PYTHON3 python3)
endif()
if(GRANFLOW_PYTHON3)
  add_test(NAME refit_tau2_quick
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/refit/refit_tau2.py
                   ${PROJECT_SOURCE_DIR}/reports/quick H1)
  add_test(NAME refit_tau2_medium
           COMMAND ${GRANFLOW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/refit/refit_tau2.py
                   ${PROJECT_SOURCE_DIR}/reports/medium H1)
  set_tests_properties(refit_tau2_quick refit_tau2_medium PROPERTIES LABELS script
                       SKIP_RETURN_CODE 77)
endif()
# The Python module (pytest, Debian's python3-pytest), with the session of docs/python.md.
if(GRANFLOW_PYTHON_MODULE)
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES LABELS script
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()
target_link_libraries(granflow_tests PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
