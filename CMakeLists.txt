cmake_minimum_required(VERSION 3.25)
project(onyx VERSION 0.1 LANGUAGES CXX)

set(ONYX_CXX_REQUESTED "" CACHE STRING "compiler asked for by tools/run (to detect a change)")
option(ONYX_WERROR "treat warnings as errors" ON)
option(ONYX_BUILD_TESTS "build the GoogleTest suite" ON)
option(ONYX_BUILD_BENCH "build the Google Benchmark programs" ON)
option(ONYX_FUZZ "build the libFuzzer targets with ASan and UBSan (clang only; tools/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Determinism: no fused multiply-add contraction, no fast-math, plain x86-64 code generation
# (DESIGN.md rule 4: the same bits for g++ and clang++, with and without wide SIMD units).
add_library(onyx_options INTERFACE)
target_compile_options(onyx_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -ffp-contract=off -fno-fast-math)
if(ONYX_WERROR)
  target_compile_options(onyx_options INTERFACE -Werror)
endif()
target_include_directories(onyx_options INTERFACE ${CMAKE_SOURCE_DIR})
if(ONYX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ONYX_FUZZ needs clang++ (libFuzzer)")
  endif()
  target_compile_options(onyx_options INTERFACE -fsanitize=address,undefined,fuzzer-no-link
    -fno-sanitize-recover=undefined -g)
  target_link_options(onyx_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(glm REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's OpenImageIO CMake config is broken (names a missing OpenCV include dir): pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(nlohmann_json REQUIRED)

add_subdirectory(framebuffer)
add_subdirectory(raster)
add_subdirectory(pipeline)
add_subdirectory(techniques)
add_subdirectory(tools)

if(ONYX_FUZZ)
  add_executable(trace_fuzz tests/fuzz/trace_fuzz.cpp)
  target_link_libraries(trace_fuzz PRIVATE onyx_pipeline)
  target_link_options(trace_fuzz PRIVATE -fsanitize=fuzzer)
endif()

if(ONYX_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ONYX_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
