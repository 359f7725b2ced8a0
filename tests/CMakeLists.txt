# Test support: matchers and paths shared by unit, CLI and golden tests.
configure_file(support/test_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/support/roverkit_test_config.hpp @ONLY)
add_library(roverkit_test_support STATIC support/pose_matchers.cpp support/temp_dir.cpp)
target_include_directories(roverkit_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support
                           ${CMAKE_CURRENT_BINARY_DIR}/support)
target_link_libraries(roverkit_test_support PUBLIC roverkit GTest::gtest GTest::gmock)
roverkit_warnings(roverkit_test_support)

add_subdirectory(unit)
add_subdirectory(cli)
add_subdirectory(golden)
if(ROVERKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
