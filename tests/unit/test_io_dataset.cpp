// Unit tests of the dataset's integrity layer: CRC-32 and SHA-256, the events.log journal
// (hardware.md section 5), the plan YAML, and the dataset validator behind `drive-rover --check`.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/range_map.hpp"
#include "roverkit/core/trajectory.hpp"
#include "roverkit/io/crc32.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/dataset_check.hpp"
#include "roverkit/io/event_log.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/plan.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/io/sha256.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/trajectory_io.hpp"
#include "temp_dir.hpp"

namespace roverkit::io {
namespace {

namespace fs = std::filesystem;
using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;
using roverkit::testing::FileSizeLimit;
using roverkit::testing::read_file;
using roverkit::testing::TempDir;
using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPi = 3.14159265358979323846;

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// ---------------------------------------------------------------------------------------------
// CRC-32

TEST(Crc32, KnownValues) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);  // the catalogue's check value
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crc32("a"), 0xE8B7BE43u);
  EXPECT_EQ(crc32("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
  EXPECT_EQ(crc32(std::string(32, '\0')), 0x190A55ADu);
  EXPECT_EQ(crc32(std::string(32, '\xFF')), 0xFF6CAB0Bu);
}

TEST(Crc32, IncrementalEqualsWhole) {
  const std::string text = "0 1000 2026-12-13T19:43:01.000Z 3 step_done left_rad=1.5 right_rad=1.25";
  for (std::size_t cut = 0; cut <= text.size(); ++cut) {
    const std::uint32_t first = crc32(std::string_view(text).substr(0, cut));
    EXPECT_EQ(crc32_update(first, std::string_view(text).substr(cut)), crc32(text)) << "cut " << cut;
  }
  Crc32 c;
  for (const char ch : text) c.update(&ch, 1);
  EXPECT_EQ(c.value(), crc32(text));
  c.reset();
  EXPECT_EQ(c.value(), 0u);
  c.update("1234");
  c.update("56789");
  EXPECT_EQ(c.value(), 0xCBF43926u);
}

TEST(Crc32, HexIsEightUpperCaseDigits) {
  EXPECT_EQ(crc32_hex(0xCBF43926u), "CBF43926");
  EXPECT_EQ(crc32_hex(0x1u), "00000001");
  EXPECT_EQ(crc32_hex(0u), "00000000");
  EXPECT_EQ(crc32_hex(0xFFFFFFFFu), "FFFFFFFF");
}

// ---------------------------------------------------------------------------------------------
// SHA-256 (FIPS 180-4; the vectors are NIST's)

TEST(Sha256, NistVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),  // 448 bits
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrl"
                       "mnopqrsmnopqrstnopqrstu"),  // 896 bits
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalEqualsWholeAcrossBlockBoundaries) {
  // Lengths around the padding limits (55, 56 bytes) and the block size (64).
  for (const std::size_t n : {0u, 1u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 128u, 1000u}) {
    std::string text(n, '\0');
    for (std::size_t i = 0; i < n; ++i) text[i] = static_cast<char>('a' + (i * 7) % 26);
    const std::string whole = sha256_hex(text);
    for (const std::size_t chunk : {1u, 3u, 63u, 64u, 65u}) {
      Sha256 h;
      for (std::size_t i = 0; i < n; i += chunk) h.update(std::string_view(text).substr(i, chunk));
      EXPECT_EQ(h.hex_digest(), whole) << "length " << n << ", chunk " << chunk;
    }
  }
  // digest() resets: the same object hashes a second message from scratch.
  Sha256 h;
  h.update("abc");
  h.digest();
  EXPECT_EQ(h.hex_digest(), sha256_hex(""));
}

