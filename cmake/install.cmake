# cmake --install BUILD --prefix P: onyx as a library (issue 19).
#   P/include/onyx/...          the headers, rooted as in the tree ("pipeline/api.hpp")
#   P/lib/libonyx_*.a           the static libraries
#   P/lib/onyx/onyx_oiio.so     the image file module (io/image_module.cpp finds it)
#   P/bin/onyx, onyx-view       the command line and the window
#   P/share/onyx/scenes         the bundled scenes (scenes/bundled.cpp finds them)
#   P/lib/cmake/onyx/           onyxConfig.cmake, onyxConfigVersion.cmake, onyxTargets.cmake:
#                               find_package(onyx) gives onyx::framebuffer, onyx::raster,
#                               onyx::pipeline, onyx::techniques, onyx::radiosity, onyx::scenes,
#                               onyx::io, onyx::frame and onyx::testing (tests/support's helpers,
#                               with GoogleTest)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(ONYX_EXPORTED onyx_determinism onyx_framebuffer onyx_raster onyx_pipeline onyx_techniques onyx_radiosity
    onyx_scene_suite onyx_scenes onyx_io onyx_frame)
foreach(t IN LISTS ONYX_EXPORTED)
  string(REGEX REPLACE "^onyx_" "" short ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${short})
  add_library(onyx::${short} ALIAS ${t})
endforeach()

# onyx::testing: the headers of tests/support (expected pixels, quads, hardware configurations,
# error checks) over GoogleTest.
add_library(onyx_testing INTERFACE)
target_link_libraries(onyx_testing INTERFACE onyx_techniques)
set_target_properties(onyx_testing PROPERTIES EXPORT_NAME testing)
add_library(onyx::testing ALIAS onyx_testing)

install(TARGETS ${ONYX_EXPORTED} onyx_testing EXPORT onyxTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/onyx)
install(TARGETS onyx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET onyx-view)
  install(TARGETS onyx-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(TARGETS onyx_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/onyx)
foreach(dir framebuffer raster pipeline techniques scenes io tests/support)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/onyx/${dir}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/scenes/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/onyx/scenes)

install(EXPORT onyxTargets NAMESPACE onyx:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onyx)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/onyxConfig.cmake.in ${CMAKE_BINARY_DIR}/onyxConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onyx)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/onyxConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/onyxConfig.cmake ${CMAKE_BINARY_DIR}/onyxConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/onyx)
