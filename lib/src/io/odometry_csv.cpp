#include "roverkit/io/odometry_csv.hpp"

#include <cmath>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/csv.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace {
constexpr double kMaxWheelRad = 1e9;      ///< |cumulative wheel rotation| [rad]
constexpr double kMaxWheelStepRad = 1e4;  ///< |wheel rotation between two rows| [rad]
}  // namespace

const std::vector<std::string>& odometry_columns() {
  static const std::vector<std::string> c = {"step", "time_s", "left_rad", "right_rad"};
  return c;
}

std::vector<OdometryRow> read_odometry_csv(std::istream& in, const std::string& file) {
  const CsvTable t = CsvTable::read(in, file, odometry_columns());
  std::vector<OdometryRow> rows;
  rows.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    OdometryRow row{t.integer(r, 0), t.number(r, 1), t.number(r, 2), t.number(r, 3)};
    if (row.step < 0) throw InputError("negative step", file, t.line(r));
    if (!(std::abs(row.left_rad) <= kMaxWheelRad && std::abs(row.right_rad) <= kMaxWheelRad)) {
      throw InputError("a wheel rotation over 1e9 rad (a 0.1 m wheel driven 100 000 km)", file,
                       t.line(r));
    }
    if (!rows.empty()) {
      if (!(std::abs(row.left_rad - rows.back().left_rad) <= kMaxWheelStepRad &&
            std::abs(row.right_rad - rows.back().right_rad) <= kMaxWheelStepRad)) {
        // The filters propagate in sub-steps of the wheel turn: a row a million rad on takes
        // them minutes, and no step of a rover drives a kilometre.
        throw InputError("a wheel turns over 1e4 rad since the row before (1 km for a 0.1 m wheel)",
                         file, t.line(r));
      }
      if (!(row.step > rows.back().step)) {
        throw InputError("step " + std::to_string(row.step) + " is out of order or repeated", file,
                         t.line(r));
      }
      if (!(row.time_s > rows.back().time_s)) {
        // Equal times too: the trajectory of these steps would repeat a timestamp (TUM).
        throw InputError("time_s does not increase", file, t.line(r));
      }
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<OdometryRow> read_odometry_csv(const std::string& path_or_dash) {
  std::istringstream in(read_input_text(path_or_dash));
  return read_odometry_csv(in, display_name(path_or_dash));
}

void write_odometry_csv(const std::vector<OdometryRow>& rows, std::ostream& out) {
  write_csv_header(out, odometry_columns());
  for (const auto& r : rows) {
    out << r.step << ',' << format_double(r.time_s) << ',' << format_double(r.left_rad) << ','
        << format_double(r.right_rad) << '\n';
  }
}

void write_odometry_csv(const std::vector<OdometryRow>& rows, const std::string& path_or_dash) {
  write_text_output(path_or_dash, [&](std::ostream& out) { write_odometry_csv(rows, out); });
}

}  // namespace roverkit::io