TEST(Sha256, File) {
  const TempDir dir;
  std::string bytes(200000, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 31 % 251);
  write_bytes(dir / "blob", bytes);
  EXPECT_EQ(sha256_file_hex(dir / "blob"), sha256_hex(bytes));
  write_bytes(dir / "abc", "abc");
  EXPECT_EQ(sha256_file_hex(dir / "abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const InputError e = expect_input_error([&] { sha256_file_hex(dir / "none"); });
  EXPECT_EQ(e.file(), (dir / "none").string());
  EXPECT_THROW(sha256_file_hex(dir.path()), InputError);
}

TEST(Sha256, IsSha256Hex) {
  EXPECT_TRUE(is_sha256_hex(sha256_hex("x")));
  EXPECT_FALSE(is_sha256_hex(""));
  EXPECT_FALSE(is_sha256_hex(std::string(63, 'a')));
  EXPECT_FALSE(is_sha256_hex(std::string(65, 'a')));
  EXPECT_FALSE(is_sha256_hex(std::string(64, 'A')));
  EXPECT_FALSE(is_sha256_hex(std::string(64, 'g')));
}

// ---------------------------------------------------------------------------------------------
// events.log

EventTime sim_time(std::int64_t mono_ns) { return EventTime{mono_ns, "2026-12-13T19:43:01.000Z"}; }

// Writes `n` records (a run_start, then step_start/step_done pairs) and returns the file's bytes.
std::string write_log(const fs::path& path, int n) {
  EventLog log(path);
  for (int i = 0; i < n; ++i) {
    if (i == 0) {
      log.append(sim_time(0), std::nullopt, "run_start", {{"plan", "plans/square.yaml"}, {"seed", "7"}});
    } else {
      log.append(sim_time(1000000LL * i), (i - 1) / 2, i % 2 ? "step_start" : "step_done",
                 {{"left_rad", std::to_string(i)}, {"right_rad", "-0.5"}});
    }
  }
  return read_file(path);
}

// Byte offset where 1-based line `line` starts.
std::size_t line_offset(const std::string& text, int line) {
  std::size_t pos = 0;
  for (int l = 1; l < line; ++l) pos = text.find('\n', pos) + 1;
  return pos;
}

TEST(EventLog, RecordFormat) {
  const std::string line = format_event_record(0, EventTime{1000, "2026-12-13T19:43:01.123Z"}, std::nullopt,
                                               "run_start", {{"plan", "p.yaml"}, {"seed", "7"}});
  const std::string body = "0 1000 2026-12-13T19:43:01.123Z - run_start plan=p.yaml seed=7";
  EXPECT_EQ(line, body + " crc=" + crc32_hex(crc32(body)) + "\n");
  EXPECT_EQ(format_event_record(12, sim_time(-5), 3, "step_done", {}),
            "12 -5 2026-12-13T19:43:01.000Z 3 step_done crc=" +
                crc32_hex(crc32("12 -5 2026-12-13T19:43:01.000Z 3 step_done")) + "\n");
}

TEST(EventLog, AppendThenReadRoundTrip) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  {
    EventLog log(path);
    EXPECT_EQ(log.next_seq(), 0);
    EXPECT_EQ(log.path(), path);
    log.append(EventTime{5, "2026-12-13T19:43:01.123Z"}, std::nullopt, "run_start",
               {{"plan", "plans/square.yaml"}, {"rover", "rocky7.yaml"}});
    log.append(EventTime{1500000000, "2026-12-13T19:43:02.623Z"}, 0, "step_done",
               {{"left_rad", "0"}, {"right_rad", "0"}, {"note", ""}});
    log.append(EventTime{1600000000, "2026-12-13T19:43:02.723Z"}, 1, "fault", {});
    EXPECT_EQ(log.next_seq(), 3);
  }
  const std::string text = read_file(path);
  EXPECT_EQ(text, format_event_record(0, EventTime{5, "2026-12-13T19:43:01.123Z"}, std::nullopt, "run_start",
                                      {{"plan", "plans/square.yaml"}, {"rover", "rocky7.yaml"}}) +
                      format_event_record(1, EventTime{1500000000, "2026-12-13T19:43:02.623Z"}, 0, "step_done",
                                          {{"left_rad", "0"}, {"right_rad", "0"}, {"note", ""}}) +
                      format_event_record(2, EventTime{1600000000, "2026-12-13T19:43:02.723Z"}, 1, "fault", {}));

  const EventLogContents c = read_event_log(path);
  EXPECT_FALSE(c.partial.has_value());
  ASSERT_EQ(c.records.size(), 3u);
  const EventRecord& a = c.records[0];
  EXPECT_EQ(a.seq, 0);
  EXPECT_EQ(a.time.mono_ns, 5);
  EXPECT_EQ(a.time.wall_utc, "2026-12-13T19:43:01.123Z");
  EXPECT_FALSE(a.step.has_value());
  EXPECT_EQ(a.event, "run_start");
  EXPECT_EQ(a.fields, (EventFields{{"plan", "plans/square.yaml"}, {"rover", "rocky7.yaml"}}));
  EXPECT_EQ(a.line, 1);
  EXPECT_EQ(a.field("rover"), std::optional<std::string>("rocky7.yaml"));
  EXPECT_FALSE(a.field("seed").has_value());
  const EventRecord& b = c.records[1];
  EXPECT_EQ(b.seq, 1);
  EXPECT_EQ(b.step, std::optional<long long>(0));
  EXPECT_EQ(b.time.mono_ns, 1500000000);
  EXPECT_EQ(b.field("note"), std::optional<std::string>(""));
  EXPECT_EQ(b.fields.size(), 3u);  // in the order given
  EXPECT_EQ(b.fields[0].first, "left_rad");
  EXPECT_EQ(b.fields[2].first, "note");
  EXPECT_EQ(c.records[2].event, "fault");
  EXPECT_TRUE(c.records[2].fields.empty());
  EXPECT_EQ(c.records[2].line, 3);
}

TEST(EventLog, SeqContinuesAfterReopen) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  const std::string before = write_log(path, 4);
  {
    EventLog log(path);
    EXPECT_EQ(log.next_seq(), 4);
    log.append(sim_time(99), std::nullopt, "resume", {{"baseline_left", "0"}});
  }
  EXPECT_THAT(read_file(path), StartsWith(before));  // O_APPEND keeps what was there
  const EventLogContents c = read_event_log(path);
  ASSERT_EQ(c.records.size(), 5u);
  for (std::size_t i = 0; i < c.records.size(); ++i) EXPECT_EQ(c.records[i].seq, static_cast<long long>(i));
  EXPECT_EQ(c.records.back().event, "resume");
  // An empty existing log starts at 0.
  write_bytes(dir / "empty.log", "");
  EXPECT_EQ(EventLog(dir / "empty.log").next_seq(), 0);
}

TEST(EventLog, MovedLogKeepsWriting) {
  const TempDir dir;
  EventLog a(dir / "events.log");
  a.append(sim_time(0), std::nullopt, "run_start");
  EventLog b(std::move(a));
  b.append(sim_time(1), 0, "step_done");
  EXPECT_EQ(b.next_seq(), 2);
  EXPECT_EQ(read_event_log(dir / "events.log").records.size(), 2u);
}

TEST(EventLog, TruncatedLastLineIsDetectedAndRepaired) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  const std::string whole = write_log(path, 5);
  const std::size_t last = line_offset(whole, 5);
  write_bytes(path, whole.substr(0, whole.size() - 7));  // a power cut mid-record: no '\n'
  const EventLogContents c = read_event_log(path);
  ASSERT_EQ(c.records.size(), 4u);
  ASSERT_TRUE(c.partial.has_value());
  EXPECT_EQ(c.partial->line, 5);
  EXPECT_EQ(c.partial->offset, last);
  EXPECT_EQ(c.partial->size, whole.size() - 7 - last);
  EXPECT_THAT(c.partial->reason, HasSubstr("no newline"));
  EXPECT_EQ(c.partial->text, whole.substr(last, whole.size() - 7 - last));

  // Appending is refused until the log is repaired (the next record would be glued onto it).
  const InputError refused = expect_input_error([&] { EventLog log(path); });
  EXPECT_THAT(refused.message(), HasSubstr("repair"));
  EXPECT_EQ(refused.line(), 5);
  EXPECT_EQ(read_file(path).size(), whole.size() - 7);

  const std::optional<PartialRecord> removed = repair_event_log(path);
  ASSERT_TRUE(removed.has_value());
  EXPECT_EQ(removed->line, 5);
  EXPECT_EQ(removed->offset, last);
  EXPECT_EQ(fs::file_size(path), last);  // shorter, the earlier records intact
  EXPECT_EQ(read_file(path), whole.substr(0, last));
  const EventLogContents after = read_event_log(path);
  EXPECT_FALSE(after.partial.has_value());
  ASSERT_EQ(after.records.size(), 4u);
  EXPECT_EQ(after.records.back().seq, 3);
  // A whole log needs no repair, and is left alone.
  EXPECT_FALSE(repair_event_log(path).has_value());
  EXPECT_EQ(read_file(path), whole.substr(0, last));
  // Writing continues after the last whole record.
  EventLog log(path);
  EXPECT_EQ(log.next_seq(), 4);
}

TEST(EventLog, CorruptedLastLineIsDetectedAndRepaired) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  std::string text = write_log(path, 3);
  const std::size_t last = line_offset(text, 3);
  text[last + 2] = text[last + 2] == '9' ? '8' : '9';  // its '\n' is there, its CRC no longer matches
  write_bytes(path, text);
  const EventLogContents c = read_event_log(path);
  ASSERT_EQ(c.records.size(), 2u);
  ASSERT_TRUE(c.partial.has_value());
  EXPECT_EQ(c.partial->line, 3);
  EXPECT_THAT(c.partial->reason, HasSubstr("bad CRC"));
  EXPECT_EQ(c.partial->size, text.size() - last);

  const std::optional<PartialRecord> removed = repair_event_log(path);
  ASSERT_TRUE(removed.has_value());
  EXPECT_THAT(removed->reason, HasSubstr("bad CRC"));
  EXPECT_LT(fs::file_size(path), text.size());
  EXPECT_EQ(read_file(path), text.substr(0, last));
  EXPECT_EQ(read_event_log(path).records.size(), 2u);
}

