// libFuzzer target: the dataset journal (events.log) and plan readers. Bad input must end in a
// roverkit::Error; anything else escaping or a sanitizer report is a bug. Every record the
// journal parser accepts must be re-formatted to the same line (its CRC included).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "roverkit/io/event_log.hpp"
#include "roverkit/io/plan.hpp"

namespace {
namespace io = roverkit::io;
using roverkit::fuzz::guarded;
[[noreturn]] void bug(const std::string& what) { roverkit::fuzz::bug("fuzz_journal", what); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  guarded([&] {
    const io::EventLogContents log = io::parse_event_log(text, "<fuzz>");
    for (const io::EventRecord& r : log.records) {
      const std::string line = io::format_event_record(r.seq, r.time, r.step, r.event, r.fields);
      const std::optional<io::EventRecord> again = io::parse_event_record(line.substr(0, line.size() - 1));
      if (!again || again->crc != r.crc) bug("a parsed record does not re-format to itself");
    }
  });
  guarded([&] {
    const io::Plan plan = io::parse_plan(text, "<fuzz>");
    if (plan.steps.empty()) bug("a plan without steps was accepted");
  });
  return 0;
}
