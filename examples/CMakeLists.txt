# Programs built against an installed FastWake:
#   cmake --install build/release --prefix /opt/fastwake
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=/opt/fastwake && cmake --build build/examples
cmake_minimum_required(VERSION 3.22)
project(FastWakeExamples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(FastWake 0.1 REQUIRED)
add_executable(rotor_and_evaluators rotor_and_evaluators.cpp)
target_link_libraries(rotor_and_evaluators PRIVATE FastWake::solvers)
