# libFuzzer targets (clang only; CMake preset `fuzz`, `make fuzz`; docs/reliability.md). Every
# FastWake source in this build is compiled with -fsanitize=fuzzer-no-link,address,undefined (the
# top-level CMakeLists.txt), so the fuzzer sees the readers' coverage.
foreach(target case mesh polar guavlam study vtp)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE fastwake_solvers fastwake_warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_guavlam PRIVATE FASTWAKE_FUZZ_PLATE="${PROJECT_SOURCE_DIR}/cases/guavlam/plate")
