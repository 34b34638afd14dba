# The scene frame of chapter 5 (drawwindow) over the techniques it composes, the built-in demo and
# the settings table. Textures from files (demo.texture) come through onyx_io.
add_library(onyx_frame STATIC scene_render.cpp exposure.cpp settings.cpp demo.cpp render_stats.cpp frame_figures.cpp)
target_link_libraries(onyx_frame PUBLIC onyx_techniques onyx_radiosity onyx_scenes onyx_io)
