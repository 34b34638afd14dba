add_library(onyx_io STATIC image_io.cpp stats_json.cpp settings.cpp demo.cpp texture_io.cpp scene_render.cpp
            figure.cpp refraction_error_lib.cpp image_compare.cpp)
target_compile_definitions(onyx_io PRIVATE ONYX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(onyx_io PUBLIC onyx_techniques onyx_radiosity onyx_scenes PkgConfig::OIIO nlohmann_json::nlohmann_json)

add_executable(onyx onyx.cpp)
# The sweep of onyx sweep renders the reference itself (--reference-spp): it needs the ray tracer.
add_library(onyx_sweep STATIC sweep.cpp)
target_link_libraries(onyx_sweep PUBLIC onyx_io onyx_reference)

target_link_libraries(onyx PRIVATE onyx_io onyx_reference onyx_sweep)

add_executable(onyx_study transparency_study.cpp)
target_link_libraries(onyx_study PRIVATE onyx_io)

add_executable(onyx_ward_fit ward_fit.cpp)
target_link_libraries(onyx_ward_fit PRIVATE onyx_io)

add_executable(onyx_refraction_error refraction_error.cpp)
target_link_libraries(onyx_refraction_error PRIVATE onyx_io)

add_executable(onyx_montage montage.cpp)
target_link_libraries(onyx_montage PRIVATE onyx_io)

target_sources(onyx_io PRIVATE stability_lib.cpp)
add_executable(onyx_stability stability.cpp)
target_link_libraries(onyx_stability PRIVATE onyx_io)
