# Files in and out of the programs: images (OpenImageIO), textures from image files, image
# comparison, JSON text, and the command line (arguments, usage errors, progress). Above the API; linked only by what reads or writes files.
add_library(onyx_io STATIC image_io.cpp stats_json.cpp texture_io.cpp image_compare.cpp cli.cpp)
target_link_libraries(onyx_io PUBLIC onyx_pipeline PkgConfig::OIIO nlohmann_json::nlohmann_json)
