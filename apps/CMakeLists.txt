add_executable(granflow
  cli.cpp
  cmd_bench.cpp
  cmd_convert.cpp
  cmd_make.cpp
  cmd_prepare.cpp
  cmd_shear.cpp
  main.cpp
)
target_link_libraries(granflow PRIVATE granflow::engine granflow::workflow Boost::program_options)
