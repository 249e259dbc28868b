add_library(granflow_analysis
  src/bootstrap.cpp
  src/central_relaxation.cpp
  src/derived.cpp
  src/fabric_orientation.cpp
  src/fit_result.cpp
  src/fit_support.cpp
  src/local_fits.cpp
  src/nonlocal_phases.cpp
  src/relaxation.cpp
  src/scaling.cpp
  src/steady_fits.cpp
)
add_library(granflow::analysis ALIAS granflow_analysis)
target_include_directories(granflow_analysis PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(granflow_analysis PUBLIC granflow::geometry GSL::gsl)
target_link_libraries(granflow_analysis PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
