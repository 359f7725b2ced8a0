#include "roverkit/cli/fuse_odometry.hpp"

int main(int argc, char** argv) { return roverkit::cli::run_fuse_odometry(argc, argv); }
