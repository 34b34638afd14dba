# Every tests/*_test.cpp is one GoogleTest program; ctest runs each test case on its own.
include(GoogleTest)

# A test links the library of each folder it includes (and its tests/support headers include),
# and nothing else: one target per folder, so a framebuffer truth-table test builds without the
# frame, Embree or OpenImageIO. The first prefix that matches names the target.
set(ONYX_INCLUDE_PREFIXES tools/view/ bench/studies/ bench/reference/ techniques/frame/ techniques/radiosity
    techniques/ io/ scenes/ pipeline/ raster/ framebuffer/)
set(ONYX_PREFIX_TARGETS onyx_view_core onyx_studies onyx_reference onyx_frame onyx_radiosity
    onyx_techniques onyx_io onyx_scenes onyx_pipeline onyx_raster onyx_framebuffer)
function(onyx_included_libraries file out)
  file(STRINGS ${file} lines REGEX "^#include \"")
  set(libs)
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" inc "${line}")
    if(inc MATCHES "^tests/support/")
      onyx_included_libraries(${CMAKE_SOURCE_DIR}/${inc} sub)
      list(APPEND libs ${sub})
      continue()
    endif()
    set(i 0)
    foreach(prefix IN LISTS ONYX_INCLUDE_PREFIXES)
      string(FIND "${inc}" "${prefix}" at)
      if(at EQUAL 0)
        list(GET ONYX_PREFIX_TARGETS ${i} target)
        list(APPEND libs ${target})
        break()
      endif()
      math(EXPR i "${i} + 1")
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES libs)
  set(${out} ${libs} PARENT_SCOPE)
endfunction()

# Time limits: the plain build's, times ONYX_TEST_TIMEOUT_SCALE under the sanitizers (CMakeLists.txt).
math(EXPR ONYX_TIMEOUT "300 * ${ONYX_TEST_TIMEOUT_SCALE}")
math(EXPR ONYX_PEER_TIMEOUT "120 * ${ONYX_TEST_TIMEOUT_SCALE}")

file(GLOB ONYX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${ONYX_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  onyx_included_libraries(${src} libs)
  target_link_libraries(${name} PRIVATE ${libs} GTest::gtest_main)
  # A test that writes its own image files through OpenImageIO links it (io/ does not: it loads
  # OpenImageIO through the image file module on first use).
  file(STRINGS ${src} oiio_includes REGEX "^#include <OpenImageIO/")
  if(oiio_includes)
    target_link_libraries(${name} PRIVATE PkgConfig::OIIO)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ONYX_TIMEOUT})
endforeach()

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:onyx>)
set_tests_properties(cli PROPERTIES TIMEOUT ${ONYX_TIMEOUT})  # a shared 2-core machine under load takes over 100 s

# The command line's limits: the memory budget, trace lines and inputs, settings that do not
# apply, repeated options.
add_test(NAME cli_limits COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/limits_test.sh $<TARGET_FILE:onyx>)
set_tests_properties(cli_limits PROPERTIES TIMEOUT ${ONYX_TIMEOUT})

# Every bundled scene through the command line (render, and replay of its trace to the same hash):
# under the sanitizer build, the whole CLI path of each scene.
add_test(NAME bundled_scenes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bundled_scenes_test.sh $<TARGET_FILE:onyx>
         ${CMAKE_SOURCE_DIR}/scenes/data)
set_tests_properties(bundled_scenes PROPERTIES TIMEOUT ${ONYX_TIMEOUT})

# The outputs: streamed to stdout, FIFOs and links kept, failures named, all or none.
add_test(NAME outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outputs_test.sh $<TARGET_FILE:onyx>)
set_tests_properties(outputs PROPERTIES TIMEOUT ${ONYX_TIMEOUT})

# OpenImageIO is loaded on first use through the image file module, never at start.
add_test(NAME image_module COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/image_module_test.sh $<TARGET_FILE:onyx>)
set_tests_properties(image_module PROPERTIES TIMEOUT ${ONYX_TIMEOUT})

# bench/studies/plot.py on a tool's figure and on every figure description in docs/; skipped
# (exit 77) when matplotlib is missing (tools/run test installs python3-matplotlib).
add_test(NAME plot_py COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:onyx_ward_fit>)
set_tests_properties(plot_py PROPERTIES TIMEOUT ${ONYX_TIMEOUT} SKIP_RETURN_CODE 77)

