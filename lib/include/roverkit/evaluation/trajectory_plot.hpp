#pragma once
/// @file A plot of an evaluation: both paths from above (left) and the position error against
/// time (right), drawn with OpenCV into a PNG.

#include <string>

#include "roverkit/evaluation/trajectory_metrics.hpp"

namespace roverkit::evaluation {

/// Which two world axes the top view shows: "xy" (REP 103 worlds, z up) or "xz" (camera worlds
/// such as KITTI's, y down).
struct PlotOptions {
  std::string plane = "xy";
  int width_px = 1400;
  int height_px = 650;
  std::string title;
};

/// Draws the report and writes a PNG atomically. Throws UsageError for an unknown plane.
void write_trajectory_plot(const EvaluationReport& report, const PlotOptions& options,
                           const std::string& path);

}  // namespace roverkit::evaluation
