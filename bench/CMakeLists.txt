add_executable(direct_benchmark direct_benchmark.cpp)
target_link_libraries(direct_benchmark PRIVATE fastwake_fmm benchmark::benchmark fastwake_warnings)

add_executable(evaluator_sweep evaluator_sweep.cpp)
target_link_libraries(evaluator_sweep PRIVATE fastwake_fmm nlohmann_json::nlohmann_json fastwake_warnings)

add_executable(fma_peak fma_peak.cpp)
target_include_directories(fma_peak PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fma_peak PRIVATE benchmark::benchmark OpenMP::OpenMP_CXX fastwake_warnings)

add_executable(operator_benchmark operator_benchmark.cpp)
target_link_libraries(operator_benchmark PRIVATE fastwake_fmm benchmark::benchmark fastwake_warnings)

add_executable(closed_body closed_body.cpp)
target_link_libraries(closed_body PRIVATE fastwake_solvers nlohmann_json::nlohmann_json fastwake_warnings)

add_executable(plan_reuse plan_reuse.cpp)
target_link_libraries(plan_reuse PRIVATE fastwake_solvers benchmark::benchmark fastwake_warnings)
