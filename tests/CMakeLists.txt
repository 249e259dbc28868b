find_package(Catch2 2 REQUIRED)
add_executable(granflow_tests
  main.cpp
  test_allocation.cpp
  test_collisions.cpp
  test_config_io.cpp
  test_damping.cpp
  test_engine.cpp
  test_geometry.cpp
  test_lammps_io.cpp
)
target_link_libraries(granflow_tests PRIVATE granflow::engine Catch2::Catch2)
include(Catch)
catch_discover_tests(granflow_tests)

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:granflow>)
