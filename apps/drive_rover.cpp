#include "roverkit/cli/drive_rover.hpp"

int main(int argc, char** argv) { return roverkit::cli::run_drive_rover(argc, argv); }
