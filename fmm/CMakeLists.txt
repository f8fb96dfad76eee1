add_library(fastwake_fmm
  evaluator.cpp
  p2p.cpp
  octree.cpp
  expansion.cpp
  treecode.cpp
  fmm.cpp
)
target_include_directories(fastwake_fmm PUBLIC ${PROJECT_SOURCE_DIR})
# sqrt without errno and divisions that may be evaluated in masked-off SIMD lanes let the
# direct kernel vectorise. This is not -ffast-math: IEEE results, evaluation order and NaN/Inf
# handling are unchanged (FastWake never enables floating-point traps). No FMA contraction, so the
# AVX-512 / AVX2 / baseline clones of the kernel give identical bits.
target_compile_options(fastwake_fmm PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
target_link_libraries(fastwake_fmm PUBLIC fastwake_core OpenMP::OpenMP_CXX PRIVATE fastwake_warnings)
