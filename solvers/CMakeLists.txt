add_library(fastwake_solvers
  checkpoint.cpp
  circulation_solver.cpp
  cli.cpp
  coefficients.cpp
  configuration.cpp
  convection.cpp
  describe.cpp
  eta.cpp
  influence.cpp
  linear.cpp
  near_field.cpp
  outputs.cpp
  progress.cpp
  resources.cpp
  run.cpp
  simulation.cpp
  steady.cpp
  study.cpp
  trim.cpp
  unsteady.cpp
)
target_include_directories(fastwake_solvers PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fastwake> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fastwake_solvers
  PUBLIC fastwake_fmm
  PRIVATE nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus CLI11::CLI11 $<BUILD_INTERFACE:fastwake_warnings>)
target_compile_definitions(fastwake_solvers PRIVATE FASTWAKE_VERSION="${PROJECT_VERSION}"
  PUBLIC FASTWAKE_LIBRARY_VERSION="${PROJECT_VERSION}")

# Checkpoints (solvers/checkpoint.cpp) through HDF5's C library (Debian's libhdf5-dev); CMake's
# FindHDF5 compiles a C test program, hence the C language.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
target_include_directories(fastwake_solvers PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(fastwake_solvers PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(fastwake_solvers PRIVATE ${HDF5_LIBRARIES})

# SuiteSparse UMFPACK for the near-field preconditioner (Debian's libsuitesparse-dev 5.12 ships no
# CMake config, hence find_path/find_library). Without it Eigen's SparseLU factorises instead.
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse)
find_library(UMFPACK_LIBRARY umfpack)
find_library(SUITESPARSE_AMD_LIBRARY amd)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig)
if(UMFPACK_INCLUDE_DIR AND UMFPACK_LIBRARY AND SUITESPARSE_AMD_LIBRARY AND SUITESPARSE_CONFIG_LIBRARY)
  message(STATUS "UMFPACK: ${UMFPACK_LIBRARY}")
  set_source_files_properties(near_field.cpp PROPERTIES COMPILE_DEFINITIONS FASTWAKE_HAVE_UMFPACK)
  target_include_directories(fastwake_solvers PRIVATE ${UMFPACK_INCLUDE_DIR})
  target_link_libraries(fastwake_solvers PRIVATE ${UMFPACK_LIBRARY} ${SUITESPARSE_AMD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY})
else()
  message(STATUS "UMFPACK not found (install libsuitesparse-dev): the near-field preconditioner uses Eigen's SparseLU")
endif()

add_executable(fastwake main.cpp mpi_world.cpp)
target_link_libraries(fastwake PRIVATE fastwake_solvers $<BUILD_INTERFACE:fastwake_warnings>)
if(FASTWAKE_MPI AND MPI_CXX_FOUND)
  target_compile_definitions(fastwake PRIVATE FASTWAKE_HAVE_MPI)
  target_link_libraries(fastwake PRIVATE MPI::MPI_CXX)
endif()

# The plotting script (matplotlib, Debian's python3-matplotlib) lives beside the executable, where
# `fastwake plot` and `fastwake study` look for it.
configure_file(fastwake_plot.py ${CMAKE_CURRENT_BINARY_DIR}/fastwake_plot.py COPYONLY)
