cmake_minimum_required(VERSION 3.22)
project(metroloc VERSION 0.1.0 LANGUAGES CXX)

# metroloc: offline batch mapping of metro and rail tunnels.
# Layout: pipeline/ (estimation and mapping core, no files, no CLI), formats/ (readers and
# writers, no estimation), stages/ (one thin executable per stage), tests/, bench/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(METROLOC_BUILD_TESTS "Build the tests" ON)
option(METROLOC_BUILD_BENCHMARKS "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(MetrolocDependencies)
include(MetrolocVersion)

# Where the stages find config/defaults.yaml when not told otherwise (env METROLOC_CONFIG_DIR wins).
set(METROLOC_CONFIG_DIR "${CMAKE_SOURCE_DIR}/config" CACHE PATH "Default configuration folder")

add_subdirectory(pipeline)
add_subdirectory(formats)
add_subdirectory(stages)

if(METROLOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(METROLOC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
