# Every tests/*_test.cpp is one GoogleTest program; ctest runs each test case on its own.
include(GoogleTest)
file(GLOB ONYX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${ONYX_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE onyx_io GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:onyx>)
set_tests_properties(cli PROPERTIES TIMEOUT 120)

add_test(NAME gltf_validator COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validate_scenes.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(gltf_validator PROPERTIES TIMEOUT 300)

# transparency_study_test runs the onyx_study executable.
target_compile_definitions(transparency_study_test PRIVATE ONYX_STUDY_EXE="$<TARGET_FILE:onyx_study>")
add_dependencies(transparency_study_test onyx_study)

# refraction_error_test calls the library (tools/refraction_error_lib) and runs onyx_refraction_error.
target_compile_definitions(refraction_error_test PRIVATE ONYX_REFRACTION_ERROR_EXE="$<TARGET_FILE:onyx_refraction_error>")
add_dependencies(refraction_error_test onyx_refraction_error)

# reference_test drives the reference ray tracer (bench/reference).
target_link_libraries(reference_test PRIVATE onyx_reference)

# sweep_test runs the sweep (tools/sweep.hpp), which renders references itself.
target_link_libraries(sweep_test PRIVATE onyx_sweep)

# settings_test compares docs/settings.md with the table it is generated from.
target_compile_definitions(settings_test PRIVATE ONYX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
