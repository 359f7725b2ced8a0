# The core library `roverkit`. Sources are listed per module (design.md, "Layout").
set(ROVERKIT_CORE_SOURCES
  src/core/error.cpp
  src/core/log.cpp
  src/core/pose.cpp
  src/core/progress.cpp
  src/core/range_map.cpp
  src/core/version.cpp)
set(ROVERKIT_IO_SOURCES
  src/io/atomic_file.cpp
  src/io/crc32.cpp
  src/io/csv.cpp
  src/io/dataset.cpp
  src/io/dataset_check.cpp
  src/io/event_log.cpp
  src/io/image_io.cpp
  src/io/odometry_csv.cpp
  src/io/pcd_header.cpp
  src/io/plan.cpp
  src/io/ply_camera.cpp
  src/io/ply_header.cpp
  src/io/range_map_io.cpp
  src/io/registration_csv.cpp
  src/io/sha256.cpp
  src/io/text_format.cpp
  src/io/trajectory_io.cpp
  src/io/transform_yaml.cpp
  src/io/yaml.cpp)
set(ROVERKIT_EVALUATION_SOURCES
  src/evaluation/association.cpp
  src/evaluation/alignment.cpp
  src/evaluation/disparity_metrics.cpp
  src/evaluation/trajectory_metrics.cpp
  src/evaluation/trajectory_plot.cpp)
# Modules still growing (issue 3 on): every file of the module.
file(GLOB ROVERKIT_CAMERA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/camera/*.cpp)
file(GLOB ROVERKIT_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
file(GLOB ROVERKIT_FUSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/fusion/*.cpp)
file(GLOB ROVERKIT_DEVICES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/devices/*.cpp)
file(GLOB ROVERKIT_STEREO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo/*.cpp)
file(GLOB ROVERKIT_REGISTRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/registration/*.cpp)
set(ROVERKIT_CLI_SOURCES
  src/cli/options.cpp
  src/cli/tool.cpp
  src/cli/dataset_recorder.cpp
  src/cli/drive_rover.cpp
  src/cli/fuse_odometry.cpp
  src/cli/stereo2range.cpp
  src/cli/register.cpp
  src/cli/evaluate_trajectory.cpp
  src/cli/inspect_file.cpp
  src/cli/config_check.cpp)

# The git revision, when built from a checkout, goes into --version.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE ROVERKIT_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)

# Core + io alone: what the fuzz targets link (instrumented), so they do not build everything.
function(roverkit_add_library name)
  add_library(${name} ${ARGN})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC Eigen3::Eigen opencv_core yaml-cpp
                        PRIVATE roverkit_pcl opencv_imgproc opencv_imgcodecs opencv_calib3d
                                Boost::program_options Threads::Threads)
  # Only version.cpp sees the revision, so a commit recompiles one file, not the library.
  set_source_files_properties(src/core/version.cpp TARGET_DIRECTORY ${name} PROPERTIES
    COMPILE_DEFINITIONS "ROVERKIT_VERSION=\"${PROJECT_VERSION}\";ROVERKIT_GIT_REVISION=\"${ROVERKIT_GIT_REVISION}\"")
  target_include_directories(${name} SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  roverkit_warnings(${name})
endfunction()

if(ROVERKIT_FUZZ)
  roverkit_add_library(roverkit_io_fuzz STATIC ${ROVERKIT_CORE_SOURCES} ${ROVERKIT_IO_SOURCES})
  target_compile_options(roverkit_io_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  return()
endif()

roverkit_add_library(roverkit STATIC ${ROVERKIT_CORE_SOURCES} ${ROVERKIT_IO_SOURCES}
                     ${ROVERKIT_EVALUATION_SOURCES} ${ROVERKIT_CAMERA_SOURCES} ${ROVERKIT_SIM_SOURCES}
                     ${ROVERKIT_DEVICES_SOURCES} ${ROVERKIT_FUSION_SOURCES} ${ROVERKIT_STEREO_SOURCES}
                     ${ROVERKIT_REGISTRATION_SOURCES}
                     ${ROVERKIT_CLI_SOURCES})