TEST(EventLog, GarbageAtTheEndIsAPartialRecord) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  const std::string whole = write_log(path, 2);
  // A file system that extended the file but lost the data shows zeros; an unparsable line too.
  for (const std::string& tail : {std::string(16, '\0'), std::string("garbage\n"), std::string("\n")}) {
    write_bytes(path, whole + tail);
    const EventLogContents c = read_event_log(path);
    EXPECT_EQ(c.records.size(), 2u);
    ASSERT_TRUE(c.partial.has_value());
    EXPECT_EQ(c.partial->line, 3);
    EXPECT_EQ(c.partial->size, tail.size());
    ASSERT_TRUE(repair_event_log(path).has_value());
    EXPECT_EQ(read_file(path), whole);
  }
}

TEST(EventLog, CorruptedMiddleLineIsAnInputError) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  std::string text = write_log(path, 4);
  const std::size_t second = line_offset(text, 2);
  text[second + 4] = 'X';
  write_bytes(path, text);
  const InputError e = expect_input_error([&] { read_event_log(path); });
  EXPECT_EQ(e.file(), path.string());
  EXPECT_EQ(e.line(), 2);
  EXPECT_THAT(e.message(), HasSubstr("bad CRC"));
  // Corruption is not a torn write: repair refuses it and changes nothing.
  EXPECT_EQ(expect_input_error([&] { repair_event_log(path); }).line(), 2);
  EXPECT_EQ(read_file(path), text);
  EXPECT_EQ(expect_input_error([&] { EventLog log(path); }).line(), 2);
  // A line removed from the middle leaves whole records: reading succeeds, the seq gap is for
  // the dataset check to report.
  const std::string good = write_log(dir / "b.log", 4);
  write_bytes(dir / "b.log", good.substr(0, line_offset(good, 2)) + good.substr(line_offset(good, 3)));
  EXPECT_EQ(read_event_log(dir / "b.log").records.size(), 3u);
}

TEST(EventLog, MissingFile) {
  const TempDir dir;
  EXPECT_EQ(expect_input_error([&] { read_event_log(dir / "none.log"); }).file(), (dir / "none.log").string());
  EXPECT_THROW(repair_event_log(dir / "none.log"), InputError);
  EXPECT_FALSE(fs::exists(dir / "none.log"));
  EXPECT_THROW(EventLog(dir / "no_such_dir" / "events.log"), OutputError);
}

TEST(EventLog, RefusesTokensThatWouldBreakTheLine) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  EventLog log(path);
  log.append(sim_time(0), std::nullopt, "run_start");
  const std::string before = read_file(path);
  const auto refused = [&](const EventTime& t, std::string_view event, const EventFields& fields) {
    const InternalError e = expect_error<InternalError>([&] { log.append(t, 1, event, fields); });
    return e.message();
  };
  EXPECT_THAT(refused(sim_time(1), "note", {{"text", "two words"}}), HasSubstr("space"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"text", "a=b"}}), HasSubstr("'='"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"text", "line\nbreak"}}), HasSubstr("newline"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"text", "tab\there"}}), HasSubstr("control"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"my key", "v"}}), HasSubstr("space"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"", "v"}}), HasSubstr("empty"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"k=", "v"}}), HasSubstr("'='"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"crc", "0"}}), HasSubstr("reserved"));
  EXPECT_THAT(refused(sim_time(1), "note", {{"k", "1"}, {"k", "2"}}), HasSubstr("repeats"));
  EXPECT_THAT(refused(sim_time(1), "step done", {}), HasSubstr("space"));
  EXPECT_THAT(refused(sim_time(1), "", {}), HasSubstr("empty"));
  EXPECT_THAT(refused(EventTime{1, "2026-12-13 19:43:01"}, "note", {}), HasSubstr("wall_utc"));
  EXPECT_THAT(refused(EventTime{1, ""}, "note", {}), HasSubstr("wall_utc"));
  // Nothing was written, and the next record still gets seq 1.
  EXPECT_EQ(read_file(path), before);
  EXPECT_EQ(log.next_seq(), 1);
}

TEST(EventLog, AFailedWriteThrowsAndLeavesARepairableTail) {
  const TempDir dir;
  const fs::path path = dir / "events.log";
  const std::string before = write_log(path, 2);
  EventLog log(path);
  {
    const FileSizeLimit limit(before.size() + 10);  // a full disk, 10 bytes into the next record
    EXPECT_THROW(log.append(sim_time(5), 1, "step_done", {{"left_rad", "1"}}), OutputError);
  }
  // The end of the log is unknown now: later appends refuse until the log is repaired.
  EXPECT_THROW(log.append(sim_time(6), 1, "step_done"), OutputError);
  const EventLogContents c = read_event_log(path);
  EXPECT_EQ(c.records.size(), 2u);
  ASSERT_TRUE(c.partial.has_value());
  EXPECT_EQ(c.partial->size, 10u);
  ASSERT_TRUE(repair_event_log(path).has_value());
  EXPECT_EQ(read_file(path), before);
  EXPECT_EQ(EventLog(path).next_seq(), 2);
}

TEST(EventLog, ParseRecordRejectsMalformedLines) {
  const auto sealed = [](const std::string& body) { return body + " crc=" + crc32_hex(crc32(body)); };
  std::string why;
  EXPECT_TRUE(parse_event_record(sealed("0 1 t - run_start"), &why).has_value()) << why;
  for (const std::string& bad :
       {std::string(""), std::string("0 1 t - run_start"), sealed("0 1 t -"), sealed("-1 1 t - e"),
        sealed("x 1 t - e"), sealed("0 1.5 t - e"), sealed("0 1 t 2x e"), sealed("0  1 t - e"),
        sealed("0 1 t - e k"), sealed("0 1 t - e =v"), sealed("0 1 t - e k=v k=w"), sealed("0 1 t - e k=v=w"),
        sealed("0 1 t - k=v"), sealed(" 0 1 t - e")}) {
    EXPECT_FALSE(parse_event_record(bad, &why).has_value()) << bad;
  }
  // Lower-case hex is not what the journal writes.
  std::string lower = sealed("0 1 t - e");
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  EXPECT_FALSE(parse_event_record(lower, &why).has_value());
  EXPECT_THAT(why, HasSubstr("upper-case"));
}

// ---------------------------------------------------------------------------------------------
// Plan

const char* const kExamplePlan = R"(name: paper-35                 # optional, default the file stem
description: "The 35-step square of the paper"
speed_mps: 0.05
accel_mps2: 0.1
settle_s: 0.5
steps:
  - {drive_m: 0.10}
  - {turn_deg: 10, settle_s: 1.0}
  - {approach: goal}
)";

