# Programs built only from an installed prefix with CMake:
#   cmake -S crates/hri-c/tests/installed -B build -DCMAKE_PREFIX_PATH=P && cmake --build build
cmake_minimum_required(VERSION 3.16)
project(hri_installed C CXX)
find_package(hri 0.1 REQUIRED)
add_executable(installed_cpp installed.cpp)
set_target_properties(installed_cpp PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_link_libraries(installed_cpp PRIVATE hri::hri)
add_executable(installed_static installed.c)
set_target_properties(installed_static PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(installed_static PRIVATE hri::hri_static)
