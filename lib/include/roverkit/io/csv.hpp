#pragma once
/// @file CSV with a required header row naming the columns. Reading checks the header against the
/// expected names (so a file of the wrong kind is rejected at once) and reports bad cells with the
/// file, the line and the column name.

#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace roverkit::io {

class CsvTable {
 public:
  /// Reads a table whose header must be exactly `expected_columns` (in order). Lines starting
  /// with '#' and blank lines are skipped. A row with a different number of cells is an error.
  static CsvTable read(std::istream& in, const std::string& file,
                       const std::vector<std::string>& expected_columns);
  /// Same, from a path (`-` reads standard input).
  static CsvTable read(const std::string& path_or_dash,
                       const std::vector<std::string>& expected_columns);

  std::size_t rows() const { return cells_.size(); }
  const std::vector<std::string>& columns() const { return columns_; }
  /// 1-based line of row r in the file.
  int line(std::size_t r) const { return lines_[r]; }
  const std::string& file() const { return file_; }
  const std::string& cell(std::size_t r, std::size_t c) const { return cells_[r][c]; }
  /// A finite number; throws InputError "<column> ... in <file>:<line>".
  double number(std::size_t r, std::size_t c) const;
  /// A finite number, or nullopt for an empty cell.
  std::optional<double> optional_number(std::size_t r, std::size_t c) const;
  /// An integer cell.
  long long integer(std::size_t r, std::size_t c) const;
  /// A boolean cell: true/false/1/0.
  bool boolean(std::size_t r, std::size_t c) const;

 private:
  std::string file_;
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<int> lines_;
};

/// Writes a CSV header row.
void write_csv_header(std::ostream& out, const std::vector<std::string>& columns);

}  // namespace roverkit::io
