add_library(onyx_io STATIC image_io.cpp stats_json.cpp demo.cpp texture_io.cpp)
target_link_libraries(onyx_io PUBLIC onyx_techniques onyx_scenes PkgConfig::OIIO nlohmann_json::nlohmann_json)

add_executable(onyx onyx.cpp)
target_link_libraries(onyx PRIVATE onyx_io)
