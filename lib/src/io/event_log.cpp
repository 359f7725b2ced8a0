#include "roverkit/io/event_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <set>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/crc32.hpp"

namespace roverkit::io {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kCrcPrefix = " crc=";
constexpr std::size_t kCrcSuffixSize = 5 + 8;  // " crc=" and 8 hex digits
constexpr std::size_t kShownBytes = 200;

std::string errno_text() { return std::strerror(errno); }

// A byte that may not appear in any token: ASCII control characters, space and DEL.
bool is_separator_or_control(char c) {
  const auto u = static_cast<unsigned char>(c);
  return u <= 0x20 || u == 0x7F;
}

// Empty when `token` is a valid token, else what is wrong with it.
std::string token_problem(std::string_view token, bool allow_empty) {
  if (token.empty()) return allow_empty ? std::string() : std::string("is empty");
  for (const char c : token) {
    if (c == ' ') return "contains a space";
    if (c == '\n' || c == '\r') return "contains a newline";
    if (is_separator_or_control(c)) return "contains a control character";
    if (c == '=') return "contains '='";
  }
  return {};
}

void check_token(std::string_view token, const char* what, bool allow_empty) {
  const std::string problem = token_problem(token, allow_empty);
  ROVERKIT_ASSERT(problem.empty(), std::string("event log ") + what + " '" + std::string(token) +
                                       "' " + problem);
}

// A whole token as a 64-bit integer ('-' sign allowed when `allow_negative`, no '+').
std::optional<long long> parse_integer(std::string_view token, bool allow_negative) {
  if (token.empty() || (!allow_negative && token.front() == '-')) return std::nullopt;
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || ptr != token.data() + token.size()) return std::nullopt;
  return v;
}

std::optional<std::uint32_t> parse_crc(std::string_view hex) {
  if (hex.size() != 8) return std::nullopt;
  std::uint32_t v = 0;
  for (const char c : hex) {
    v <<= 4;
    if (c >= '0' && c <= '9') v |= static_cast<std::uint32_t>(c - '0');
    else if (c >= 'A' && c <= 'F') v |= static_cast<std::uint32_t>(c - 'A' + 10);
    else return std::nullopt;  // the journal writes upper case only
  }
  return v;
}

std::string shown(std::string_view bytes) {
  return std::string(bytes.substr(0, std::min(bytes.size(), kShownBytes)));
}

// Reads a whole file through an open descriptor.
std::string read_fd(int fd, const fs::path& path) {
  std::string text;
  char buf[1 << 16];
  off_t offset = 0;
  for (;;) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, offset);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError("cannot read the event log (" + errno_text() + ")", path.string());
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    offset += n;
  }
  return text;
}

void fsync_directory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw OutputError("cannot open the directory to sync it (" + errno_text() + ")", dir.string());
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0) {
    errno = saved;
    throw OutputError("cannot sync the directory (" + errno_text() + ")", dir.string());
  }
}

}  // namespace

std::optional<std::string> EventRecord::field(std::string_view key) const {
  for (const auto& [k, v] : fields) {
    if (k == key) return v;
  }
  return std::nullopt;
}

std::string format_event_record(long long seq, const EventTime& time, std::optional<long long> step,
                                std::string_view event, const EventFields& fields) {
  ROVERKIT_ASSERT(seq >= 0, "event log seq must be >= 0");
  check_token(time.wall_utc, "wall_utc", false);
  check_token(event, "event", false);
  std::string line = std::to_string(seq) + ' ' + std::to_string(time.mono_ns) + ' ' + time.wall_utc +
                     ' ' + (step ? std::to_string(*step) : std::string("-")) + ' ' + std::string(event);
  std::set<std::string_view> keys;
  for (const auto& [key, value] : fields) {
    check_token(key, "key", false);
    check_token(value, ("value of '" + key + "'").c_str(), true);
    ROVERKIT_ASSERT(key != "crc", "event log key 'crc' is reserved for the record's CRC");
    ROVERKIT_ASSERT(keys.insert(key).second, "event log key '" + key + "' repeats");
    line += ' ';
    line += key;
    line += '=';
    line += value;
  }
  const std::uint32_t crc = crc32(line);
  line += kCrcPrefix;
  line += crc32_hex(crc);
  line += '\n';
  return line;
}

