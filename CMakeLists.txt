cmake_minimum_required(VERSION 3.25)
project(onyx VERSION 0.1 LANGUAGES CXX)

set(ONYX_CXX_REQUESTED "" CACHE STRING "compiler asked for by tools/run (to detect a change)")
option(ONYX_WERROR "treat warnings as errors" ON)
option(ONYX_BUILD_TESTS "build the GoogleTest suite" ON)
option(ONYX_BUILD_BENCH "build the Google Benchmark programs" ON)
option(ONYX_BUILD_PEER "build the peer harness against Mesa's OSMesa (bench/peer; needs libosmesa6-dev)" ON)
option(ONYX_FUZZ "build the libFuzzer targets with ASan and UBSan (clang only; tools/fuzz.sh)" OFF)
option(ONYX_SANITIZE "build everything with AddressSanitizer and UndefinedBehaviorSanitizer (UB fails; tools/run with SANITIZE=1)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Position-independent code everywhere: the Python module (a shared object) links the static
# libraries (Debian's compilers make position-independent executables already).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Determinism: no fused multiply-add contraction, no fast-math, plain x86-64 code generation
# (DESIGN.md rule 4: the same bits for g++ and clang++, with and without wide SIMD units).
add_library(onyx_options INTERFACE)
target_compile_options(onyx_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -ffp-contract=off -fno-fast-math)
if(ONYX_WERROR)
  target_compile_options(onyx_options INTERFACE -Werror)
endif()
target_include_directories(onyx_options INTERFACE ${CMAKE_SOURCE_DIR})
# What a program built against the installed libraries needs of the above (cmake/install.cmake):
# the headers' root and the determinism flags (the API headers' inline formulas must round as the
# libraries do), none of the warnings. Built in the tree, every library links it through
# onyx_options' users as well.
add_library(onyx_determinism INTERFACE)
target_compile_options(onyx_determinism INTERFACE -ffp-contract=off -fno-fast-math)
target_include_directories(onyx_determinism INTERFACE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                                                      $<INSTALL_INTERFACE:include/onyx>)
target_compile_features(onyx_determinism INTERFACE cxx_std_20)
if(ONYX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ONYX_FUZZ needs clang++ (libFuzzer)")
  endif()
  target_compile_options(onyx_options INTERFACE -fsanitize=address,undefined,fuzzer-no-link
    -fno-sanitize-recover=undefined -g)
  target_link_options(onyx_options INTERFACE -fsanitize=address,undefined)
endif()
# The whole suite under ASan and UBSan (.ci/run's clang++ build; tools/run with SANITIZE=1): every
# target, tests and modules included, and every undefined behaviour stops the program (no
# recovery), so a test that meets one fails. Line tables only, for the reports' stacks. Tests'
# time limits are multiplied by ONYX_TEST_TIMEOUT_SCALE (tests/CMakeLists.txt).
if(ONYX_SANITIZE)
  if(ONYX_FUZZ)
    message(FATAL_ERROR "ONYX_SANITIZE and ONYX_FUZZ: choose one (the fuzz build is sanitized already)")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
    $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=address,undefined)
  set(ONYX_TEST_TIMEOUT_SCALE 3)
else()
  set(ONYX_TEST_TIMEOUT_SCALE 1)
endif()

find_package(glm REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's OpenImageIO CMake config is broken (names a missing OpenCV include dir): pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(nlohmann_json REQUIRED)
find_package(TinyGLTF REQUIRED)

add_subdirectory(framebuffer)
add_subdirectory(raster)
add_subdirectory(pipeline)
add_subdirectory(scenes)
add_subdirectory(techniques)
add_subdirectory(io)
add_subdirectory(techniques/frame)
add_subdirectory(bench/reference)  # the reference ray tracer (onyx reference)
add_subdirectory(bench/studies)
if(ONYX_BUILD_PEER)
  add_subdirectory(bench/peer)  # onyx and Mesa on the same command streams (onyx_peer)
endif()
add_subdirectory(tools)
# Not under the sanitizers: an ASan module cannot be loaded into Debian's Python (the ASan runtime
# must come first in the process); the g++ suite tests the module.
if(ONYX_SANITIZE OR ONYX_FUZZ)
  set(ONYX_PYTHON_DEFAULT OFF)
else()
  set(ONYX_PYTHON_DEFAULT ON)
endif()
option(ONYX_BUILD_PYTHON "build the onyx Python module (python/; needs pybind11-dev, python3-dev, python3-numpy)"
       ${ONYX_PYTHON_DEFAULT})
if(ONYX_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(ONYX_FUZZ)
  add_executable(trace_fuzz tests/fuzz/trace_fuzz.cpp)
  target_link_libraries(trace_fuzz PRIVATE onyx_pipeline)
  target_link_options(trace_fuzz PRIVATE -fsanitize=fuzzer)
  add_executable(gltf_fuzz tests/fuzz/gltf_fuzz.cpp)
  target_link_libraries(gltf_fuzz PRIVATE onyx_scenes)
  target_link_options(gltf_fuzz PRIVATE -fsanitize=fuzzer)
endif()

include(cmake/install.cmake)  # cmake --install: the libraries, headers, onyx and onyxConfig.cmake

if(ONYX_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ONYX_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench/micro)
endif()
