# Unit tests, one binary per module (label unit).
roverkit_add_unit_test(test_core test_core.cpp)                    # pose, error, log, progress, range map
roverkit_add_unit_test(test_io_text test_io_text.cpp)              # text_format, csv, yaml
roverkit_add_unit_test(test_io_trajectory test_io_trajectory.cpp)  # TUM, KITTI, covariance sidecar
roverkit_add_unit_test(test_io_cloud test_io_cloud.cpp)            # PCD/PLY (range_map_io), pcd_header
roverkit_add_unit_test(test_io_formats test_io_formats.cpp)        # images, transform YAML, CSVs, dataset, atomic files
roverkit_add_unit_test(test_io_dataset test_io_dataset.cpp)        # CRC-32, SHA-256, events.log, plan, dataset check
roverkit_add_unit_test(test_evaluation test_evaluation.cpp)
roverkit_add_unit_test(test_cli test_cli.cpp)

# The simulated world: one binary from every test_sim_*.cpp.
file(GLOB ROVERKIT_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_*.cpp)
if(ROVERKIT_SIM_TESTS)
  roverkit_add_unit_test(test_sim ${ROVERKIT_SIM_TESTS})
endif()

# Camera models and rigs; devices and their sim backends: likewise, one binary each.
file(GLOB ROVERKIT_CAMERA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_camera_*.cpp)
if(ROVERKIT_CAMERA_TESTS)
  roverkit_add_unit_test(test_camera ${ROVERKIT_CAMERA_TESTS})
  target_link_libraries(test_camera PRIVATE opencv_calib3d)
endif()
file(GLOB ROVERKIT_DEVICES_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_devices_*.cpp)
if(ROVERKIT_DEVICES_TESTS)
  roverkit_add_unit_test(test_devices ${ROVERKIT_DEVICES_TESTS})
endif()
file(GLOB ROVERKIT_FUSION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_fusion_*.cpp)
if(ROVERKIT_FUSION_TESTS)
  roverkit_add_unit_test(test_fusion ${ROVERKIT_FUSION_TESTS})
endif()

# Stereo matching and disparity scoring: one binary from every test_stereo_*.cpp.
file(GLOB ROVERKIT_STEREO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_stereo_*.cpp)
if(ROVERKIT_STEREO_TESTS)
  roverkit_add_unit_test(test_stereo ${ROVERKIT_STEREO_TESTS})
endif()

# Registration (methods.md 2.1-2.2): one binary from every test_registration_*.cpp.
file(GLOB ROVERKIT_REGISTRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_registration_*.cpp)
if(ROVERKIT_REGISTRATION_TESTS)
  roverkit_add_unit_test(test_registration ${ROVERKIT_REGISTRATION_TESTS})
endif()
