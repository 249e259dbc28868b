add_executable(granflow
  bench_eddm.cpp
  cli.cpp
  cmd_bench.cpp
  cmd_convert.cpp
  cmd_crosscheck.cpp
  cmd_hard_gas.cpp
  cmd_make.cpp
  cmd_prepare.cpp
  cmd_shear.cpp
  main.cpp
)
target_link_libraries(granflow PRIVATE granflow::engine granflow::eddm granflow::crosscheck granflow::workflow Boost::program_options)
target_link_libraries(granflow PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
