// libFuzzer target: the CSV readers (CsvTable and its cell accessors, odometry.csv,
// registration.csv, the planar covariance sidecar). Bad input must end in a roverkit::Error;
// anything else escaping (std::exception, InternalError) or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_common.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/csv.hpp"
#include "roverkit/io/odometry_csv.hpp"
#include "roverkit/io/registration_csv.hpp"
#include "roverkit/io/trajectory_io.hpp"

namespace {

namespace io = roverkit::io;

using roverkit::fuzz::guarded;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string name = "<fuzz>";

  // A small generic table ("a,b,c" header), every accessor on every cell.
  guarded([&] {
    std::istringstream in(text);
    const io::CsvTable t = io::CsvTable::read(in, name, {"a", "b", "c"});
    for (std::size_t r = 0; r < t.rows(); ++r) {
      (void)t.line(r);
      for (std::size_t c = 0; c < t.columns().size(); ++c) {
        (void)t.cell(r, c);
        guarded([&] { (void)t.number(r, c); });
        guarded([&] { (void)t.optional_number(r, c); });
        guarded([&] { (void)t.integer(r, c); });
        guarded([&] { (void)t.boolean(r, c); });
      }
    }
  });
  guarded([&] {
    std::istringstream in(text);
    (void)io::read_odometry_csv(in, name);
  });
  guarded([&] {
    std::istringstream in(text);
    (void)io::read_registration_csv(in, name);
  });
  guarded([&] {
    std::istringstream in(text);
    (void)io::read_planar_covariance(in, name);
  });
  return 0;
}