TEST(Plan, ExampleParses) {
  const Plan plan = parse_plan(kExamplePlan, "plans/example.yaml");
  EXPECT_EQ(plan.name, "paper-35");
  EXPECT_EQ(plan.description, "The 35-step square of the paper");
  EXPECT_EQ(plan.source_file, "plans/example.yaml");
  EXPECT_EQ(plan.sha256, sha256_hex(kExamplePlan));
  ASSERT_EQ(plan.steps.size(), 3u);

  const PlanStep& drive = plan.steps[0];
  EXPECT_EQ(drive.kind, PlanStep::Kind::kDrive);
  EXPECT_DOUBLE_EQ(drive.drive_m, 0.10);
  EXPECT_EQ(drive.turn_rad, 0.0);
  EXPECT_DOUBLE_EQ(drive.speed_mps, 0.05);
  EXPECT_DOUBLE_EQ(drive.accel_mps2, 0.1);
  EXPECT_DOUBLE_EQ(drive.settle_s, 0.5);
  EXPECT_EQ(drive.line, 7);

  const PlanStep& turn = plan.steps[1];
  EXPECT_EQ(turn.kind, PlanStep::Kind::kTurn);
  EXPECT_DOUBLE_EQ(turn.turn_rad, 10.0 * kPi / 180.0);  // stored in radians
  EXPECT_EQ(turn.drive_m, 0.0);
  EXPECT_DOUBLE_EQ(turn.settle_s, 1.0);  // overridden
  EXPECT_DOUBLE_EQ(turn.speed_mps, 0.05);
  EXPECT_EQ(turn.line, 8);

  const PlanStep& approach = plan.steps[2];
  EXPECT_EQ(approach.kind, PlanStep::Kind::kApproach);
  EXPECT_EQ(approach.approach, "goal");
  EXPECT_EQ(approach.line, 9);

  EXPECT_DOUBLE_EQ(plan.total_drive_m(), 0.10);
  EXPECT_DOUBLE_EQ(plan.total_turn_rad(), 10.0 * kPi / 180.0);
}

TEST(Plan, DefaultsOverridesAndTotals) {
  const Plan plan = parse_plan(
      "speed_mps: 0.08\n"
      "steps:\n"
      "  - drive_m: 0.25\n"
      "    speed_mps: 0.02\n"
      "    accel_mps2: 0.5\n"
      "  - {drive_m: -0.15}\n"
      "  - {turn_deg: -90, settle_s: 0}\n",
      "square.yaml");
  EXPECT_EQ(plan.name, "square");  // the file stem
  EXPECT_EQ(plan.description, "");
  ASSERT_EQ(plan.steps.size(), 3u);
  EXPECT_DOUBLE_EQ(plan.steps[0].speed_mps, 0.02);
  EXPECT_DOUBLE_EQ(plan.steps[0].accel_mps2, 0.5);
  EXPECT_DOUBLE_EQ(plan.steps[1].speed_mps, 0.08);  // the plan's default
  EXPECT_DOUBLE_EQ(plan.steps[1].accel_mps2, 0.1);  // the built-in default
  EXPECT_DOUBLE_EQ(plan.steps[1].drive_m, -0.15);   // reverses
  EXPECT_DOUBLE_EQ(plan.steps[2].turn_rad, -kPi / 2);
  EXPECT_EQ(plan.steps[2].settle_s, 0.0);
  EXPECT_DOUBLE_EQ(plan.total_drive_m(), 0.40);  // distances, not displacement
  EXPECT_DOUBLE_EQ(plan.total_turn_rad(), kPi / 2);
}

TEST(Plan, ReadFromAFile) {
  const TempDir dir;
  const fs::path path = dir.write("paper-35.yaml", "steps:\n  - {drive_m: 0.1}\n");
  const Plan plan = read_plan(path.string());
  EXPECT_EQ(plan.name, "paper-35");
  EXPECT_EQ(plan.source_file, path.string());
  EXPECT_EQ(plan.sha256, sha256_file_hex(path));
  EXPECT_EQ(expect_input_error([&] { read_plan((dir / "none.yaml").string()); }).file(),
            (dir / "none.yaml").string());
}

TEST(Plan, BadInputIsAnInputErrorNamingTheLine) {
  struct Case {
    const char* text;
    int line;
    const char* message;
  };
  const Case cases[] = {
      {"steps:\n  - {drive_m: 0}\n", 2, "'steps[0].drive_m' must not be 0"},
      {"steps:\n  - {drive_m: 0.1}\n  - {turn_deg: 0.0}\n", 3, "'steps[1].turn_deg' must not be 0"},
      {"steps:\n  - {drive_m: .nan}\n", 2, "drive_m"},
      {"steps:\n  - {turn_deg: .inf}\n", 2, "turn_deg"},
      {"steps:\n  - {drive_m: far}\n", 2, "drive_m"},
      {"steps:\n  - {drive_m: 0.1, speed: 2}\n", 2, "unknown key 'steps[0].speed'"},
      {"steps:\n  - {drive: 0.1}\n", 2, "unknown key 'steps[0].drive'"},
      {"speed_mps: 0.1\nsteps:\n  - {drive_m: 0.1}\ncolour: red\n", 4, "unknown key 'colour'"},
      {"name: x\nsteps: []\n", 2, "empty"},
      {"name: x\n", 1, "missing key 'steps'"},
      {"steps:\n", 1, "missing key 'steps'"},
      {"steps: {drive_m: 1}\n", 1, "list"},
      {"steps:\n  - 0.1\n", 2, "must be a mapping"},
      {"steps:\n  - {drive_m: 0.1, turn_deg: 5}\n", 2, "exactly one of drive_m, turn_deg, approach"},
      {"steps:\n  - {settle_s: 1}\n", 2, "exactly one"},
      {"steps:\n  - {approach: [1]}\n", 2, "approach"},
      {"steps:\n  - {approach: the goal}\n", 2, "approach"},
      {"speed_mps: 0\nsteps:\n  - {drive_m: 0.1}\n", 1, "'speed_mps' must be > 0"},
      {"accel_mps2: -1\nsteps:\n  - {drive_m: 0.1}\n", 1, "'accel_mps2' must be > 0"},
      {"steps:\n  - {drive_m: 0.1}\n  - {drive_m: 0.1,\n     settle_s: -0.5}\n", 4, "'steps[1].settle_s' must be >= 0"},
      {"steps:\n  - {drive_m: 0.1, speed_mps: -0.05}\n", 2, "'steps[0].speed_mps' must be > 0"},
      {"name: \"\"\nsteps:\n  - {drive_m: 0.1}\n", 1, "'name'"},
      {"steps:\n  - {drive_m: 0.1, drive_m: 0.2}\n", 2, "duplicate key"},
      {"steps: [\n", 2, "invalid YAML"},
      {"- {drive_m: 0.1}\n", 1, "mapping"},
  };
  for (const Case& c : cases) {
    const InputError e = expect_input_error([&] { parse_plan(c.text, "bad.yaml"); });
    EXPECT_EQ(e.file(), "bad.yaml") << c.text;
    EXPECT_EQ(e.line(), c.line) << c.text << " -> " << e.describe();
    EXPECT_THAT(e.message(), HasSubstr(c.message)) << c.text;
  }
  const InputError empty = expect_input_error([&] { parse_plan("", "empty.yaml"); });
  EXPECT_EQ(empty.file(), "empty.yaml");
  EXPECT_THAT(empty.message(), HasSubstr("empty"));
}

