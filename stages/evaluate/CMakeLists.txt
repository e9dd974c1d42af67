# metroloc-evaluate: trajectory accuracy by the standard definitions (standalone on two files) and
# the run-folder mode (--run: everything a run holds, against truth/ when it has one).
metroloc_stage(evaluate evaluate_main.cpp standalone_evaluation.cpp)
target_link_libraries(metroloc-evaluate PRIVATE metroloc_evaluation metroloc_trajectory_formats)
# The run-folder mode (--run): the run's files, the report and the table.
target_sources(metroloc-evaluate PRIVATE run_evaluation.cpp run_files.cpp)
target_link_libraries(metroloc-evaluate PRIVATE metroloc_run_evaluation metroloc_ingest_formats metroloc_odometry_formats)
# The map against the true surfaces: the LAS tiles through pipeline/georef, the scene rebuilt from truth/scenario.yaml.
target_sources(metroloc-evaluate PRIVATE map_tiles.cpp)
target_link_libraries(metroloc-evaluate PRIVATE metroloc_las_formats metroloc_georef metroloc_simulate TBB::tbb)
