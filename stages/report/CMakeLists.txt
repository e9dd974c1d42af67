# metroloc-report: RUN/evaluate/ + ingest/ + odometry/ + refine/ + export/ (+ truth/) -> RUN/report/:
# index.html and its plots, made by scripts/report.py (matplotlib, pyproj) with Debian's python3.
metroloc_stage(report report_main.cpp report_run.cpp)
target_include_directories(metroloc-report PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Where the stage finds report.py when not told otherwise (env METROLOC_SCRIPTS_DIR wins).
set(METROLOC_SCRIPTS_DIR "${CMAKE_SOURCE_DIR}/scripts" CACHE PATH "Folder of scripts/report.py")
target_compile_definitions(metroloc-report PRIVATE METROLOC_DEFAULT_SCRIPTS_DIR="${METROLOC_SCRIPTS_DIR}"
  METROLOC_PYTHON="${Python3_EXECUTABLE}")