TEST(Plan, TimesOutsidePlausibleBoundsAreRefusedNamingTheLine) {
  // Audit: settle_s 1e12 s overflowed the nanosecond clock to no wait; 1e-12 m/s and 1e-300 m/s^2
  // drove 0.05 m in 0 s.
  struct Case {
    const char* text;
    int line;
    const char* message;
  };
  const Case cases[] = {
      {"settle_s: 1e12\nsteps:\n  - {drive_m: 0.05}\n", 1,
       "'settle_s' must be in [0, 3600] s (got 1e+12)"},
      {"steps:\n  - {drive_m: 0.05,\n     settle_s: 1e10}\n", 3,
       "'steps[0].settle_s' must be in [0, 3600] s"},
      {"speed_mps: 1e-12\nsteps:\n  - {drive_m: 0.05}\n", 1,
       "'speed_mps' must be in [1e-04, 10] m/s"},
      {"steps:\n  - {drive_m: 0.05, speed_mps: 20}\n", 2,
       "'steps[0].speed_mps' must be in [1e-04, 10] m/s"},
      {"accel_mps2: 1e-300\nsteps:\n  - {drive_m: 0.05}\n", 1,
       "'accel_mps2' must be in [1e-04, 100] m/s^2"},
      {"accel_mps2: 1e300\nsteps:\n  - {drive_m: 0.05}\n", 1, "'accel_mps2' must be in"},
  };
  for (const Case& c : cases) {
    const InputError e = expect_input_error([&] { parse_plan(c.text, "times.yaml"); });
    EXPECT_EQ(e.file(), "times.yaml") << c.text;
    EXPECT_EQ(e.line(), c.line) << c.text << " -> " << e.describe();
    EXPECT_THAT(e.message(), HasSubstr(c.message)) << c.text;
  }
  // The bounds themselves are fine.
  const Plan edge =
      parse_plan("speed_mps: 1e-4\naccel_mps2: 100\nsettle_s: 3600\nsteps:\n  - {drive_m: 0.05}\n",
                 "edge.yaml");
  EXPECT_EQ(edge.steps[0].settle_s, 3600.0);
}

// ---------------------------------------------------------------------------------------------
// Event sequence numbers

TEST(EventLog, CheckEventSeqFindsALostRecord) {
  std::string text;
  for (long long seq : {0, 1, 2, 3, 5})
    text += format_event_record(seq, sim_time(seq), std::nullopt, "e", {});
  const EventLogContents log =
      parse_event_log(text, "events.log");  // parses: seq is not its business
  ASSERT_EQ(log.records.size(), 5u);
  const InputError e = expect_input_error([&] { check_event_seq(log, "events.log"); });
  EXPECT_EQ(e.message(), "seq jumps from 3 to 5 (expected 4)");
  EXPECT_EQ(e.file(), "events.log");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(seq_problem(std::nullopt, 0), "");
  EXPECT_EQ(seq_problem(std::nullopt, 1), "the first record has seq 1, not 0");
  EXPECT_EQ(seq_problem(4, 5), "");
  const std::string whole = format_event_record(0, sim_time(0), std::nullopt, "a", {}) +
                            format_event_record(1, sim_time(1), std::nullopt, "b", {});
  EXPECT_NO_THROW(check_event_seq(parse_event_log(whole, "ok.log"), "ok.log"));
}

// ---------------------------------------------------------------------------------------------
// Dataset paths

TEST(Dataset, RoverPathResolvesAgainstTheDatasetThenFallsBackToThePathAsWritten) {
  const TempDir tmp;
  DatasetInfo info;
  info.rover = kRoverFile;
  info.plan = "plans/p.yaml";
  Dataset d = Dataset::create(tmp / "ds", info, false);
  // What drive-rover writes: the copy inside, wherever the dataset is and whatever the cwd.
  EXPECT_EQ(d.rover_path(), tmp / "ds" / "rover.yaml");
  write_bytes(tmp / "ds" / "rover.yaml", "name: r\n");
  fs::rename(tmp / "ds", tmp / "moved");
  EXPECT_EQ(Dataset::open(tmp / "moved").rover_path(), tmp / "moved" / "rover.yaml");
  // A plan path not found in the dataset: as written (an older dataset, from the cwd).
  EXPECT_EQ(Dataset::open(tmp / "moved").plan_path(), fs::path("plans/p.yaml"));
  fs::create_directories(tmp / "moved" / "plans");
  write_bytes(tmp / "moved" / "plans" / "p.yaml", "steps: []\n");
  EXPECT_EQ(Dataset::open(tmp / "moved").plan_path(), tmp / "moved" / "plans" / "p.yaml");

  // Recorded before the copy: `rover: data/rovers/srr-sim.yaml`, relative to the repository root.
  info.rover = "data/rovers/srr-sim.yaml";
  write_dataset_info(info, tmp / "moved" / "dataset.yaml");
  EXPECT_EQ(Dataset::open(tmp / "moved").rover_path(), fs::path("data/rovers/srr-sim.yaml"));
  // Absolute: as it is; none: empty.
  info.rover = (tmp / "r.yaml").string();
  write_dataset_info(info, tmp / "moved" / "dataset.yaml");
  EXPECT_EQ(Dataset::open(tmp / "moved").rover_path(), tmp / "r.yaml");
  info.rover = "";
  write_dataset_info(info, tmp / "moved" / "dataset.yaml");
  EXPECT_TRUE(Dataset::open(tmp / "moved").rover_path().empty());
}

// ---------------------------------------------------------------------------------------------
// Dataset check

constexpr int kSteps = 4;

OdometryRow odometry_row(long long step) {
  // Times that do not print short, so the groundtruth comparison needs round-trip digits.
  return OdometryRow{step, 1.1 * static_cast<double>(step) + 0.1, 0.3 * static_cast<double>(step),
                     0.29 * static_cast<double>(step)};
}

std::vector<OdometryRow> odometry_rows(const std::vector<long long>& steps) {
  std::vector<OdometryRow> rows;
  for (const long long s : steps) rows.push_back(odometry_row(s));
  return rows;
}

std::vector<long long> all_steps() {
  std::vector<long long> steps;
  for (long long s = 0; s < kSteps; ++s) steps.push_back(s);
  return steps;
}

void write_frame(const fs::path& path, int value) {
  const cv::Mat image(4, 6, CV_8UC1, cv::Scalar(value));
  ASSERT_TRUE(cv::imwrite(path.string(), image));
}

