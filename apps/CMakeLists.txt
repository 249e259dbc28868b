add_executable(granflow
  cli.cpp
  cmd_bench.cpp
  cmd_convert.cpp
  cmd_prepare.cpp
  cmd_shear.cpp
  main.cpp
)
target_link_libraries(granflow PRIVATE granflow::engine Boost::program_options)
