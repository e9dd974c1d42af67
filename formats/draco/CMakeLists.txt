# Draco point clouds (.drc) for the export: float32 positions in a local frame, quantized, with
# the georeferencing as metadata. Draco's headers reach only draco_writer.cpp.
add_library(metroloc_draco_formats STATIC draco_writer.cpp)
target_include_directories(metroloc_draco_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metroloc_draco_formats PRIVATE metroloc::draco)
