#include "roverkit/cli/evaluate_trajectory.hpp"

int main(int argc, char** argv) { return roverkit::cli::run_evaluate_trajectory(argc, argv); }
