# Map building for the export: the refined trajectory sampled per point, voxel accumulation in
# tiles by chainage, outlier filters, camera colour. Eigen and TBB only; no files, no PCL (docs/EXPORT.md says why).
add_library(metroloc_mapping STATIC
  trajectory_sampler.cpp
  huge_page_array.cpp
  voxel_grid.cpp
  outlier_filter.cpp
  tiled_accumulator.cpp
  camera_colour.cpp)
# huge_page_array: mmap/madvise (Linux), a process-wide cache of released mappings.
target_include_directories(metroloc_mapping PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_mapping PUBLIC Eigen3::Eigen PRIVATE TBB::tbb)
