# The peer harness (bench/README.md, "The peer harness"): onyx and OSMesa on the same command streams.
# OSMesa is Debian's libosmesa6-dev (tools/run installs it); its library exports the GL entry
# points itself, so nothing else is linked for GL (libGL would be glvnd's GLX dispatcher).
pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
if(NOT OSMESA_FOUND)
  find_library(OSMESA_LIBRARY NAMES OSMesa)
  find_path(OSMESA_INCLUDE_DIR NAMES GL/osmesa.h)
  if(NOT OSMESA_LIBRARY OR NOT OSMESA_INCLUDE_DIR)
    message(FATAL_ERROR "bench/peer needs OSMesa (Mesa's off-screen GL): install Debian's libosmesa6-dev "
                        "(tools/run installs it), or configure with -DONYX_BUILD_PEER=OFF")
  endif()
  add_library(PkgConfig::OSMESA UNKNOWN IMPORTED)
  set_target_properties(PkgConfig::OSMESA PROPERTIES IMPORTED_LOCATION ${OSMESA_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${OSMESA_INCLUDE_DIR})
endif()

add_library(onyx_peer_lib STATIC gl_executor.cpp workloads.cpp agreement.cpp expectations.cpp)
target_link_libraries(onyx_peer_lib PUBLIC onyx_frame onyx_io PkgConfig::OSMESA)
add_executable(onyx_peer peer.cpp)
target_link_libraries(onyx_peer PRIVATE onyx_peer_lib)
# The experiments behind docs/arithmetic.md's peer difference classes (onyx_peer_probe --help).
add_executable(onyx_peer_probe probe.cpp)
target_link_libraries(onyx_peer_probe PRIVATE onyx_peer_lib)
