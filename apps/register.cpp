#include "roverkit/cli/register.hpp"

int main(int argc, char** argv) { return roverkit::cli::run_register(argc, argv); }
