cmake_minimum_required(VERSION 3.22)
project(granflow VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the engines are hot loops.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRANFLOW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRANFLOW_NATIVE "Optimise for the building machine (-march=native)" OFF)
# Tests only when granflow is the project being built (not inside another via add_subdirectory).
option(GRANFLOW_BUILD_TESTS "Build the Catch2 tests" ${PROJECT_IS_TOP_LEVEL})
option(GRANFLOW_FUZZ "Build the libFuzzer targets (clang only)" OFF)

option(GRANFLOW_WERROR "Treat warnings in granflow's own sources as errors (CI)" OFF)
# Warnings are a property of granflow's targets (each links granflow_warnings PRIVATE), not
# of the directory: a project that embeds granflow keeps its own.
add_library(granflow_warnings INTERFACE)
target_compile_options(granflow_warnings INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 at -O3 warns falsely (-Wrestrict) inside std::string concatenation (GCC bugs
# 105329, 105651, fixed in 13); that one diagnostic is off there, everything else stays on.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(granflow_warnings INTERFACE -Wno-restrict)
endif()
if(GRANFLOW_WERROR)
  target_compile_options(granflow_warnings INTERFACE -Werror)
endif()
# No -ffast-math: results must be bit-identical across runs and restarts, and
# the reference paths compare against the fast ones exactly.
# No contraction of a * b + c into an FMA either (GCC contracts by default in GNU modes,
# clang within an expression): the pair kernels (engine/src/pair_kernel.hpp) give the same
# bits as the scalar loop only if every product is rounded on its own, in every kernel.
add_compile_options(-ffp-contract=off)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(GRANFLOW_NATIVE)
  add_compile_options(-march=native)
endif()
if(GRANFLOW_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()
if(GRANFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GSL REQUIRED)
find_package(md4c CONFIG REQUIRED)  # libmd4c-dev, libmd4c-html0-dev: the HTML report

# The engine version enters every task identity (workflow) and every output header.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/granflow/version.hpp @ONLY)
# Provenance (every task record, the report, --version): the compiler, the build type and
# flags, and md4c's version here; the git revision at every build (workflow/CMakeLists.txt).
get_directory_property(_options COMPILE_OPTIONS)
get_target_property(_warnings granflow_warnings INTERFACE_COMPILE_OPTIONS)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _type)
string(JOIN " " GRANFLOW_BUILD_FLAGS ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_type}} ${_options}
       ${_warnings})
string(STRIP "${GRANFLOW_BUILD_FLAGS}" GRANFLOW_BUILD_FLAGS)
find_package(PkgConfig QUIET)
set(GRANFLOW_MD4C_VERSION unknown)
if(PkgConfig_FOUND)
  pkg_check_modules(GRANFLOW_MD4C_PC QUIET md4c)
  if(GRANFLOW_MD4C_PC_FOUND)
    set(GRANFLOW_MD4C_VERSION ${GRANFLOW_MD4C_PC_VERSION})
  endif()
endif()
configure_file(cmake/build_config.hpp.in ${PROJECT_BINARY_DIR}/generated/granflow/build_config.hpp
               @ONLY)
# The quick study is built in: `granflow make` with no manifest runs it.
file(READ ${PROJECT_SOURCE_DIR}/manifests/quick.json GRANFLOW_QUICK_MANIFEST)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS manifests/quick.json)
configure_file(cmake/default_manifest.hpp.in
               ${PROJECT_BINARY_DIR}/generated/granflow/default_manifest.hpp @ONLY)
# The paper's numbers, one data file: built in for the report's fidelity table.
file(READ ${PROJECT_SOURCE_DIR}/data/paper-reference.json GRANFLOW_PAPER_REFERENCE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS data/paper-reference.json)
configure_file(cmake/paper_reference.hpp.in
               ${PROJECT_BINARY_DIR}/generated/granflow/paper_reference.hpp @ONLY)

# The Python module (docs/python.md), when Debian's pybind11 and the Python headers are
# there: the system interpreter first (the one with Debian's NumPy, pandas and pytest); the
# libraries are then position-independent, to link into it.
option(GRANFLOW_PYTHON "Build the Python module when pybind11 and the Python headers are found" ON)
if(GRANFLOW_PYTHON)
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    set(GRANFLOW_PYTHON_MODULE ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  else()
    message(STATUS "granflow: no pybind11-dev or python3-dev: the Python module is not built")
  endif()
endif()

add_subdirectory(geometry)
add_subdirectory(engine)
add_subdirectory(analysis)
add_subdirectory(eddm)
add_subdirectory(crosscheck)
add_subdirectory(workflow)
add_subdirectory(apps)
if(GRANFLOW_PYTHON_MODULE)
  add_subdirectory(python)
endif()

# The layers (ARCHITECTURE.md): a library that links or includes a layer not listed for it
# stops the configure. Neither engine uses the other.
include(cmake/check_layers.cmake)
granflow_check_layer(geometry geometry ALLOWED)
granflow_check_layer(engine engine ALLOWED geometry)
granflow_check_layer(eddm eddm ALLOWED geometry)
granflow_check_layer(analysis analysis ALLOWED geometry)
granflow_check_layer(crosscheck crosscheck ALLOWED geometry engine eddm)
granflow_check_layer(workflow workflow ALLOWED geometry engine eddm analysis crosscheck)

# Installation: the granflow binary, the libraries with their headers, and a CMake package
# (find_package(granflow) gives granflow::geometry, ::engine, ::analysis, ::eddm,
# ::crosscheck, ::workflow); the shipped manifests and docs under share/granflow.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(GRANFLOW_LIBRARIES granflow_geometry granflow_engine granflow_analysis granflow_eddm
                       granflow_crosscheck granflow_workflow)
foreach(lib IN LISTS GRANFLOW_LIBRARIES)
  string(REPLACE "granflow_" "" short ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${short})
  target_include_directories(${lib} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
install(TARGETS granflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${GRANFLOW_LIBRARIES} EXPORT granflowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(dir geometry engine analysis eddm crosscheck workflow)
  install(DIRECTORY ${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(DIRECTORY ${PROJECT_BINARY_DIR}/generated/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT granflowTargets NAMESPACE granflow::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granflow)
configure_package_config_file(cmake/granflowConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/granflowConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granflow)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granflowConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granflowConfig.cmake
              ${PROJECT_BINARY_DIR}/granflowConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granflow)
install(DIRECTORY manifests docs data DESTINATION ${CMAKE_INSTALL_DATADIR}/granflow)

if(GRANFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(GRANFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