// events.log as drive-rover writes it, with a step_done for each of `done` (in that order).
void write_events(const fs::path& dir, const std::vector<long long>& done) {
  fs::remove(dir / "events.log");
  EventLog log(dir / "events.log");
  std::int64_t t = 0;
  log.append(sim_time(t), std::nullopt, "run_start", {{"plan", "square.yaml"}});
  for (const long long s : done) {
    log.append(sim_time(t += 100), s, "step_start");
    log.append(sim_time(t += 100), s, "frame", {{"camera", "left"}});
    // The odometry row of the step, as drive-rover journals it (the check compares them).
    const OdometryRow row = odometry_row(s);
    log.append(sim_time(t += 100), s, "step_done",
               {{"time_s", format_double(row.time_s)},
                {"left_rad", format_double(row.left_rad)},
                {"right_rad", format_double(row.right_rad)}});
  }
  log.append(sim_time(t += 100), std::nullopt, "stop", {{"reason", "plan_done"}});
}

void write_groundtruth(const fs::path& dir, const std::vector<OdometryRow>& rows) {
  Trajectory truth;
  for (const OdometryRow& r : rows) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.1 * static_cast<double>(r.step), 0.0, 0.0);
    truth.push_back(r.time_s, T);
  }
  write_tum(truth, (dir / "groundtruth.tum").string());
}

// A small valid simulated dataset of kSteps steps, built by hand.
fs::path make_dataset(const TempDir& tmp, const std::string& source = "simulation") {
  const fs::path dir = tmp / "ds";
  fs::create_directories(dir / "frames");
  DatasetInfo info;
  info.source = source;
  info.rover = "rovers/rocky7.yaml";
  info.plan = "plans/square.yaml";
  info.plan_sha256 = sha256_hex("plan");
  write_dataset_info(info, dir / "dataset.yaml");
  write_bytes(dir / "rig.yaml", "# any content will do for the check\nleft: {}\n");
  const std::vector<OdometryRow> rows = odometry_rows(all_steps());
  write_odometry_csv(rows, (dir / "odometry.csv").string());
  for (const OdometryRow& r : rows) {
    write_frame(dir / "frames" / (step_stem(r.step) + "_left.png"), static_cast<int>(r.step));
    write_frame(dir / "frames" / (step_stem(r.step) + "_right.png"), static_cast<int>(r.step) + 100);
  }
  write_events(dir, all_steps());
  if (source == "simulation") write_groundtruth(dir, rows);
  return dir;
}

// maps/NNNNNN.pcd for each of `steps`, as stereo2range --dataset writes them (binary PCD).
void write_maps(const fs::path& dir, const std::vector<long long>& steps) {
  fs::create_directories(dir / "maps");
  RangeMap map;
  map.points = Eigen::Matrix3Xf::Random(3, 20);
  map.sigma.assign(20, 0.01f);
  for (const long long s : steps)
    write_range_map(map, (dir / "maps" / (step_stem(s) + ".pcd")).string());
}

std::string all_problems(const DatasetCheckReport& report) {
  std::string s;
  for (const DatasetProblem& p : report.problems) s += "  " + describe(p) + "\n";
  return s;
}

// The problem whose message contains `text`; a test failure (listing them all) when none does.
DatasetProblem expect_problem(const DatasetCheckReport& report, const std::string& text) {
  for (const DatasetProblem& p : report.problems) {
    if (p.message.find(text) != std::string::npos) return p;
  }
  ADD_FAILURE() << "no problem mentions \"" << text << "\"; the problems:\n" << all_problems(report);
  return DatasetProblem{};
}

TEST(DatasetCheck, AValidDatasetIsOk) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  const DatasetCheckReport report = check_dataset(dir);
  EXPECT_TRUE(report.ok()) << all_problems(report);
  EXPECT_EQ(report.steps, kSteps);
  EXPECT_EQ(report.frames, 2 * kSteps);
  // Derived files and the lock beside the dataset's own are fine.
  write_maps(dir, all_steps());
  write_bytes(dir / ".lock", "");
  write_bytes(dir / "registration.csv", "x");
  EXPECT_TRUE(check_dataset(dir).ok()) << all_problems(check_dataset(dir));
}

TEST(DatasetCheck, AHardwareDatasetNeedsNoGroundtruth) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp, "hardware");
  EXPECT_FALSE(fs::exists(dir / "groundtruth.tum"));
  const DatasetCheckReport report = check_dataset(dir);
  EXPECT_TRUE(report.ok()) << all_problems(report);
}

TEST(DatasetCheck, MissingRightFrame) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  fs::remove(dir / "frames" / "000002_right.png");
  const DatasetCheckReport report = check_dataset(dir);
  EXPECT_FALSE(report.ok());
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "missing frame");
  EXPECT_EQ(p.message, "missing frame: step 2 has no right image (frames/000002_right.png)");
  EXPECT_EQ(p.file, (dir / "frames" / "000002_right.png").string());
  EXPECT_EQ(report.frames, 2 * kSteps - 1);
}

TEST(DatasetCheck, ExtraFrame) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_frame(dir / "frames" / "000007_left.png", 7);
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "extra frame");
  EXPECT_THAT(p.message, HasSubstr("frames/000007_left.png is for step 7, which odometry.csv does not have"));
  EXPECT_EQ(p.file, (dir / "frames" / "000007_left.png").string());
}

TEST(DatasetCheck, AFrameThatIsNotAPng) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_bytes(dir / "frames" / "000001_left.png", "");
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  EXPECT_THAT(expect_problem(report, "000001_left.png").message, HasSubstr("is empty"));
}

TEST(DatasetCheck, LeftoverTemporaryFiles) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_bytes(dir / "frames" / "000003_left.png.tmp", "half an image");  // hardware.md's image write
  write_bytes(dir / ".odometry.csv.tmp4242-0.csv", "step");              // AtomicFile's temporary
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 2u) << all_problems(report);
  const DatasetProblem a = expect_problem(report, "frames/000003_left.png.tmp");
  EXPECT_THAT(a.message, HasSubstr("leftover temporary file"));
  EXPECT_EQ(a.file, (dir / "frames" / "000003_left.png.tmp").string());
  EXPECT_THAT(expect_problem(report, ".odometry.csv.tmp4242-0.csv").message, HasSubstr("leftover temporary"));
}

TEST(DatasetCheck, GapInSteps) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_odometry_csv(odometry_rows({0, 1, 3}), (dir / "odometry.csv").string());
  const DatasetCheckReport report = check_dataset(dir);
  const DatasetProblem p = expect_problem(report, "gap in odometry.csv");
  EXPECT_EQ(p.message, "gap in odometry.csv: step 1 is followed by step 3 (step 2 is missing)");
  EXPECT_EQ(p.file, (dir / "odometry.csv").string());
  EXPECT_EQ(p.line, 4);  // header, steps 0, 1, then 3
  // What the missing row leaves behind is reported too, each as itself.
  EXPECT_THAT(expect_problem(report, "extra frame").message, HasSubstr("step 2"));
  EXPECT_THAT(expect_problem(report, "step_done for step 2, which odometry.csv does not have").file,
              EndsWith("events.log"));
  EXPECT_EQ(report.steps, 3);
  // And a dataset that does not start at step 0.
  write_odometry_csv(odometry_rows({2, 3}), (dir / "odometry.csv").string());
  EXPECT_EQ(expect_problem(check_dataset(dir), "starts at step").message,
            "odometry.csv starts at step 2, not 0 (steps 0 to 1 are missing)");
}

