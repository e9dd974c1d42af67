# metroloc-evaluate: trajectory accuracy by the standard definitions (standalone on two files; the
# run-folder mode, --run, comes later).
metroloc_stage(evaluate evaluate_main.cpp standalone_evaluation.cpp)
target_link_libraries(metroloc-evaluate PRIVATE metroloc_evaluation metroloc_trajectory_formats)
