add_library(fastwake_fmm
  evaluator.cpp
  p2p.cpp
  octree.cpp
  expansion.cpp
  treecode.cpp
  fmm.cpp
)
target_include_directories(fastwake_fmm PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fastwake> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# sqrt without errno and divisions that may be evaluated in masked-off SIMD lanes let the
# kernels vectorise. This is not -ffast-math: IEEE results, evaluation order and NaN/Inf
# handling are unchanged (FastWake never enables floating-point traps). No FMA contraction by the
# compiler, except in the multipole operators: the portable P2P instance repeats the scalar law's
# roundings, and the AVX2 / AVX-512 P2P instances (p2p.cpp) fuse multiply-adds explicitly with
# intrinsics, where the code says so. The multipole operators (expansion.cpp) let the compiler fuse
# in their AVX2 / AVX-512 clones (the M2P's recurrence runs ≈ 1/3 fewer vector operations); their
# last bits then differ between instruction sets, as the P2P kernel's already do.
target_compile_options(fastwake_fmm PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
set_source_files_properties(expansion.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=fast)
target_link_libraries(fastwake_fmm PUBLIC fastwake_core OpenMP::OpenMP_CXX PRIVATE $<BUILD_INTERFACE:fastwake_warnings>)