TEST(DatasetCheck, NonMonotonicOrRepeatedStep) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_bytes(dir / "odometry.csv", "step,time_s,left_rad,right_rad\n0,0.1,0,0\n2,1.2,0.6,0.58\n1,2.3,0.3,0.29\n");
  DatasetCheckReport report = check_dataset(dir);
  DatasetProblem p = expect_problem(report, "step 1 is out of order or repeated");
  EXPECT_EQ(p.file, (dir / "odometry.csv").string());
  EXPECT_EQ(p.line, 4);
  EXPECT_EQ(report.steps, 0);  // unreadable: no step count, no cross-checks against it

  write_bytes(dir / "odometry.csv", "step,time_s,left_rad,right_rad\n0,0.1,0,0\n1,1.2,0.3,0.29\n1,1.2,0.3,0.29\n");
  report = check_dataset(dir);
  p = expect_problem(report, "step 1 is out of order or repeated");
  EXPECT_EQ(p.line, 4);
}

TEST(DatasetCheck, StepDoneMissing) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_events(dir, {0, 1, 3});
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "no step_done record for step 2");
  EXPECT_THAT(p.message, HasSubstr("events.log has 3 step_done records, odometry.csv has 4 steps"));
  EXPECT_EQ(p.file, (dir / "events.log").string());
}

TEST(DatasetCheck, StepDoneForAStepNotInOdometryOrOutOfOrder) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_events(dir, {0, 1, 2, 3, 4});
  DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  EXPECT_THAT(expect_problem(report, "step_done for step 4, which odometry.csv does not have").message,
              HasSubstr("events.log has 5 step_done records, odometry.csv has 4 steps"));

  write_events(dir, {0, 2, 1, 3});
  report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "step_done for step 1 comes after step_done for step 2");
  EXPECT_GT(p.line, 1);
}

TEST(DatasetCheck, GroundtruthWithOnePoseFewer) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_groundtruth(dir, odometry_rows({0, 1, 2}));
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "groundtruth.tum has 3 poses");
  EXPECT_EQ(p.message, "odometry.csv has 4 steps but groundtruth.tum has 3 poses");
  EXPECT_EQ(p.file, (dir / "groundtruth.tum").string());
}

TEST(DatasetCheck, GroundtruthStampedOtherwiseThanOdometry) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  std::vector<OdometryRow> rows = odometry_rows(all_steps());
  rows[2].time_s += 1e-9;
  rows[3].time_s += 1e-9;
  write_groundtruth(dir, rows);
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "groundtruth.tum pose 3 has timestamp");
  EXPECT_THAT(p.message, HasSubstr("but odometry.csv step 2 has time_s 2.3000000000000003"));
  EXPECT_THAT(p.message, HasSubstr("and 1 more"));
  EXPECT_EQ(p.line, 4);  // the '#' header, then poses 1, 2, 3
}

TEST(DatasetCheck, MissingGroundtruthOfASimulation) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  fs::remove(dir / "groundtruth.tum");
  EXPECT_THAT(expect_problem(check_dataset(dir), "missing: groundtruth.tum").file, EndsWith("groundtruth.tum"));
}

TEST(DatasetCheck, BadCrcInTheMiddleOfEventsLog) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  std::string text = read_file(dir / "events.log");
  const std::size_t third = line_offset(text, 3);
  text[third] = text[third] == '7' ? '6' : '7';  // seq 2 -> 7: same length, wrong CRC
  write_bytes(dir / "events.log", text);
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);  // the seq check skips the bad line
  const DatasetProblem p = expect_problem(report, "corrupt record in events.log: bad CRC");
  EXPECT_EQ(p.file, (dir / "events.log").string());
  EXPECT_EQ(p.line, 3);
}

TEST(DatasetCheck, TornLastRecordOfEventsLog) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  const std::string text = read_file(dir / "events.log");
  write_bytes(dir / "events.log", text.substr(0, text.size() - 3));
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "events.log ends in a torn record");
  EXPECT_THAT(p.message, HasSubstr("--resume"));
  EXPECT_EQ(p.line, 2 + 3 * kSteps);  // run_start, 3 records per step, stop
}

TEST(DatasetCheck, SeqGapInEventsLog) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  const std::string text = read_file(dir / "events.log");
  write_bytes(dir / "events.log", text.substr(0, line_offset(text, 2)) + text.substr(line_offset(text, 3)));
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "seq jumps from 0 to 2");
  EXPECT_EQ(p.line, 2);
}

TEST(DatasetCheck, DatasetYamlAndRigProblems) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  fs::remove(dir / "rig.yaml");
  DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  EXPECT_EQ(expect_problem(report, "rig file").file, (dir / "rig.yaml").string());

  write_bytes(dir / "dataset.yaml", "source: simulation\ncolour: red\n");
  report = check_dataset(dir);
  const DatasetProblem p = expect_problem(report, "unknown key 'colour'");
  EXPECT_EQ(p.file, (dir / "dataset.yaml").string());
  EXPECT_EQ(p.line, 2);
  EXPECT_EQ(report.steps, kSteps);  // the rest is still checked

  fs::remove(dir / "dataset.yaml");
  EXPECT_THAT(expect_problem(check_dataset(dir), "dataset.yaml").file, EndsWith("dataset.yaml"));
}

TEST(DatasetCheck, MissingFilesAreProblemsNotExceptions) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  fs::remove(dir / "odometry.csv");
  fs::remove(dir / "events.log");
  fs::remove_all(dir / "frames");
  DatasetCheckReport report;
  EXPECT_NO_THROW(report = check_dataset(dir));
  EXPECT_THAT(expect_problem(report, "missing: odometry.csv").file, EndsWith("odometry.csv"));
  EXPECT_THAT(expect_problem(report, "missing: events.log").file, EndsWith("events.log"));
  EXPECT_THAT(expect_problem(report, "missing: the frames/ directory").file, EndsWith("frames"));

  EXPECT_NO_THROW(report = check_dataset(tmp / "none"));
  EXPECT_EQ(report.problems.size(), 1u);
  EXPECT_THAT(expect_problem(report, "no such dataset directory").file, EndsWith("none"));
  EXPECT_EQ(describe(DatasetProblem{"a/b.csv", 3, "bad"}), "a/b.csv:3: bad");
  EXPECT_EQ(describe(DatasetProblem{"a/b.csv", 0, "bad"}), "a/b.csv: bad");
}

TEST(DatasetCheck, ATruncatedFrameWithAGoodSignature) {
  // Audit: a frame cut to 3000 bytes kept its PNG signature and passed; frames are decoded now.
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  const cv::Mat noise = [] {
    cv::Mat m(480, 640, CV_8UC1);
    cv::randu(m, 0, 255);
    return m;
  }();
  ASSERT_TRUE(cv::imwrite((dir / "frames" / "000001_left.png").string(), noise));
  const std::string bytes = read_file(dir / "frames" / "000001_left.png");
  write_bytes(dir / "frames" / "000001_left.png", bytes.substr(0, 3000));
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "cannot decode image");
  EXPECT_EQ(p.file, (dir / "frames" / "000001_left.png").string());
  EXPECT_THAT(p.message, HasSubstr("frames/000001_left.png"));
}

