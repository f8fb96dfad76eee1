include(GoogleTest)

# One line per unit: fastwake_add_test(<name>) builds tests/<name>.cpp into its own executable.
function(fastwake_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE fastwake_solvers GTest::gtest GTest::gtest_main fastwake_warnings)
  target_compile_definitions(${name} PRIVATE
    FASTWAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FASTWAKE_EXE="$<TARGET_FILE:fastwake>")
  add_dependencies(${name} fastwake)
  if(FASTWAKE_INSTRUMENTED)
    # Listed when ctest runs, so that a sanitizer report at start-up is a failing test, not a build error.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 900)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()

fastwake_add_test(vortex_test)
fastwake_add_test(geometry_test)
fastwake_add_test(vtp_test)
fastwake_add_test(evaluator_test)
fastwake_add_test(p2p_test)
fastwake_add_test(loads_test)
fastwake_add_test(case_test)
fastwake_add_test(cli_test)
fastwake_add_test(steady_validation_test)
fastwake_add_test(kinematics_test)
fastwake_add_test(unsteady_test)
fastwake_add_test(caradonna_tung_test)
fastwake_add_test(rotor_generator_test)
fastwake_add_test(treecode_test)
fastwake_add_test(fmm_test)
fastwake_add_test(closed_body_test)
fastwake_add_test(closed_body_cli_test)
fastwake_add_test(linear_test)
fastwake_add_test(plan_test)
fastwake_add_test(share_test)
fastwake_add_test(convection_test)
fastwake_add_test(eta_test)
fastwake_add_test(frames_test)
fastwake_add_test(study_test)
fastwake_add_test(forces_test)
fastwake_add_test(sections_test)
fastwake_add_test(images_test)
fastwake_add_test(restart_test)
fastwake_add_test(import_test)
fastwake_add_test(reliability_test)

# Every VTK file read back by the VTK library (Debian's python3-vtk9), binary and ASCII.
add_test(NAME vtk.readback
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/vtk_readback.py $<TARGET_FILE:fastwake> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/vtk_readback)
set_tests_properties(vtk.readback PROPERTIES TIMEOUT 300)

# The Python module: cases from files and dicts, every evaluator on numpy arrays.
if(FASTWAKE_BUILD_PYTHON)
  add_test(NAME python.module
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_test.py $<TARGET_FILE:fastwake> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/python_test)
  set_tests_properties(python.module PROPERTIES TIMEOUT 300 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()

# The installed library: examples/ built with find_package(FastWake) against `cmake --install`
# (not under the sanitizers: the installed targets do not carry their link flags).
if(NOT FASTWAKE_INSTRUMENTED)
add_test(NAME install.examples
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/install_test -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install.examples PROPERTIES TIMEOUT 600)
endif()

# The folders' layer rule (core/ <- fmm/ <- solvers/), and proof that the check catches a breach.
add_test(NAME layers.source_tree COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layers.cmake)
add_test(NAME layers.catches_core_including_solvers
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layers/bad_core -P ${CMAKE_CURRENT_SOURCE_DIR}/layers.cmake)
set_tests_properties(layers.catches_core_including_solvers PROPERTIES
                     PASS_REGULAR_EXPRESSION "core/uses_solver.hpp: #include \"solvers/run.hpp\"")


# Runs under `mpirun -np 2` on loopback against one process (tests/mpi/same_loads.sh, docs/mpi.md):
# the default rotor case (direct summation, and the FMM at 1e-6), and the long-wake case (auto:
# direct, then the FMM at 1e-2 with cut segments, the error watch, a checkpoint and --restart),
# and a rotor over the ground (image segments, Kutta-Joukowski loads from split edge velocities).
# OpenMPI's mpirun (the script's --oversubscribe and OMPI_* settings are OpenMPI's).
if(FASTWAKE_MPI AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE fastwake_mpiexec_version ERROR_QUIET)
  if(NOT fastwake_mpiexec_version MATCHES "Open MPI|OpenRTE")
    message(STATUS "${MPIEXEC_EXECUTABLE} is not OpenMPI's: the mpi.* tests are left out")
    set(MPIEXEC_EXECUTABLE "")
  endif()
endif()
if(FASTWAKE_MPI AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  foreach(t IN ITEMS
      "rotor_direct|cases/caradonna-tung/collective-8.toml|--set|simulation.revolutions=3"
      "rotor_fmm|cases/caradonna-tung/collective-8.toml|--set|simulation.revolutions=3|--set|solver.evaluator=fmm"
      "long_wake|cases/caradonna-tung/long-wake.toml|--set|simulation.revolutions=5|--set|output.checkpoint_every=72|--set|solver.fmm.verify_every=18"
      "ground_kutta_joukowski|cases/ground-effect/rotor.toml|--set|simulation.revolutions=4")
    string(REPLACE "|" ";" args "${t}")
    list(POP_FRONT args name case_file)
    add_test(NAME mpi.${name}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/same_loads.sh $<TARGET_FILE:fastwake> ${MPIEXEC_EXECUTABLE}
                     ${CMAKE_CURRENT_BINARY_DIR}/mpi/${name} ${PROJECT_SOURCE_DIR}/${case_file} ${args})
    set_tests_properties(mpi.${name} PROPERTIES TIMEOUT 600 PROCESSORS 2)
  endforeach()
  # A numerical fault (exit code 3) stops every process at the same step; rank 0 keeps the rows.
  add_test(NAME mpi.fault_collision
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/same_loads.sh $<TARGET_FILE:fastwake> ${MPIEXEC_EXECUTABLE}
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi/fault_collision ${CMAKE_CURRENT_SOURCE_DIR}/mpi/collision.toml)
  set_tests_properties(mpi.fault_collision PROPERTIES TIMEOUT 300 PROCESSORS 2 ENVIRONMENT FASTWAKE_EXPECT_CODE=3)
  # What an MPI launch refuses (exit code 2): different P2P kernels, commands other than run.
  add_test(NAME mpi.refusals
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/refusals.sh $<TARGET_FILE:fastwake> ${MPIEXEC_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR}/cases/caradonna-tung/collective-8.toml ${CMAKE_CURRENT_BINARY_DIR}/mpi/refusals)
  set_tests_properties(mpi.refusals PROPERTIES TIMEOUT 300 PROCESSORS 2)
endif()
