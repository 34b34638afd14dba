# The face: the onyx command line (render, replay, scenes, compare, sweep, reference).
add_executable(onyx onyx.cpp)
target_link_libraries(onyx PRIVATE onyx_frame onyx_io onyx_reference onyx_studies)

# onyx view's window (tools/view; SDL2, Dear ImGui's static archive and its SDL2 and OpenGL2
# backends, libGL): a program of its own, onyx-view, that `onyx view` runs, so the onyx command
# never loads a windowing library (docs/decisions.md, "The viewer").
option(ONYX_BUILD_VIEWER "build onyx view (needs libsdl2-dev, libimgui-dev, libgl-dev)" ON)
add_library(onyx_view_core STATIC view/session.cpp view/navigation.cpp view/script.cpp view/pass_order.cpp)
target_link_libraries(onyx_view_core PUBLIC onyx_frame onyx_io onyx_options Threads::Threads)
if(ONYX_BUILD_VIEWER)
  find_package(SDL2 REQUIRED)
  find_package(OpenGL REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  add_executable(onyx-view view/main.cpp view/app.cpp)
  target_link_libraries(onyx-view PRIVATE onyx_view_core SDL2::SDL2 PkgConfig::IMGUI OpenGL::GL)
  add_dependencies(onyx onyx-view)
endif()