# The Khronos glTF validator (Node.js and npm's gltf-validator, installed by the scripts into
# BUILD_DIR/npm; label "validator": ctest -LE validator skips both): the bundled scenes are valid,
# and every mutant of them that the validator refuses onyx refuses too (tests/gltf-mutants).
add_test(NAME gltf_validator COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validate_scenes.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(gltf_validator PROPERTIES TIMEOUT ${ONYX_TIMEOUT} LABELS validator)

# transparency_study_test runs the onyx_study executable.
target_compile_definitions(transparency_study_test PRIVATE ONYX_STUDY_EXE="$<TARGET_FILE:onyx_study>")
add_dependencies(transparency_study_test onyx_study)

# refraction_error_test calls the library (bench/studies/refraction_error_lib) and runs onyx_refraction_error.
target_compile_definitions(refraction_error_test PRIVATE ONYX_REFRACTION_ERROR_EXE="$<TARGET_FILE:onyx_refraction_error>")
add_dependencies(refraction_error_test onyx_refraction_error)

# The layering rule of DESIGN.md, read from every #include (tests/layering/check_layers.py), and
# the checker's own test (it must fail on a bad include). Debian's python3 (tools/run installs it).
find_program(ONYX_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT ONYX_PYTHON3)
  find_program(ONYX_PYTHON3 NAMES python3 REQUIRED)
endif()
add_test(NAME gltf_mutants COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gltf_mutants_test.sh ${CMAKE_SOURCE_DIR}
         ${CMAKE_BINARY_DIR} $<TARGET_FILE:onyx> ${ONYX_PYTHON3})
set_tests_properties(gltf_mutants PROPERTIES TIMEOUT ${ONYX_TIMEOUT} LABELS validator)
add_test(NAME layering COMMAND ${ONYX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${CMAKE_SOURCE_DIR})
add_test(NAME layering_checker COMMAND ${ONYX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers_test.py)

# settings_test compares docs/settings.md with the table it is generated from.
target_compile_definitions(settings_test PRIVATE ONYX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# A sharded sweep on a real single-node Slurm (bench/cluster/submit_sweep.sh) and with GNU
# parallel, merged and compared with the unsharded sweep: it starts root daemons, so it runs only
# when asked (ONYX_SLURM_TEST=1, as .ci/run asks) and is skipped (exit 77) otherwise.
add_test(NAME slurm_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:onyx>
         ${CMAKE_SOURCE_DIR})
set_tests_properties(slurm_sweep PROPERTIES TIMEOUT ${ONYX_TIMEOUT} SKIP_RETURN_CODE 77)

# The tree is formatted by the committed .clang-format (tests/format_check.sh; skipped, exit 77,
# where clang-format is missing).
add_test(NAME format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(format PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${ONYX_TIMEOUT})

# The scene benchmarks (onyx_bench's BM_Scene, bench/micro/scene_bench.hpp) count what onyx render
# --stats reports: each runs once at 48x32 and its counters are checked against the --stats of the
# command line in its label; and bench/compare.py on two results (tests/scene_bench_test.py).
if(ONYX_BUILD_BENCH)
  add_test(NAME scene_bench COMMAND ${ONYX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scene_bench_test.py
           $<TARGET_FILE:onyx_bench> $<TARGET_FILE:onyx> ${CMAKE_SOURCE_DIR}/bench/compare.py)
  set_tests_properties(scene_bench PROPERTIES TIMEOUT ${ONYX_TIMEOUT})
endif()

# The peer harness's agreement part (bench/peer, built unless ONYX_BUILD_PEER=OFF): every workload
# at 128x128 through onyx and Mesa's llvmpipe, once, checked against the difference classes of
# docs/arithmetic.md ("The peer agreement"). No timing is asserted.
if(TARGET onyx_peer)
  add_test(NAME peer_agreement COMMAND onyx_peer --size 128 --threads 2 --agreement-only --check
           --json ${CMAKE_BINARY_DIR}/peer_agreement.json)
  set_tests_properties(peer_agreement PROPERTIES TIMEOUT ${ONYX_PEER_TIMEOUT})
  if(ONYX_SANITIZE)  # Mesa's own leaks (tests/sanitizer/lsan.supp)
    set_tests_properties(peer_agreement PROPERTIES
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/lsan.supp:print_suppressions=0")
  endif()
endif()

# onyx view's window under Xvfb (the test starts it with xvfb-run): scripted sessions against
# onyx render and --dump-passes.
if(ONYX_BUILD_VIEWER)
  add_test(NAME view_window COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_test.sh $<TARGET_FILE:onyx>)
  set_tests_properties(view_window PROPERTIES TIMEOUT ${ONYX_TIMEOUT})
endif()

# onyx as a library: installed into a temporary prefix, examples/ built against it and run.
# Under the sanitizers the examples are built with them too (the installed libraries need their runtime).
if(ONYX_SANITIZE)
  set(ONYX_EXAMPLES_FLAGS "-fsanitize=address,undefined -fno-sanitize-recover=undefined")
else()
  set(ONYX_EXAMPLES_FLAGS "")
endif()
add_test(NAME examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
         ${CMAKE_CXX_COMPILER} "${ONYX_EXAMPLES_FLAGS}")
set_tests_properties(examples PROPERTIES TIMEOUT ${ONYX_TIMEOUT})

# The Python module (python/): pytest against the command line's frames and buffers.
if(ONYX_BUILD_PYTHON)
  add_test(NAME python_module COMMAND ${ONYX_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/python/tests)
  set_tests_properties(python_module PROPERTIES TIMEOUT ${ONYX_TIMEOUT}
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ONYX=$<TARGET_FILE:onyx>")
endif()
