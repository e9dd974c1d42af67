# metroloc-refine: RUN/odometry/ + RUN/ingest/ -> RUN/refine/ (pipeline/refine).
metroloc_stage(refine refine_main.cpp refine_run.cpp)
target_include_directories(metroloc-refine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(metroloc-refine PRIVATE metroloc_refine metroloc_georef metroloc_ingest_formats
  metroloc_odometry_formats metroloc_trajectory_formats)
