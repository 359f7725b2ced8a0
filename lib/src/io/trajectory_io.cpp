#include "roverkit/io/trajectory_io.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/csv.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace fs = std::filesystem;

namespace {
void check_increasing(const Trajectory& t, double stamp, const std::string& file, int line) {
  if (!t.empty() && !(stamp > t.stamps.back())) {
    throw InputError("timestamp " + format_double(stamp) +
                         " is not after the previous one (poses must be in time order)",
                     file, line);
  }
}

// Calls fn(tokens, line_no) for each data line of whitespace-separated numbers ('#' lines and
// blank lines skipped), after checking it has `count` tokens (`layout` names them for messages).
template <typename Fn>
void for_each_pose_line(std::istream& in, const std::string& file, std::size_t count,
                        const char* layout, Fn&& fn) {
  std::string line;
  std::vector<std::string_view> tok;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    split_whitespace(content, tok);
    if (tok.size() != count) {
      throw InputError("expected " + std::to_string(count) + " numbers (" + layout + "), got " +
                           std::to_string(tok.size()),
                       file, line_no);
    }
    fn(tok, line_no);
  }
  if (in.bad()) throw InputError("read error", file);
}
}  // namespace

Trajectory read_tum(std::istream& in, const std::string& file) {
  Trajectory t;
  for_each_pose_line(in, file, 8, "timestamp tx ty tz qx qy qz qw", [&](const auto& tok, int line_no) {
    double v[8];
    static const char* names[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    for (std::size_t i = 0; i < 8; ++i) v[i] = parse_double(tok[i], names[i], file, line_no);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // Eigen's constructor is (w, x, y, z)
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= 1e-2)) {
      throw InputError("quaternion norm " + format_double(norm) + " is not 1", file, line_no);
    }
    check_increasing(t, v[0], file, line_no);
    t.push_back(v[0], pose_from_tq(Eigen::Vector3d(v[1], v[2], v[3]), q));
  });
  return t;
}

Trajectory read_tum(const std::string& path_or_dash) {
  std::istringstream in(read_input_text(path_or_dash));
  return read_tum(in, display_name(path_or_dash));
}

namespace {
// Writers never put a non-finite value in a file: the readers reject them.
void check_finite_poses(const Trajectory& t) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t.stamps[i]) || !t.poses[i].matrix().allFinite()) {
      throw ComputationError("pose " + std::to_string(i + 1) + " of the trajectory is not finite");
    }
  }
}
}  // namespace

void write_tum(const Trajectory& t, std::ostream& out) {
  check_finite_poses(t);
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d p = t.poses[i].translation();
    const Eigen::Quaterniond q = canonical_quaternion(t.poses[i]);
    out << format_double(t.stamps[i]) << ' ' << format_double(p.x()) << ' ' << format_double(p.y())
        << ' ' << format_double(p.z()) << ' ' << format_double(q.x()) << ' ' << format_double(q.y())
        << ' ' << format_double(q.z()) << ' ' << format_double(q.w()) << '\n';
  }
}

void write_tum(const Trajectory& t, const std::string& path_or_dash) {
  write_text_output(path_or_dash, [&](std::ostream& out) { write_tum(t, out); });
}

Trajectory read_kitti(std::istream& in, const std::string& file) {
  Trajectory t;
  for_each_pose_line(in, file, 12, "row-major 3x4 [R|t]", [&](const auto& tok, int line_no) {
    Eigen::Matrix<double, 3, 4> M;
    for (std::size_t i = 0; i < 12; ++i) {
      M(static_cast<Eigen::Index>(i / 4), static_cast<Eigen::Index>(i % 4)) =
          parse_double(tok[i], "pose entry", file, line_no);
    }
    const Eigen::Matrix3d R = M.leftCols<3>();
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-3) ||
        !(R.determinant() > 0)) {
      throw InputError("the 3x3 part is not a rotation", file, line_no);
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = nearest_rotation(R);
    T.translation() = M.col(3);
    t.push_back(static_cast<double>(t.size()), T);
  });
  return t;
}

Trajectory read_kitti(const std::string& path_or_dash, const std::string& times_path) {
  std::istringstream in(read_input_text(path_or_dash));
  Trajectory t = read_kitti(in, display_name(path_or_dash));
  if (!times_path.empty()) {
    std::istringstream tin(read_input_text(times_path));
    std::string line;
    int line_no = 0;
    std::vector<double> stamps;
    while (std::getline(tin, line)) {
      ++line_no;
      const std::string_view content = trim(line);
      if (content.empty() || content.front() == '#') continue;
      const double s = parse_double(content, "timestamp", times_path, line_no);
      if (!stamps.empty() && !(s > stamps.back())) {
        throw InputError("timestamps must increase", times_path, line_no);
      }
      stamps.push_back(s);
    }
    if (stamps.size() != t.size()) {
      throw InputError("has " + std::to_string(stamps.size()) + " timestamps for " +
                           std::to_string(t.size()) + " poses",
                       times_path);
    }
    t.stamps = std::move(stamps);
  }
  return t;
}

