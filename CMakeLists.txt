cmake_minimum_required(VERSION 3.22)
project(FastWake VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FASTWAKE_NATIVE "Compile the project's own targets with -march=native (never for installed/CI builds)" OFF)
option(FASTWAKE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FASTWAKE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FASTWAKE_BUILD_PYTHON "Build the Python module (pybind11, python3-dev, python3-numpy)" ON)
option(FASTWAKE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (make sanitize)" OFF)
option(FASTWAKE_FUZZ "Build the libFuzzer targets of fuzz/ (clang; make fuzz)" OFF)
option(FASTWAKE_TSAN "Build everything with ThreadSanitizer (clang and its OpenMP runtime; make tsan)" OFF)
option(FASTWAKE_MPI "Build the fastwake executable for MPI launches, when MPI is found (Debian's libopenmpi-dev; docs/mpi.md)" ON)
if(FASTWAKE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FASTWAKE_FUZZ needs clang (libFuzzer): configure with the preset `fuzz`")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FASTWAKE_SANITIZE)
  # Every target, the tests' own code and mains included; any report stops the program (no recovery).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FASTWAKE_TSAN)
  # clang's OpenMP runtime (libomp) tells ThreadSanitizer about its synchronisation through the
  # OMPT tool libarcher (make tsan loads it); GCC's libgomp is not instrumented at all.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FASTWAKE_TSAN needs clang and libomp: configure with the preset `tsan`")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
# Instrumented builds: the sanitizers own malloc (tests that count allocations skip), tests are
# listed when ctest runs, and the installed-library test is left out.
if(FASTWAKE_SANITIZE OR FASTWAKE_TSAN)
  set(FASTWAKE_INSTRUMENTED ON)
  add_compile_definitions(FASTWAKE_SANITIZE)
else()
  set(FASTWAKE_INSTRUMENTED OFF)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(assimp REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(Gmsh REQUIRED)  # cmake/FindGmsh.cmake: Debian's libgmsh-dev has no CMake configuration
if(FASTWAKE_MPI)
  # Only the executable links MPI (solvers/mpi_world.cpp); without it `fastwake run` is one process.
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "MPI not found (install libopenmpi-dev): fastwake runs as one process")
  endif()
endif()

# Warnings are errors in FastWake's own targets only (never exported to users).
add_library(fastwake_warnings INTERFACE)
target_compile_options(fastwake_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
if(FASTWAKE_FUZZ OR FASTWAKE_TSAN)
  # Under the sanitizers' instrumentation clang cannot vectorise the kernels' `omp simd` loops and
  # says so (-Wpass-failed): a note on speed, not on the code.
  target_compile_options(fastwake_warnings INTERFACE -Wno-pass-failed)
endif()
if(FASTWAKE_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC's -Wmaybe-uninitialized reports libstdc++'s own <regex> and <functional> under the
  # sanitizers' instrumentation (a known false positive); the Release build keeps it an error.
  target_compile_options(fastwake_warnings INTERFACE -Wno-maybe-uninitialized)
endif()
if(FASTWAKE_NATIVE)
  target_compile_options(fastwake_warnings INTERFACE -march=native)
endif()

include(GNUInstallDirs)
# Position-independent code, so that the static libraries link into the Python module too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_subdirectory(core)
add_subdirectory(fmm)
add_subdirectory(solvers)
if(FASTWAKE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# `cmake --install`: the fastwake command (with its plotting script beside it), the libraries and
# their headers, and FastWakeConfig.cmake, so that find_package(FastWake) gives FastWake::core,
# FastWake::fmm and FastWake::solvers (docs/library.md; examples/ builds against it in a test).
set_target_properties(fastwake_core PROPERTIES EXPORT_NAME core)
set_target_properties(fastwake_fmm PROPERTIES EXPORT_NAME fmm)
set_target_properties(fastwake_solvers PROPERTIES EXPORT_NAME solvers)
install(TARGETS fastwake_core fastwake_fmm fastwake_solvers EXPORT FastWakeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS fastwake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES solvers/fastwake_plot.py DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir core fmm solvers)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fastwake/${dir} FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(FILES include/fastwake/fastwake.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fastwake)
install(EXPORT FastWakeTargets NAMESPACE FastWake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FastWake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/FastWakeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/FastWakeConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FastWake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/FastWakeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/FastWakeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/FastWakeConfigVersion.cmake
              cmake/FindGmsh.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/FastWake)

if(FASTWAKE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(FASTWAKE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(FASTWAKE_FUZZ)
  add_subdirectory(fuzz)
endif()
