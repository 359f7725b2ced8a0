# Every third-party dependency is found here, once (style.md, practice 14). All come from Debian 12
# packages that scripts/setup installs; keep that list in step with this file.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# PCL is wrapped in one imported target, linked PRIVATE: its headers never reach lib/include.
# Debian's PCLConfig.cmake drags in VTK, whose exported targets need MPI (configure fails without
# libopenmpi-dev); roverkit needs only PCL's common and io libraries, so they are found directly.
find_path(ROVERKIT_PCL_INCLUDE_DIR pcl/point_cloud.h PATH_SUFFIXES pcl-1.13 pcl-1.12 REQUIRED)
find_library(ROVERKIT_PCL_COMMON_LIB pcl_common REQUIRED)
find_library(ROVERKIT_PCL_IO_LIB pcl_io REQUIRED)
find_library(ROVERKIT_PCL_IO_PLY_LIB pcl_io_ply REQUIRED)
add_library(roverkit_pcl INTERFACE)
target_include_directories(roverkit_pcl SYSTEM INTERFACE ${ROVERKIT_PCL_INCLUDE_DIR})
target_link_libraries(roverkit_pcl INTERFACE ${ROVERKIT_PCL_IO_LIB} ${ROVERKIT_PCL_IO_PLY_LIB}
                      ${ROVERKIT_PCL_COMMON_LIB} Eigen3::Eigen)

if(NOT ROVERKIT_FUZZ)
  find_package(GTest REQUIRED)
  find_package(benchmark QUIET)
endif()