std::optional<EventRecord> parse_event_record(std::string_view line, std::string* why) {
  const auto fail = [&](const std::string& reason) -> std::optional<EventRecord> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (line.size() < kCrcSuffixSize ||
      line.substr(line.size() - kCrcSuffixSize, kCrcPrefix.size()) != kCrcPrefix) {
    return fail("not a record (no ' crc=XXXXXXXX' at the end)");
  }
  const std::optional<std::uint32_t> crc = parse_crc(line.substr(line.size() - 8));
  if (!crc) return fail("not a record (the CRC is not 8 upper-case hex digits)");
  const std::string_view body = line.substr(0, line.size() - kCrcSuffixSize);
  const std::uint32_t actual = crc32(body);
  if (actual != *crc) {
    return fail("bad CRC (the record says " + crc32_hex(*crc) + ", its bytes give " +
                crc32_hex(actual) + ")");
  }
  // The CRC matches, so what follows only rejects records that no writer of this format makes.
  std::vector<std::string_view> tokens;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = body.find(' ', start);
    const std::string_view token = body.substr(start, end == std::string_view::npos ? end : end - start);
    if (token.empty()) return fail("not a record (empty token)");
    tokens.push_back(token);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  if (tokens.size() < 5) return fail("not a record (fewer than 5 tokens before the CRC)");
  for (const std::string_view t : tokens) {
    for (const char c : t) {
      if (is_separator_or_control(c)) return fail("not a record (control character)");
    }
  }
  EventRecord r;
  r.crc = *crc;
  const auto seq = parse_integer(tokens[0], false);
  if (!seq) return fail("not a record (seq '" + std::string(tokens[0]) + "' is not an integer >= 0)");
  r.seq = *seq;
  const auto mono = parse_integer(tokens[1], true);
  if (!mono) return fail("not a record (mono_ns '" + std::string(tokens[1]) + "' is not an integer)");
  r.time.mono_ns = *mono;
  r.time.wall_utc = std::string(tokens[2]);
  if (tokens[3] != "-") {
    const auto step = parse_integer(tokens[3], true);
    if (!step) return fail("not a record (step '" + std::string(tokens[3]) + "' is not an integer or '-')");
    r.step = *step;
  }
  if (tokens[4].find('=') != std::string_view::npos) return fail("not a record (no event name)");
  r.event = std::string(tokens[4]);
  std::set<std::string_view> keys;
  for (std::size_t i = 5; i < tokens.size(); ++i) {
    const std::size_t eq = tokens[i].find('=');
    if (eq == std::string_view::npos || eq == 0) {
      return fail("not a record (field '" + std::string(tokens[i]) + "' is not key=value)");
    }
    const std::string_view key = tokens[i].substr(0, eq);
    const std::string_view value = tokens[i].substr(eq + 1);
    if (value.find('=') != std::string_view::npos || key == "crc" || !keys.insert(key).second) {
      return fail("not a record (field '" + std::string(tokens[i]) + "')");
    }
    r.fields.emplace_back(std::string(key), std::string(value));
  }
  return r;
}

EventLogContents parse_event_log(std::string_view text, const std::string& file) {
  EventLogContents contents;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    ++line_no;
    const std::size_t nl = text.find('\n', pos);
    const bool has_newline = nl != std::string_view::npos;
    const std::size_t end = has_newline ? nl : text.size();
    const std::size_t next = has_newline ? nl + 1 : text.size();
    const std::string_view line = text.substr(pos, end - pos);
    const bool last = next == text.size();
    std::string why;
    std::optional<EventRecord> record;
    if (has_newline) {
      record = parse_event_record(line, &why);
    } else {
      why = "no newline at the end";
    }
    if (record) {
      record->line = line_no;
      contents.records.push_back(std::move(*record));
    } else if (last) {
      PartialRecord p;
      p.line = line_no;
      p.offset = pos;
      p.size = next - pos;
      p.reason = why;
      p.text = shown(text.substr(pos, next - pos));
      contents.partial = std::move(p);
    } else {
      throw InputError("corrupt event log record: " + why, file, line_no);
    }
    pos = next;
  }
  return contents;
}

