# One warnings function for every target (style.md, practice 14).
function(roverkit_warnings tgt)
  target_compile_options(${tgt} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                         -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
                         -Wdouble-promotion -Wformat=2
                         $<$<BOOL:${ROVERKIT_WERROR}>:-Werror>)
endfunction()

# A tool: one thin main in apps/<name>.cpp, installed to build/bin/<name>.
function(roverkit_add_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE roverkit)
  roverkit_warnings(${name})
endfunction()

# A GoogleTest unit test binary, registered with ctest (one test per binary, label "unit").
function(roverkit_add_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE roverkit roverkit_test_support GTest::gtest GTest::gmock
                        GTest::gtest_main)
  roverkit_warnings(${name})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit)
endfunction()

# One unit test binary from every test_<prefix>_*.cpp in the current source directory (modules
# that grow a test file per concept: sim, camera, devices, fusion, stereo, registration).
function(roverkit_add_unit_test_glob name prefix)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${prefix}_*.cpp)
  if(sources)
    roverkit_add_unit_test(${name} ${sources})
  endif()
endfunction()
