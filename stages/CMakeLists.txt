# stagekit: the command-line layer, config, run folder and manifest every stage shares.
add_library(metroloc_stagekit STATIC
  stagekit/config.cpp
  stagekit/digest.cpp
  stagekit/json_io.cpp
  stagekit/manifest.cpp
  stagekit/progress.cpp
  stagekit/stage.cpp
  stagekit/stage_folder.cpp
  ${METROLOC_VERSION_CPP})
add_dependencies(metroloc_stagekit metroloc_version_gen)
target_include_directories(metroloc_stagekit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(metroloc_stagekit PRIVATE METROLOC_DEFAULT_CONFIG_DIR="${METROLOC_CONFIG_DIR}")
target_link_libraries(metroloc_stagekit
  PUBLIC yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11 spdlog::spdlog fmt::fmt
  PRIVATE TBB::tbb OpenSSL::Crypto)

# One thin executable per stage: build/bin/metroloc-<stage>.
function(metroloc_stage name)
  add_executable(metroloc-${name} ${ARGN})
  target_link_libraries(metroloc-${name} PRIVATE metroloc_stagekit)
endfunction()

metroloc_stage(config config_main.cpp)
add_subdirectory(evaluate)
add_subdirectory(ingest)
add_subdirectory(odometry)
add_subdirectory(simulate)
add_subdirectory(refine)
add_subdirectory(export)
add_subdirectory(report)
