# The studies of chapter 7 and the numerical-stability study: their measuring code (onyx_studies:
# the sweep, the stability and refraction-error libraries) and one executable each.
add_library(onyx_studies STATIC sweep.cpp sweep_shard.cpp stability_lib.cpp refraction_error_lib.cpp figure.cpp)
target_link_libraries(onyx_studies PUBLIC onyx_frame onyx_io onyx_reference)
# A sweep's part is stamped with the version that rendered it (bench/studies/sweep_shard.hpp).
set_property(SOURCE sweep_shard.cpp APPEND PROPERTY COMPILE_DEFINITIONS ONYX_VERSION="${PROJECT_VERSION}")

add_executable(onyx_study transparency_study.cpp)
target_link_libraries(onyx_study PRIVATE onyx_studies)
add_executable(onyx_ward_fit ward_fit.cpp)
target_link_libraries(onyx_ward_fit PRIVATE onyx_studies)
add_executable(onyx_refraction_error refraction_error.cpp)
target_link_libraries(onyx_refraction_error PRIVATE onyx_studies)
add_executable(onyx_montage montage.cpp)
target_link_libraries(onyx_montage PRIVATE onyx_io)
add_executable(onyx_stability stability.cpp)
target_link_libraries(onyx_stability PRIVATE onyx_studies)
