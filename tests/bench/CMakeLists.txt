# Benchmarks (style.md: measure, never assert on time). Each prints roverkit beside its anchor
# in the same run. Built with the tests, run by hand or by scripts/bench; not part of ctest.
# EKF Monte-Carlo over the methods.md 3.7 scenarios (issue 6): a plain program printing a table;
# needs neither Google Benchmark nor PCL, so it is added before the benchmark check.
add_executable(bench_fusion_scenarios bench_fusion_scenarios.cpp)
target_link_libraries(bench_fusion_scenarios PRIVATE roverkit)
roverkit_warnings(bench_fusion_scenarios)

# Range maps from the simulator's true depth for a simulated dataset: registration's share of the
# error against the stereo's (scripts/experiments/registration_floor; a plain program).
add_executable(bench_truth_maps bench_truth_maps.cpp)
target_link_libraries(bench_truth_maps PRIVATE roverkit)
target_compile_definitions(bench_truth_maps PRIVATE ROVERKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
roverkit_warnings(bench_truth_maps)

if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: benchmarks are skipped")
  return()
endif()

add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE roverkit roverkit_pcl benchmark::benchmark)
target_compile_definitions(bench_io PRIVATE
  ROVERKIT_SHARED_DATA_DIR="${ROVERKIT_SHARED_DATA_DIR}")
roverkit_warnings(bench_io)

add_executable(bench_evaluation bench_evaluation.cpp)
target_link_libraries(bench_evaluation PRIVATE roverkit benchmark::benchmark)
target_compile_definitions(bench_evaluation PRIVATE
  ROVERKIT_SHARED_DATA_DIR="${ROVERKIT_SHARED_DATA_DIR}")
roverkit_warnings(bench_evaluation)

add_executable(bench_sim_render bench_sim_render.cpp)
target_link_libraries(bench_sim_render PRIVATE roverkit benchmark::benchmark)
target_compile_definitions(bench_sim_render PRIVATE ROVERKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
roverkit_warnings(bench_sim_render)

add_executable(bench_stereo_middlebury bench_stereo_middlebury.cpp)
target_link_libraries(bench_stereo_middlebury PRIVATE roverkit opencv_calib3d)
target_compile_definitions(bench_stereo_middlebury PRIVATE ROVERKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data" ROVERKIT_SHARED_DATA_DIR="${ROVERKIT_SHARED_DATA_DIR}")
roverkit_warnings(bench_stereo_middlebury)

# stereo2range on simulated hazcam pairs against the rendered depth (a plain program: a table).
add_executable(bench_stereo_sim bench_stereo_sim.cpp)
target_link_libraries(bench_stereo_sim PRIVATE roverkit opencv_calib3d)
target_compile_definitions(bench_stereo_sim PRIVATE ROVERKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
roverkit_warnings(bench_stereo_sim)

# bun045 -> bun000 beside PCL's ICP, point-to-plane ICP and GICP in the same process (issue 5,
# methods.md 2.6 "PCL protocol"); a plain program printing tables. PCL's registration stack is
# found directly, like roverkit_pcl (no PCLConfig), and only with ROVERKIT_BUILD_PCL_ANCHORS.
if(ROVERKIT_BUILD_PCL_ANCHORS)
  find_library(ROVERKIT_PCL_REGISTRATION_LIB pcl_registration REQUIRED)
  find_library(ROVERKIT_PCL_KDTREE_LIB pcl_kdtree REQUIRED)
  find_library(ROVERKIT_PCL_SEARCH_LIB pcl_search REQUIRED)
  find_library(ROVERKIT_PCL_FEATURES_LIB pcl_features REQUIRED)
  find_library(ROVERKIT_PCL_FILTERS_LIB pcl_filters REQUIRED)
  find_library(ROVERKIT_FLANN_CPP_LIB NAMES flann_cpp REQUIRED)
  find_library(ROVERKIT_LZ4_LIB NAMES lz4)
  add_executable(bench_registration bench_registration.cpp)
  target_include_directories(bench_registration PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(bench_registration PRIVATE roverkit roverkit_pcl
    ${ROVERKIT_PCL_REGISTRATION_LIB} ${ROVERKIT_PCL_FEATURES_LIB} ${ROVERKIT_PCL_FILTERS_LIB}
    ${ROVERKIT_PCL_SEARCH_LIB} ${ROVERKIT_PCL_KDTREE_LIB} ${ROVERKIT_FLANN_CPP_LIB})
  if(ROVERKIT_LZ4_LIB)
    target_link_libraries(bench_registration PRIVATE ${ROVERKIT_LZ4_LIB})
  endif()
  target_compile_definitions(bench_registration PRIVATE
    ROVERKIT_SHARED_DATA_DIR="${ROVERKIT_SHARED_DATA_DIR}")
  roverkit_warnings(bench_registration)
  # GCC 12 flags Eigen's packet loads inlined into PCL's TransformationEstimationSVD
  # (-Warray-bounds, a false positive the SYSTEM include cannot hide: it comes after inlining).
  target_compile_options(bench_registration PRIVATE -Wno-array-bounds)
endif()
