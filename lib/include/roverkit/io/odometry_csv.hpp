#pragma once
/// @file Wheel odometry CSV `step,time_s,left_rad,right_rad`: cumulative rotation of the left and
/// right wheel sets [rad] from the encoders, one row per completed step (step 0 is the start).

#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace roverkit::io {

struct OdometryRow {
  long long step = 0;
  double time_s = 0.0;     ///< [s] since the start of the run
  double left_rad = 0.0;   ///< cumulative left wheel rotation [rad]
  double right_rad = 0.0;  ///< cumulative right wheel rotation [rad]
};

/// Steps must be non-negative and strictly increasing, times strictly increasing, all values
/// finite, wheel rotations within 1e9 rad and within 1e4 rad of the row before.
std::vector<OdometryRow> read_odometry_csv(std::istream& in, const std::string& file);
std::vector<OdometryRow> read_odometry_csv(const std::string& path_or_dash);
void write_odometry_csv(const std::vector<OdometryRow>& rows, std::ostream& out);
void write_odometry_csv(const std::vector<OdometryRow>& rows, const std::string& path_or_dash);
/// The column names, in order.
const std::vector<std::string>& odometry_columns();

}  // namespace roverkit::io