EventLogContents read_event_log(const fs::path& path) {
  const std::string text = read_input_text(path.string());
  return parse_event_log(text, path.string());
}

std::string seq_problem(std::optional<long long> previous, long long seq) {
  const long long expected = previous ? *previous + 1 : 0;
  if (seq == expected) return {};
  if (!previous) return "the first record has seq " + std::to_string(seq) + ", not 0";
  return "seq jumps from " + std::to_string(*previous) + " to " + std::to_string(seq) +
         " (expected " + std::to_string(expected) + ")";
}

void check_event_seq(const EventLogContents& log, const std::string& file) {
  std::optional<long long> previous;
  for (const EventRecord& r : log.records) {
    const std::string problem = seq_problem(previous, r.seq);
    if (!problem.empty()) throw InputError(problem, file, r.line);
    previous = r.seq;
  }
}

std::optional<PartialRecord> repair_event_log(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const std::string reason = errno == ENOENT ? "no such file" : "cannot open (" + errno_text() + ")";
    throw InputError(reason, path.string());
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const std::string text = read_fd(fd, path);
  EventLogContents contents = parse_event_log(text, path.string());
  if (!contents.partial) return std::nullopt;
  if (::ftruncate(fd, static_cast<off_t>(contents.partial->offset)) != 0) {
    throw OutputError("cannot truncate the torn last record (" + errno_text() + ")", path.string());
  }
  if (::fsync(fd) != 0) {
    throw OutputError("cannot sync the repaired event log (" + errno_text() + ")", path.string());
  }
  return contents.partial;
}

EventLog::EventLog(fs::path path) : path_(std::move(path)) {
  bool created = true;
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0 && errno == EEXIST) {
    created = false;
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  }
  if (fd_ < 0) {
    throw OutputError("cannot open the event log for appending (" + errno_text() + ")", path_.string());
  }
  try {
    if (created) {
      fsync_directory(path_.parent_path());  // the new name must survive a power cut too
      return;
    }
    const EventLogContents contents = read_event_log(path_);
    if (contents.partial) {
      throw InputError("the event log ends in a torn record (" + contents.partial->reason +
                           "): repair it first (drive-rover --resume)",
                       path_.string(), contents.partial->line);
    }
    if (!contents.records.empty()) next_seq_ = contents.records.back().seq + 1;
  } catch (...) {
    close();
    throw;
  }
}

EventLog::~EventLog() { close(); }

EventLog::EventLog(EventLog&& other) noexcept
    : path_(std::move(other.path_)), fd_(other.fd_), next_seq_(other.next_seq_), failed_(other.failed_) {
  other.fd_ = -1;
}

EventLog& EventLog::operator=(EventLog&& other) noexcept {
  if (this != &other) {
    close();
    path_ = std::move(other.path_);
    fd_ = other.fd_;
    next_seq_ = other.next_seq_;
    failed_ = other.failed_;
    other.fd_ = -1;
  }
  return *this;
}

void EventLog::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void EventLog::append(const EventTime& time, std::optional<long long> step, std::string_view event,
                      const EventFields& fields) {
  ROVERKIT_ASSERT(fd_ >= 0, "append to a closed event log");
  const std::string record = format_event_record(next_seq_, time, step, event, fields);
  if (failed_) {
    throw OutputError("the event log failed earlier; its end is unknown until it is repaired",
                      path_.string());
  }
  ssize_t n;
  do {
    n = ::write(fd_, record.data(), record.size());  // one write(): O_APPEND puts it at the end
  } while (n < 0 && errno == EINTR);
  if (n != static_cast<ssize_t>(record.size())) {
    failed_ = true;
    throw OutputError(n < 0 ? "cannot write to the event log (" + errno_text() + ")"
                            : "short write to the event log (" + std::to_string(n) + " of " +
                                  std::to_string(record.size()) + " bytes; disk full?)",
                      path_.string());
  }
  if (::fdatasync(fd_) != 0) {
    failed_ = true;
    throw OutputError("cannot sync the event log (" + errno_text() + ")", path_.string());
  }
  ++next_seq_;
}

}  // namespace roverkit::io
