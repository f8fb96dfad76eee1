# The Python module (docs/python.md): fastwake._core through pybind11 (Debian's pybind11-dev),
# beside the pure-Python package fastwake/, both in <build>/python/fastwake for PYTHONPATH.
# Debian's interpreter: it is the one that sees Debian's python3-numpy (a pyenv python3 earlier on
# PATH does not).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the module (Debian's)")
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(fastwake_python NO_EXTRAS module.cpp)
set_target_properties(fastwake_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fastwake)
target_link_libraries(fastwake_python PRIVATE fastwake_solvers $<BUILD_INTERFACE:fastwake_warnings>)
configure_file(fastwake/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/fastwake/__init__.py COPYONLY)

# Installed where Debian's python3 looks for packages under a prefix (/usr/local/lib/python3/dist-packages
# for the default prefix; PYTHONPATH=<prefix>/lib/python3/dist-packages for another).
install(TARGETS fastwake_python LIBRARY DESTINATION lib/python3/dist-packages/fastwake)
install(FILES fastwake/__init__.py DESTINATION lib/python3/dist-packages/fastwake)
