# Golden regression tests: one ctest test per data/golden/<case>/case.yaml (style.md practice 10).
add_executable(golden_runner golden_runner.cpp)
target_link_libraries(golden_runner PRIVATE yaml-cpp)
roverkit_warnings(golden_runner)

file(GLOB ROVERKIT_GOLDEN_CASES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/golden/*/case.yaml)
foreach(case_file ${ROVERKIT_GOLDEN_CASES})
  get_filename_component(case_dir ${case_file} DIRECTORY)
  get_filename_component(case_name ${case_dir} NAME)
  add_test(NAME golden_${case_name}
           COMMAND golden_runner --case ${case_dir} --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                   --shared ${ROVERKIT_SHARED_DATA_DIR} --data ${PROJECT_SOURCE_DIR}/data
                   --out ${CMAKE_CURRENT_BINARY_DIR}/${case_name})
  set_tests_properties(golden_${case_name} PROPERTIES LABELS golden)
endforeach()
