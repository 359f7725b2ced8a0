#pragma once
/// @file Strict number parsing and round-trip formatting for every text format (classic locale,
/// 17 significant digits, design.md "Files").

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace roverkit::io {

/// Parses a whole token as a double (no trailing garbage; "nan"/"inf" rejected unless
/// allow_non_finite). Throws InputError "<what>: '<token>' is not a number" with file and line.
double parse_double(std::string_view token, const std::string& what, const std::string& file,
                    int line, bool allow_non_finite = false);
/// Parses a whole token as a signed 64-bit integer; same errors.
std::int64_t parse_int(std::string_view token, const std::string& what, const std::string& file,
                       int line);

/// Text quoted from a file, fit for a one-line message: at most `max_chars` characters (then
/// "..."), every byte outside printable ASCII (controls, DEL, bytes >= 0x80) shown as '?'.
std::string printable_snippet(std::string_view text, std::size_t max_chars = 40);

/// Shortest text that round-trips the double ("%.17g" semantics, classic locale).
std::string format_double(double v);
/// Shortest text that round-trips the float (0.22f as "0.22"), classic locale.
std::string format_float(float v);

/// Splits on any run of spaces/tabs (TUM, KITTI lines); empty tokens never appear.
void split_whitespace(std::string_view line, std::vector<std::string_view>& tokens);
/// Trims spaces, tabs and CR from both ends.
std::string_view trim(std::string_view s);
/// A path's extension in lower case (".ply" for "scan.PLY"; "" for none).
std::string lower_extension(const std::string& path);
/// True when `s` ends with `suffix` (file-name tests: ".config.yaml", ".pcd").
inline bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace roverkit::io
