#pragma once
/// @file events.log, the journal of a dataset (hardware.md section 5, "Data"). One record per line:
///
///     seq mono_ns wall_utc step event key=value ... crc=XXXXXXXX
///
/// `seq` counts records from 0; `mono_ns` is a monotonic clock [ns] and `wall_utc` the UTC time,
/// both supplied by the caller (the simulator passes a simulated clock, so datasets are
/// byte-identical per seed); `step` is an integer, or `-` for a run-level event; the fields follow
/// in the order given; the CRC-32 (crc32.hpp, 8 upper-case hex digits) covers every byte before
/// ` crc=`. Tokens are separated by single spaces, so no token may contain a space, a tab, a
/// newline or (in keys and values) an `=`.
///
/// Durability: the log is opened O_APPEND, each record is written with one write() and then
/// fdatasync()ed. A power cut can leave at most the last line torn (no '\n', a bad CRC, or
/// garbage); readers report it, repair_event_log() truncates it (`drive-rover --resume`). A bad
/// record before the last line is corruption, not a torn write, and is an InputError.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace roverkit::io {

/// key=value fields of a record, in order.
using EventFields = std::vector<std::pair<std::string, std::string>>;

/// The time stamps of a record, supplied by the caller.
struct EventTime {
  std::int64_t mono_ns = 0;  ///< monotonic clock [ns] (CLOCK_MONOTONIC, or the simulated clock)
  std::string wall_utc;      ///< UTC time, ISO 8601 without spaces ("2026-12-13T19:43:01.123Z")
};

/// One parsed record.
struct EventRecord {
  long long seq = 0;
  EventTime time;
  std::optional<long long> step;  ///< nullopt for a run-level event (`-`)
  std::string event;              ///< "step_start", "move_done", "frame", "step_done", "fault", ...
  EventFields fields;
  std::uint32_t crc = 0;
  int line = 0;  ///< 1-based line in the file

  /// The value of field `key`, or nullopt when the record has no such field.
  std::optional<std::string> field(std::string_view key) const;
};

/// A torn last line: what a power cut or a failed write left at the end of the log.
struct PartialRecord {
  int line = 0;               ///< 1-based line it starts on
  std::uint64_t offset = 0;   ///< byte offset where it starts (the repaired log's size)
  std::uint64_t size = 0;     ///< its length in bytes, with its '\n' if it has one
  std::string reason;         ///< "no newline at the end", "bad CRC (...)", "not a record (...)"
  std::string text;           ///< its bytes (at most 200, for reports)
};

struct EventLogContents {
  std::vector<EventRecord> records;     ///< the complete records, in file order
  std::optional<PartialRecord> partial; ///< a torn last line, if any
};

/// The line EventLog::append writes, with its CRC and '\n'. Throws InternalError (a bug in the
/// caller) when a token is empty or contains a space, tab, newline or '=' (keys and values), a
/// key repeats or is `crc`, or seq is negative.
std::string format_event_record(long long seq, const EventTime& time, std::optional<long long> step,
                                std::string_view event, const EventFields& fields);

/// Parses one line (without its '\n'). Returns nullopt, with the reason in `why` when given, when
/// it is not a complete record with a valid CRC.
std::optional<EventRecord> parse_event_record(std::string_view line, std::string* why = nullptr);

/// Parses a whole log; `file` is used in messages. A bad record before the last line is an
/// InputError naming the file and line; a bad last line, or one without '\n', is returned as
/// `partial`. Sequence numbers are not checked here (check_event_seq, dataset_check.hpp).
EventLogContents parse_event_log(std::string_view text, const std::string& file);
/// Reads and parses a log file (missing or unreadable: InputError).
EventLogContents read_event_log(const std::filesystem::path& path);

/// Empty when a record's `seq` follows `previous` (nullopt: it is the first record, which has
/// seq 0), else what is wrong ("seq jumps from 3 to 5 (expected 4)": a record was lost).
std::string seq_problem(std::optional<long long> previous, long long seq);
/// Checks that the records' seq run 0, 1, 2, ... with no gap (what dataset_check does for a
/// whole dataset); InputError naming `file` and the line of the first break.
void check_event_seq(const EventLogContents& log, const std::string& file);

/// Truncates a torn last line (ftruncate, then fsync) and returns what it removed, or nullopt
/// when the log was whole (then nothing is written). Throws InputError for a missing file or a
/// corrupt record before the last line, OutputError when the truncation fails.
std::optional<PartialRecord> repair_event_log(const std::filesystem::path& path);

/// The journal, open for appending. Opening creates the file (and fsyncs its directory) or
/// continues an existing log after its last record's seq. An existing log that ends in a torn
/// line is refused (InputError: repair_event_log() first), since the next record would be glued
/// onto it.
class EventLog {
 public:
  explicit EventLog(std::filesystem::path path);
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  EventLog(EventLog&& other) noexcept;
  EventLog& operator=(EventLog&& other) noexcept;

  /// Writes one record (one write(), then fdatasync()). Bad tokens: InternalError (see
  /// format_event_record). A failed or short write, or a failed fdatasync, throws OutputError, and
  /// every later append throws too: the tail of the log is then unknown until it is repaired.
  void append(const EventTime& time, std::optional<long long> step, std::string_view event,
              const EventFields& fields = {});

  /// The seq the next record gets.
  long long next_seq() const { return next_seq_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void close() noexcept;
  std::filesystem::path path_;
  int fd_ = -1;
  long long next_seq_ = 0;
  bool failed_ = false;
};

}  // namespace roverkit::io
