# The onyx Python module (pybind11, NumPy): build/python/onyx*.so, importable from the build tree
# (PYTHONPATH=build/python) and installed by cmake --install into lib/python3/dist-packages.
# Debian's Python, whose NumPy and pytest the packages install (not a pyenv or a venv on PATH).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 REQUIRED)
pybind11_add_module(onyx_python onyx_python.cpp)
target_link_libraries(onyx_python PRIVATE onyx_frame onyx_io onyx_studies $<BUILD_INTERFACE:onyx_options>)
# pybind11's own headers are system headers here: onyx's warnings are for onyx's code.
set_target_properties(onyx_python PROPERTIES OUTPUT_NAME onyx LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
include(GNUInstallDirs)
install(TARGETS onyx_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
