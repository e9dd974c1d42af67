# Google Benchmark programs; figures go to docs/BENCHMARKS.md with their command and machine.
add_executable(stagekit_bench stagekit_bench.cpp)
target_link_libraries(stagekit_bench PRIVATE metroloc_stagekit benchmark::benchmark)
add_executable(sim_scene_bench sim_scene_bench.cpp)
target_link_libraries(sim_scene_bench PRIVATE metroloc_sim_scene TBB::tbb benchmark::benchmark)
add_executable(ingest_bench ingest_bench.cpp ${PROJECT_SOURCE_DIR}/tests/ingest/sim_bag.cpp)
target_include_directories(ingest_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/ingest)
target_compile_definitions(ingest_bench PRIVATE METROLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" METROLOC_INGEST_BIN="$<TARGET_FILE:metroloc-ingest>")
target_link_libraries(ingest_bench PRIVATE metroloc_ros_formats metroloc_ingest_formats metroloc::rosbag metroloc::opencv benchmark::benchmark)
