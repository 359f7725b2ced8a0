# Unit tests, one binary per module (label unit).
roverkit_add_unit_test(test_core test_core.cpp)                    # pose, error, log, progress, range map
roverkit_add_unit_test(test_io_text test_io_text.cpp)              # text_format, csv, yaml
roverkit_add_unit_test(test_io_trajectory test_io_trajectory.cpp)  # TUM, KITTI, covariance sidecar
roverkit_add_unit_test(test_io_cloud test_io_cloud.cpp)            # PCD/PLY (range_map_io), pcd_header
roverkit_add_unit_test(test_io_formats test_io_formats.cpp)        # images, transform YAML, CSVs, dataset, atomic files
roverkit_add_unit_test(test_io_atomic test_io_atomic.cpp)          # special outputs (FIFO, devices), output-path checks
roverkit_add_unit_test(test_io_dataset test_io_dataset.cpp)        # CRC-32, SHA-256, events.log, plan, dataset check
roverkit_add_unit_test(test_evaluation test_evaluation.cpp)
roverkit_add_unit_test(test_cli test_cli.cpp)

# Modules with a test file per concept: one binary each from every test_<module>_*.cpp.
roverkit_add_unit_test_glob(test_sim test_sim)                    # terrain, rover, world, meshes, rendering
roverkit_add_unit_test_glob(test_camera test_camera)              # pinhole, CAHV, CAHVOR, PDS labels, rigs
if(TARGET test_camera)
  target_link_libraries(test_camera PRIVATE opencv_calib3d)
endif()
roverkit_add_unit_test_glob(test_devices test_devices)            # the sim backends
roverkit_add_unit_test_glob(test_fusion test_fusion)              # wheel odometry
roverkit_add_unit_test_glob(test_stereo test_stereo)              # rectification, matching, scoring, sigma
roverkit_add_unit_test_glob(test_registration test_registration)  # Walker, point-to-triangle, fans, ICP
