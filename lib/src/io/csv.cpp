#include "roverkit/io/csv.hpp"

#include <sstream>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::io {

namespace {
std::vector<std::string> split_commas(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view cell =
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    cells.emplace_back(trim(cell));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}
}  // namespace

CsvTable CsvTable::read(std::istream& in, const std::string& file,
                        const std::vector<std::string>& expected_columns) {
  CsvTable t;
  t.file_ = file;
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    if (content.find('"') != std::string_view::npos) {
      throw InputError("quoted CSV cells are not supported", file, line_no);
    }
    std::vector<std::string> cells = split_commas(content);
    if (!have_header) {
      if (cells != expected_columns) {
        throw InputError("wrong CSV header: expected '" + join(expected_columns) + "'", file,
                         line_no);
      }
      t.columns_ = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != t.columns_.size()) {
      throw InputError("expected " + std::to_string(t.columns_.size()) + " cells, got " +
                           std::to_string(cells.size()),
                       file, line_no);
    }
    t.cells_.push_back(std::move(cells));
    t.lines_.push_back(line_no);
  }
  if (in.bad()) throw InputError("read error", file);
  if (!have_header) throw InputError("empty CSV file (no header row)", file);
  return t;
}

CsvTable CsvTable::read(const std::string& path_or_dash,
                        const std::vector<std::string>& expected_columns) {
  std::istringstream in(read_input_text(path_or_dash));
  return read(in, display_name(path_or_dash), expected_columns);
}

double CsvTable::number(std::size_t r, std::size_t c) const {
  return parse_double(cells_[r][c], "column '" + columns_[c] + "'", file_, lines_[r]);
}

std::optional<double> CsvTable::optional_number(std::size_t r, std::size_t c) const {
  if (cells_[r][c].empty()) return std::nullopt;
  return number(r, c);
}

long long CsvTable::integer(std::size_t r, std::size_t c) const {
  return parse_int(cells_[r][c], "column '" + columns_[c] + "'", file_, lines_[r]);
}

bool CsvTable::boolean(std::size_t r, std::size_t c) const {
  const std::string& s = cells_[r][c];
  if (s == "1" || s == "true") return true;
  if (s == "0" || s == "false") return false;
  throw InputError("column '" + columns_[c] + "': expected true/false or 1/0", file_, lines_[r]);
}

void write_csv_header(std::ostream& out, const std::vector<std::string>& columns) {
  out << join(columns) << '\n';
}

}  // namespace roverkit::io
