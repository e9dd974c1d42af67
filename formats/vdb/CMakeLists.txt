# OpenVDB files (.vdb) for the export: a density grid and a point data grid with attributes.
# OpenVDB's headers reach only vdb_writer.cpp.
add_library(metroloc_vdb_formats STATIC vdb_writer.cpp)
target_include_directories(metroloc_vdb_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metroloc_vdb_formats PRIVATE OpenVDB::openvdb)
