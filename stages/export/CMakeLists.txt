# metroloc-export: RUN/refine/ + RUN/ingest/ -> RUN/export/ (pipeline/mapping, pipeline/georef,
# formats/las, formats/draco, formats/vdb; OpenCV decodes the camera images). No PCL, OpenVDB or Draco header in these files.
metroloc_stage(export export_main.cpp export_run.cpp export_tile_writer.cpp export_colour.cpp)
target_include_directories(metroloc-export PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(metroloc-export PRIVATE metroloc_mapping metroloc_georef metroloc_ingest_formats
  metroloc_odometry_formats metroloc_trajectory_formats metroloc_las_formats metroloc_draco_formats metroloc_vdb_formats
  metroloc::opencv TBB::tbb)
