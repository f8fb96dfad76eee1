# The installed FastWake as a user gets it: `cmake --install` of this build into a scratch prefix,
# then examples/ configured with find_package(FastWake), built and run (docs/library.md).
# Usage: cmake -DBUILD=<build dir> -DSOURCE=<source dir> -DSCRATCH=<scratch dir> -P tests/install_test.cmake
foreach(v BUILD SOURCE SCRATCH)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_test.cmake: pass -D${v}=...")
  endif()
endforeach()
file(REMOVE_RECURSE "${SCRATCH}")
set(prefix "${SCRATCH}/prefix")
function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok\n${out}")
endfunction()
step("install" ${CMAKE_COMMAND} --install "${BUILD}" --prefix "${prefix}")
foreach(f bin/fastwake bin/fastwake_plot.py include/fastwake/fastwake.hpp include/fastwake/core/case.hpp
          lib/python3/dist-packages/fastwake/__init__.py
          lib/cmake/FastWake/FastWakeConfig.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "install test: ${prefix}/${f} was not installed")
  endif()
endforeach()
step("configure examples/" ${CMAKE_COMMAND} -S "${SOURCE}/examples" -B "${SCRATCH}/examples" -DCMAKE_BUILD_TYPE=Release
     "-DCMAKE_PREFIX_PATH=${prefix}")
step("build examples/" ${CMAKE_COMMAND} --build "${SCRATCH}/examples")
step("run the example" "${SCRATCH}/examples/rotor_and_evaluators" "${SOURCE}/cases/caradonna-tung/collective-8.toml"
     "${SCRATCH}/run")
step("the installed fastwake" "${prefix}/bin/fastwake" --version)
step("the installed Python module" ${CMAKE_COMMAND} -E env "PYTHONPATH=${prefix}/lib/python3/dist-packages"
     /usr/bin/python3 -c "import fastwake; print('fastwake', fastwake.version, fastwake.__file__)")
