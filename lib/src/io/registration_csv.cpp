#include "roverkit/io/registration_csv.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/csv.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

const std::vector<std::string>& registration_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> v = {"from",  "to",         "dx",        "dy",         "dz",
                                  "droll", "dpitch",     "dyaw",      "rmse",       "inliers",
                                  "iterations", "converged", "degenerate"};
    for (int i = 0; i < 6; ++i)
      for (int j = i; j < 6; ++j) v.push_back("cov" + std::to_string(i) + std::to_string(j));
    return v;
  }();
  return c;
}

std::vector<RegistrationRow> read_registration_csv(std::istream& in, const std::string& file) {
  const CsvTable t = CsvTable::read(in, file, registration_columns());
  std::vector<RegistrationRow> rows;
  rows.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    RegistrationRow row;
    row.line = t.line(r);
    row.from = t.integer(r, 0);
    row.to = t.integer(r, 1);
    if (row.from == row.to) throw InputError("'from' equals 'to'", file, t.line(r));
    if (row.from < 0 || row.to < 0) throw InputError("negative step", file, t.line(r));
    for (int i = 0; i < 6; ++i) row.delta[i] = t.number(r, static_cast<std::size_t>(2 + i));
    // Bounds no rover step can pass, whatever the odometry (fuse-odometry checks against it):
    // 1e308 is finite but chains into poses of 1e307.
    for (int i = 0; i < 6; ++i) {
      const bool angle = i >= 3;
      if (!(std::abs(row.delta[i]) <= (angle ? kMaxStepAngleRad : kMaxStepTranslationM))) {
        throw InputError("column '" + registration_columns()[static_cast<std::size_t>(2 + i)] +
                             "': " + format_double(row.delta[i]) +
                             (angle ? " rad is not the angle of one step (|angle| <= 2 pi)"
                                    : " m is beyond any rover step (|d| <= 1e4 m)"),
                         file, t.line(r));
      }
    }
    // An empty rmse means unknown (a registration that found no pairs writes it so).
    row.rmse_m = t.optional_number(r, 8).value_or(std::numeric_limits<double>::quiet_NaN());
    row.inliers = t.integer(r, 9);
    row.iterations = t.integer(r, 10);
    row.converged = t.boolean(r, 11);
    row.degenerate = t.boolean(r, 12);
    int present = 0;
    Matrix6d C = Matrix6d::Zero();
    std::size_t col = 13;
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j, ++col) {
        const auto v = t.optional_number(r, col);
        if (v) {
          ++present;
          C(i, j) = C(j, i) = *v;
        }
      }
    }
    if (present != 0 && present != 21) {
      throw InputError("covariance is partly empty (give all 21 terms or none)", file, t.line(r));
    }
    if (present == 21) {
      const Eigen::SelfAdjointEigenSolver<Matrix6d> es(C, Eigen::EigenvaluesOnly);
      if (!(es.eigenvalues().minCoeff() > 0)) {
        throw InputError("covariance is not positive definite", file, t.line(r));
      }
      row.covariance = C;
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<RegistrationRow> read_registration_csv(const std::string& path_or_dash) {
  std::istringstream in(read_input_text(path_or_dash));
  return read_registration_csv(in, display_name(path_or_dash));
}

void write_registration_csv(const std::vector<RegistrationRow>& rows, std::ostream& out) {
  write_csv_header(out, registration_columns());
  for (const auto& r : rows) {
    out << r.from << ',' << r.to;
    for (int i = 0; i < 6; ++i) out << ',' << format_double(r.delta[i]);
    out << ',' << (std::isfinite(r.rmse_m) ? format_double(r.rmse_m) : std::string()) << ','
        << r.inliers << ',' << r.iterations << ','
        << (r.converged ? 1 : 0) << ',' << (r.degenerate ? 1 : 0);
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) {
        out << ',';
        if (r.covariance) out << format_double((*r.covariance)(i, j));
      }
    }
    out << '\n';
  }
}

void write_registration_csv(const std::vector<RegistrationRow>& rows,
                            const std::string& path_or_dash) {
  write_text_output(path_or_dash, [&](std::ostream& out) { write_registration_csv(rows, out); });
}

}  // namespace roverkit::io