void write_kitti(const Trajectory& t, std::ostream& out) {
  check_finite_poses(t);
  for (const auto& T : t.poses) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        out << format_double(T.matrix()(r, c)) << (r == 2 && c == 3 ? '\n' : ' ');
  }
}

// --- planar covariance sidecar -------------------------------------------------------------

namespace {
const std::vector<std::string>& cov_columns() {
  static const std::vector<std::string> c = {"step",  "alpha", "cov00", "cov01",
                                             "cov02", "cov11", "cov12", "cov22"};
  return c;
}
}  // namespace

fs::path covariance_sidecar_path(const fs::path& trajectory_path) {
  fs::path p = trajectory_path;
  p.replace_extension(".cov.csv");
  return p;
}

std::vector<PlanarCovarianceRow> read_planar_covariance(std::istream& in, const std::string& file) {
  const CsvTable t = CsvTable::read(in, file, cov_columns());
  std::vector<PlanarCovarianceRow> rows;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    PlanarCovarianceRow row;
    row.step = t.integer(r, 0);
    row.alpha_rad = t.number(r, 1);
    const double c00 = t.number(r, 2), c01 = t.number(r, 3), c02 = t.number(r, 4),
                 c11 = t.number(r, 5), c12 = t.number(r, 6), c22 = t.number(r, 7);
    row.covariance << c00, c01, c02, c01, c11, c12, c02, c12, c22;
    if (!(c00 >= 0 && c11 >= 0 && c22 >= 0)) {
      throw InputError("covariance has a negative variance", file, t.line(r));
    }
    if (!rows.empty() && !(row.step > rows.back().step)) {
      throw InputError("steps must increase", file, t.line(r));
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<PlanarCovarianceRow> read_planar_covariance(const std::string& path_or_dash) {
  std::istringstream in(read_input_text(path_or_dash));
  return read_planar_covariance(in, display_name(path_or_dash));
}

void write_planar_covariance(const std::vector<PlanarCovarianceRow>& rows, std::ostream& out) {
  for (const auto& r : rows) {
    if (!std::isfinite(r.alpha_rad) || !r.covariance.allFinite()) {
      throw ComputationError("the covariance at step " + std::to_string(r.step) + " is not finite");
    }
  }
  write_csv_header(out, cov_columns());
  for (const auto& r : rows) {
    const Eigen::Matrix3d& C = r.covariance;
    out << r.step << ',' << format_double(r.alpha_rad) << ',' << format_double(C(0, 0)) << ','
        << format_double(C(0, 1)) << ',' << format_double(C(0, 2)) << ',' << format_double(C(1, 1))
        << ',' << format_double(C(1, 2)) << ',' << format_double(C(2, 2)) << '\n';
  }
}

namespace {
// Removes a sidecar file or symlink at `side` (not a directory or another special file).
// Returns whether one was removed; throws OutputError when it is there and cannot be removed.
bool remove_sidecar(const fs::path& side) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(side, ec);
  if (ec || !(fs::is_regular_file(st) || fs::is_symlink(st))) return false;
  if (!fs::remove(side, ec) && ec) {
    throw OutputError(
        "cannot remove the covariance sidecar of an earlier trajectory (" + ec.message() + ")",
        side.string());
  }
  return true;
}
}  // namespace

SidecarOutcome write_tum_with_sidecar(const Trajectory& t,
                                      const std::vector<PlanarCovarianceRow>* covariance,
                                      const std::string& path_or_dash) {
  if (covariance != nullptr && covariance->size() != t.size()) {
    throw InternalError("write_tum_with_sidecar: " + std::to_string(covariance->size()) +
                        " covariance rows for " + std::to_string(t.size()) + " poses");
  }
  if (is_special_output(path_or_dash)) {
    write_tum(t, path_or_dash);
    return covariance != nullptr ? SidecarOutcome::kDropped : SidecarOutcome::kNone;
  }
  const fs::path side = covariance_sidecar_path(path_or_dash);
  if (covariance == nullptr) {
    write_tum(t, path_or_dash);  // atomically; then the sidecar that no longer belongs to it
    return remove_sidecar(side) ? SidecarOutcome::kRemoved : SidecarOutcome::kNone;
  }
  // Both built in full (a non-finite value throws here, before anything is replaced).
  AtomicFile trajectory_file(path_or_dash);
  write_tum(t, trajectory_file.stream());
  AtomicFile sidecar_file(side);
  write_planar_covariance(*covariance, sidecar_file.stream());
  trajectory_file.commit();
  try {
    sidecar_file.commit();
  } catch (const OutputError&) {
    try {
      remove_sidecar(side);  // the earlier trajectory's: it must not describe this one
    } catch (const OutputError&) {
    }
    throw;
  }
  return SidecarOutcome::kWritten;
}

}  // namespace roverkit::io
