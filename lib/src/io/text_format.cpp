#include "roverkit/io/text_format.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "roverkit/core/error.hpp"

namespace roverkit::io {

std::string printable_snippet(std::string_view text, std::size_t max_chars) {
  std::string s(text.substr(0, max_chars));
  if (text.size() > max_chars) s += "...";
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  }
  return s;
}

namespace {
std::string shown(std::string_view token) { return printable_snippet(token); }
}  // namespace

double parse_double(std::string_view token, const std::string& what, const std::string& file,
                    int line, bool allow_non_finite) {
  token = trim(token);
  if (token.empty()) throw InputError(what + ": empty value", file, line);
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') ++first;  // from_chars rejects a leading '+'
  if (first != token.data() && first != last && *first == '-') {  // "+-1" is not a number
    throw InputError(what + ": '" + shown(token) + "' is not a number", file, line);
  }
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc::result_out_of_range) {
    throw InputError(what + ": '" + shown(token) + "' is out of range", file, line);
  }
  if (ec != std::errc() || ptr != last) {
    throw InputError(what + ": '" + shown(token) + "' is not a number", file, line);
  }
  if (!allow_non_finite && !std::isfinite(v)) {
    throw InputError(what + ": '" + shown(token) + "' is not finite", file, line);
  }
  return v;
}

std::int64_t parse_int(std::string_view token, const std::string& what, const std::string& file,
                       int line) {
  token = trim(token);
  if (token.empty()) throw InputError(what + ": empty value", file, line);
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') ++first;
  if (first != token.data() && first != last && *first == '-') {  // "+-1" is not an integer
    throw InputError(what + ": '" + shown(token) + "' is not an integer", file, line);
  }
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last) {
    throw InputError(what + ": '" + shown(token) + "' is not an integer", file, line);
  }
  return v;
}

std::string format_double(double v) {
  char buf[32];
  // Shortest representation that round-trips (C++17 to_chars without precision).
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }
  return std::string(buf, ptr);
}

std::string format_float(float v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);  // 32 chars always suffice
  if (ec != std::errc()) throw InternalError("to_chars failed on a float");
  return std::string(buf, ptr);
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

void split_whitespace(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
}

}  // namespace roverkit::io
