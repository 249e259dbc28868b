# The Python module: built when Debian's pybind11 (pybind11-dev) and the Python headers
# (python3-dev) are there; the package lands in <build>/python/granflow.
# NO_EXTRAS: no link-time optimisation of the module (the engine library it links is not
# LTO-built, so it gains nothing, and GCC's LTO warns about its serial LTRANS jobs).
pybind11_add_module(_granflow NO_EXTRAS module.cpp)
target_link_libraries(_granflow PRIVATE granflow::engine)
set_target_properties(_granflow PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                                           ${PROJECT_BINARY_DIR}/python/granflow)
configure_file(granflow/__init__.py ${PROJECT_BINARY_DIR}/python/granflow/__init__.py COPYONLY)
target_link_libraries(_granflow PRIVATE $<BUILD_INTERFACE:granflow_warnings>)
