add_library(fastwake_core
  vortex.cpp
  geometry.cpp
  surface.cpp
  wake.cpp
  vortex_system.cpp
  loads.cpp
  generators.cpp
  closed_body.cpp
  point_search.cpp
  intersections.cpp
  mesh_io.cpp
  lifting_mesh.cpp
  guavlam.cpp
  kinematics.cpp
  case.cpp
  writers.cpp
  vtp_reader.cpp
  polar.cpp
  sections.cpp
)
target_include_directories(fastwake_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fastwake> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fastwake_core
  PUBLIC Eigen3::Eigen
  PRIVATE nanoflann::nanoflann assimp::assimp Gmsh::Gmsh OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json $<BUILD_INTERFACE:fastwake_warnings>)
target_compile_definitions(fastwake_core PRIVATE FASTWAKE_VERSION="${PROJECT_VERSION}")
