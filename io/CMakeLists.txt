# Files in and out of the programs: images, textures from image files, image comparison, JSON
# text, and the command line (arguments, usage errors, progress). Above the API; linked only by what reads or writes files.
include(GNUInstallDirs)

# OpenImageIO is linked by the image file module alone, a MODULE library that onyx_io loads with
# dlopen on the first image read or written: a program start pays nothing for its ~260 shared
# libraries (docs/decisions.md, "Image files through a module loaded on first use").
# The module's place relative to the executables, the same in the build tree and in an install
# (io/image_module.cpp, image_module_path): from <bindir> to <libdir>/onyx/onyx_oiio.so.
file(RELATIVE_PATH ONYX_OIIO_MODULE_FROM_EXE ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/onyx/onyx_oiio.so)
cmake_path(ABSOLUTE_PATH ONYX_OIIO_MODULE_FROM_EXE BASE_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} NORMALIZE
           OUTPUT_VARIABLE ONYX_OIIO_MODULE_BUILD_PATH)
cmake_path(GET ONYX_OIIO_MODULE_BUILD_PATH PARENT_PATH ONYX_OIIO_MODULE_BUILD_DIR)
add_library(onyx_oiio MODULE oiio_module.cpp)
target_link_libraries(onyx_oiio PRIVATE onyx_options PkgConfig::OIIO)
set_target_properties(onyx_oiio PROPERTIES PREFIX "" OUTPUT_NAME onyx_oiio
                      LIBRARY_OUTPUT_DIRECTORY ${ONYX_OIIO_MODULE_BUILD_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

add_library(onyx_io STATIC image_io.cpp image_file.cpp image_module.cpp output_file.cpp stats_json.cpp texture_io.cpp
            image_compare.cpp cli.cpp)
target_link_libraries(onyx_io PUBLIC onyx_pipeline nlohmann_json::nlohmann_json PRIVATE ${CMAKE_DL_LIBS})
set_source_files_properties(image_module.cpp PROPERTIES COMPILE_DEFINITIONS
  "ONYX_OIIO_MODULE_FROM_EXE=\"${ONYX_OIIO_MODULE_FROM_EXE}\";ONYX_OIIO_MODULE_BUILD=\"${ONYX_OIIO_MODULE_BUILD_PATH}\";ONYX_OIIO_MODULE_INSTALL=\"${CMAKE_INSTALL_FULL_LIBDIR}/onyx/onyx_oiio.so\"")
# Whatever links onyx_io can read and write images from the build tree: the module is built first.
add_dependencies(onyx_io onyx_oiio)
