include(GoogleTest)

# One line per unit: fastwake_add_test(<name>) builds tests/<name>.cpp into its own executable.
function(fastwake_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE fastwake_solvers GTest::gtest GTest::gtest_main fastwake_warnings)
  target_compile_definitions(${name} PRIVATE
    FASTWAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FASTWAKE_EXE="$<TARGET_FILE:fastwake>")
  add_dependencies(${name} fastwake)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

fastwake_add_test(vortex_test)
fastwake_add_test(geometry_test)
fastwake_add_test(evaluator_test)
fastwake_add_test(loads_test)
fastwake_add_test(case_test)
fastwake_add_test(cli_test)
fastwake_add_test(steady_validation_test)
fastwake_add_test(kinematics_test)
fastwake_add_test(unsteady_test)
fastwake_add_test(caradonna_tung_test)
fastwake_add_test(rotor_generator_test)
fastwake_add_test(treecode_test)
fastwake_add_test(closed_body_test)
fastwake_add_test(closed_body_cli_test)
fastwake_add_test(linear_test)
