# One thin main per tool (design.md, "Tools"); each calls roverkit::cli::run_<tool>.
roverkit_add_tool(evaluate-trajectory evaluate_trajectory.cpp)
roverkit_add_tool(inspect-file inspect_file.cpp)
roverkit_add_tool(drive-rover drive_rover.cpp)
roverkit_add_tool(fuse-odometry fuse_odometry.cpp)
roverkit_add_tool(stereo2range stereo2range.cpp)
roverkit_add_tool(register register.cpp)
