# Benchmarks (style.md: measure, never assert on time). Each prints roverkit beside its anchor
# in the same run. Built with the tests, run by hand or by scripts/bench; not part of ctest.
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
