# onyx's examples, an outside project: built against an installed onyx (cmake --install BUILD
# --prefix P; then cmake -S examples -B B -DCMAKE_PREFIX_PATH=P), as tests/examples_test.sh does.
cmake_minimum_required(VERSION 3.25)
project(onyx_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(onyx 0.1 REQUIRED)
find_package(GTest REQUIRED)
enable_testing()

# The examples' own headers are included from this folder's parent ("examples/peel/peel.hpp").
add_library(peel STATIC peel/peel.cpp)
target_include_directories(peel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(peel PUBLIC onyx::pipeline)

add_executable(peel_demo peel/peel_demo.cpp)
target_link_libraries(peel_demo PRIVATE peel onyx::testing onyx::io GTest::gtest)

add_executable(peel_test peel/peel_test.cpp)
target_link_libraries(peel_test PRIVATE peel onyx::testing GTest::gtest_main)
add_test(NAME peel_test COMMAND peel_test)

add_executable(scene_passes scene_passes/scene_passes.cpp)
target_link_libraries(scene_passes PRIVATE onyx::frame)
add_test(NAME scene_passes COMMAND scene_passes mirrors reflection.depth=2)
add_test(NAME peel_demo COMMAND peel_demo 2 5)
