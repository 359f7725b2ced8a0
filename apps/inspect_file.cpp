#include "roverkit/cli/inspect_file.hpp"

int main(int argc, char** argv) { return roverkit::cli::run_inspect_file(argc, argv); }
