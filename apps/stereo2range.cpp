#include "roverkit/cli/stereo2range.hpp"

int main(int argc, char** argv) { return roverkit::cli::run_stereo2range(argc, argv); }
