# libFuzzer targets for the io readers (ROVERKIT_FUZZ=ON only; see README.md here and scripts/fuzz).
# Each target links the instrumented core + io library `roverkit_io_fuzz` (lib/CMakeLists.txt).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROVERKIT_FUZZ needs clang for libFuzzer (configure with CC=clang CXX=clang++)")
endif()

set(ROVERKIT_FUZZ_TARGETS fuzz_yaml fuzz_csv fuzz_tum fuzz_pcd fuzz_pfm fuzz_ply fuzz_image fuzz_journal)
set(ROVERKIT_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)

foreach(target IN LISTS ROVERKIT_FUZZ_TARGETS)
  add_executable(${target} ${target}.cpp fuzz_entry.cpp)
  target_link_libraries(${target} PRIVATE roverkit_io_fuzz)
  target_compile_options(${target} PRIVATE ${ROVERKIT_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE ${ROVERKIT_FUZZ_FLAGS})
  roverkit_warnings(${target})
endforeach()

# fuzz_pcd compares PCL's reading of each header it lets through with ours.
target_link_libraries(fuzz_pcd PRIVATE roverkit_pcl)

add_custom_target(fuzz_all DEPENDS ${ROVERKIT_FUZZ_TARGETS})