TEST(DatasetCheck, FrameSizesAgainstTheRigAndEachOther) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  // Without sizes in rig.yaml: every frame like the first, left like right.
  ASSERT_TRUE(cv::imwrite((dir / "frames" / "000002_right.png").string(),
                          cv::Mat(4, 5, CV_8UC1, cv::Scalar(1))));
  DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 2u) << all_problems(report);
  EXPECT_EQ(expect_problem(report, "but the left image of step 2").message,
            "frame frames/000002_right.png is 5x4 but the left image of step 2 is 6x4");
  EXPECT_THAT(expect_problem(report, "frames/000000_right.png is 6x4").message,
              HasSubstr("000002_right.png is 5x4"));
  // With them (as write_stereo_rig writes a rig): each camera against its own size.
  write_bytes(dir / "rig.yaml",
              "name: r\nleft: {model: pinhole, width: 6, height: 4}\n"
              "right: {model: pinhole, width: 6, height: 4}\n");
  report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 2u) << all_problems(report);
  EXPECT_EQ(expect_problem(report, "rig.yaml's right camera").message,
            "frame frames/000002_right.png is 5x4 but rig.yaml's right camera is 6x4");
  ASSERT_TRUE(cv::imwrite((dir / "frames" / "000002_right.png").string(),
                          cv::Mat(4, 6, CV_8UC1, cv::Scalar(1))));
  EXPECT_TRUE(check_dataset(dir).ok()) << all_problems(check_dataset(dir));
}

TEST(DatasetCheck, OdometryRowDiffersFromItsStepDoneRecord) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  std::vector<OdometryRow> rows = odometry_rows(all_steps());
  rows[1].left_rad += 0.4;  // an edited odometry.csv
  write_odometry_csv(rows, (dir / "odometry.csv").string());
  const DatasetCheckReport report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 1u) << all_problems(report);
  const DatasetProblem p = expect_problem(report, "odometry.csv step 1 has left_rad");
  EXPECT_THAT(p.message, HasSubstr("but its step_done record (events.log:"));
  EXPECT_EQ(p.file, (dir / "odometry.csv").string());
  EXPECT_EQ(p.line, 3);  // header, step 0, step 1
}

TEST(DatasetCheck, TheRoverCopyInsideMustBeTheRecordedOne) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  DatasetInfo info = read_dataset_info(dir / "dataset.yaml");
  info.rover = kRoverFile;
  info.rover_sha256 = sha256_hex("name: r\n");
  write_dataset_info(info, dir / "dataset.yaml");
  EXPECT_THAT(expect_problem(check_dataset(dir), "missing: the rover config").file,
              EndsWith("rover.yaml"));
  write_bytes(dir / "rover.yaml", "name: r\n");
  EXPECT_TRUE(check_dataset(dir).ok()) << all_problems(check_dataset(dir));
  write_bytes(dir / "rover.yaml", "name: s\n");
  EXPECT_THAT(expect_problem(check_dataset(dir), "is not the one recorded").message,
              HasSubstr("rover_sha256"));
}

TEST(DatasetCheck, RangeMapsAreReadAndForTheDatasetsSteps) {
  // Audit: maps/ was not read, so register --dataset met a torn or stray map only in the batch.
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  EXPECT_EQ(check_dataset(dir).maps, 0);  // no maps/ (no stereo2range yet) is fine
  write_maps(dir, all_steps());
  DatasetCheckReport report = check_dataset(dir);
  EXPECT_TRUE(report.ok()) << all_problems(report);
  EXPECT_EQ(report.maps, kSteps);
  // PLY content under the .pcd name (stereo2range --format ply) reads too; other files are not
  // maps.
  RangeMap one;
  one.points = Eigen::Matrix3Xf::Random(3, 5);
  write_range_map(one, (dir / "maps" / "000003.pcd").string(), CloudFormat::kPly);
  write_bytes(dir / "maps" / "README.txt", "notes");
  EXPECT_TRUE(check_dataset(dir).ok()) << all_problems(check_dataset(dir));

  const fs::path maps = dir / "maps";
  const std::string good = read_file(maps / "000001.pcd");
  write_bytes(maps / "000001.pcd", good.substr(0, good.size() - 7));  // a torn map
  write_bytes(maps / "000002.pcd", "");                               // an empty file
  write_bytes(maps / "000007.pcd", good);                             // a step with no row
  write_bytes(maps / "0000003.pcd", good);                            // step 3, misnamed
  write_bytes(maps / "left.ply", good);                               // no step's name
  write_bytes(maps / "000000.pcd",
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\nnan nan nan\n");
  report = check_dataset(dir);
  ASSERT_EQ(report.problems.size(), 6u) << all_problems(report);
  DatasetProblem p = expect_problem(report, "range map maps/000001.pcd: truncated PCD file");
  EXPECT_EQ(p.file, (maps / "000001.pcd").string());
  EXPECT_EQ(expect_problem(report, "range map maps/000002.pcd").file,
            (maps / "000002.pcd").string());
  p = expect_problem(report, "extra range map");
  EXPECT_EQ(p.message,
            "extra range map: maps/000007.pcd is for step 7, which odometry.csv does not have");
  EXPECT_EQ(p.file, (maps / "000007.pcd").string());
  EXPECT_THAT(
      expect_problem(report, "misnamed range map").message,
      HasSubstr("maps/0000003.pcd reads as step 3, whose map stereo2range names maps/000003.pcd"));
  EXPECT_EQ(expect_problem(report, "stray file in maps/").file, (maps / "left.ply").string());
  EXPECT_EQ(expect_problem(report, "has no finite point").file, (maps / "000000.pcd").string());
  EXPECT_EQ(report.maps, kSteps + 1);  // 000000-000003 and 000007

  // A map that is not even a file, and maps/ that is no directory.
  fs::remove_all(maps);
  write_maps(dir, {0});
  fs::create_directory(maps / "000001.pcd");
  EXPECT_EQ(expect_problem(check_dataset(dir), "range map maps/000001.pcd").file,
            (maps / "000001.pcd").string());
  fs::remove_all(maps);
  write_bytes(maps, "x");
  EXPECT_EQ(expect_problem(check_dataset(dir), "maps is not a directory").file, maps.string());
}

TEST(DatasetCheck, RangeMapsWithoutReadableOdometryAreCheckedAgainstTheFrames) {
  const TempDir tmp;
  const fs::path dir = make_dataset(tmp);
  write_maps(dir, {0, 1, 9});
  fs::remove(dir / "odometry.csv");
  const DatasetCheckReport report = check_dataset(dir);
  EXPECT_EQ(expect_problem(report, "extra range map").message,
            "extra range map: maps/000009.pcd is for step 9, which frames/ does not have");
  EXPECT_EQ(report.maps, 3);
}

}  // namespace
}  // namespace roverkit::io
