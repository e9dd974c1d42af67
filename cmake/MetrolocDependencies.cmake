# All third-party dependencies, from Debian bookworm packages (scripts/setup.sh installs them).
# Each one is found here once and exposed as a target; a library or executable links only the
# ones it needs, so heavy headers (PCL, OpenVDB, Ceres) reach only the translation units that use them.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)

# Ceres brings SuiteSparse (CHOLMOD) for SPARSE_NORMAL_CHOLESKY; we check that it was built with it.
find_package(Ceres 2.1 REQUIRED)
find_package(SuiteSparse QUIET)  # Debian ships no config; CHOLMOD is found through Ceres' own module
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(metroloc_suitesparse INTERFACE)
target_include_directories(metroloc_suitesparse SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(metroloc_suitesparse INTERFACE ${CHOLMOD_LIBRARY})
add_library(metroloc::suitesparse ALIAS metroloc_suitesparse)

# PCL: only the components we use, so configuring stays fast and VTK is not pulled in.
find_package(PCL 1.12 REQUIRED COMPONENTS common filters kdtree search)
add_library(metroloc_pcl INTERFACE)
target_include_directories(metroloc_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(metroloc_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(metroloc_pcl INTERFACE ${PCL_DEFINITIONS})
add_library(metroloc::pcl ALIAS metroloc_pcl)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video features2d calib3d)
add_library(metroloc_opencv INTERFACE)
target_include_directories(metroloc_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(metroloc_opencv INTERFACE ${OpenCV_LIBS})
add_library(metroloc::opencv ALIAS metroloc_opencv)

# OpenVDB: Debian installs its FindOpenVDB module under the library's cmake folder.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

find_package(draco REQUIRED)
add_library(metroloc_draco INTERFACE)
target_include_directories(metroloc_draco SYSTEM INTERFACE ${draco_INCLUDE_DIRS})
if(TARGET draco::draco)
  target_link_libraries(metroloc_draco INTERFACE draco::draco)
else()
  target_link_libraries(metroloc_draco INTERFACE ${draco_LIBRARIES})
endif()
add_library(metroloc::draco ALIAS metroloc_draco)

# GeographicLib has no CMake config in Debian: use the module it ships.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib 1.49 REQUIRED)
add_library(metroloc_geographiclib INTERFACE)
target_include_directories(metroloc_geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(metroloc_geographiclib INTERFACE ${GeographicLib_LIBRARIES})
add_library(metroloc::geographiclib ALIAS metroloc_geographiclib)

# ROS1 bag libraries (librosbag-dev): their CMake config runs Python helpers that exist only for
# Debian's /usr/bin/python3, so we pin it before looking.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3, needed by the rosbag CMake config")
set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's python3, needed by the rosbag CMake config")
find_package(rosbag_storage REQUIRED)
find_package(roscpp_serialization REQUIRED)
find_package(sensor_msgs REQUIRED)
add_library(metroloc_rosbag INTERFACE)
target_include_directories(metroloc_rosbag SYSTEM INTERFACE
  ${rosbag_storage_INCLUDE_DIRS} ${roscpp_serialization_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS})
target_link_libraries(metroloc_rosbag INTERFACE ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES})
add_library(metroloc::rosbag ALIAS metroloc_rosbag)

if(METROLOC_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(METROLOC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Embree (ray casting) for the simulator's LiDAR and camera.
find_package(embree 3.0 REQUIRED)
