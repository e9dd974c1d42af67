# Google Benchmark programs; figures go to docs/BENCHMARKS.md with their command and machine.
add_executable(stagekit_bench stagekit_bench.cpp)
target_link_libraries(stagekit_bench PRIVATE metroloc_stagekit benchmark::benchmark)
