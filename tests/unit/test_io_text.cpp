// Unit tests of the text layers every format shares: strict number parsing and round-trip
// formatting (io/text_format), CSV with a checked header (io/csv), YAML with file:line errors
// (io/yaml).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <locale>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/io/csv.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"
#include "temp_dir.hpp"

namespace roverkit::io {
namespace {

using roverkit::testing::expect_error;
using roverkit::testing::expect_input_error;
using roverkit::testing::FileSizeLimit;

using roverkit::testing::TempDir;
using ::testing::HasSubstr;

// A locale that writes 1.234.567,5 — to show the formats do not follow the global locale.
struct GermanPunct : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

class GlobalLocaleGuard {
 public:
  GlobalLocaleGuard()
      : saved_(std::locale::global(std::locale(std::locale::classic(), new GermanPunct))) {}
  ~GlobalLocaleGuard() { std::locale::global(saved_); }

 private:
  std::locale saved_;
};

// ---------------------------------------------------------------------------------------------
// parse_double / parse_int

TEST(ParseDouble, AcceptsPlainNumbers) {
  EXPECT_EQ(parse_double("+1", "v", "f", 1), 1.0);
  EXPECT_EQ(parse_double("1e-3", "v", "f", 1), 1e-3);
  EXPECT_EQ(parse_double(" 2 ", "v", "f", 1), 2.0);
  EXPECT_EQ(parse_double("\t-3.25\r", "v", "f", 1), -3.25);
  EXPECT_EQ(parse_double("0", "v", "f", 1), 0.0);
  EXPECT_EQ(parse_double("1E5", "v", "f", 1), 1e5);
  EXPECT_EQ(parse_double(".5", "v", "f", 1), 0.5);
  EXPECT_EQ(parse_double("2.", "v", "f", 1), 2.0);
  EXPECT_EQ(parse_double("1.7976931348623157e308", "v", "f", 1), std::numeric_limits<double>::max());
  EXPECT_EQ(parse_double("4.9406564584124654e-324", "v", "f", 1),
            std::numeric_limits<double>::denorm_min());
  const double negzero = parse_double("-0", "v", "f", 1);
  EXPECT_EQ(negzero, 0.0);
  EXPECT_TRUE(std::signbit(negzero));
}

TEST(ParseDouble, RejectsGarbage) {
  for (const char* bad : {"", "   ", "abc", "1.0x", "x1", "1 2", "1,5", "0x10", "--1", "+-1", "-+1",
                          "+", "-", "e5", "1e", "1e+", "1..2", "one"}) {
    const InputError e = expect_input_error([&] { parse_double(bad, "column 'dx'", "reg.csv", 7); });
    EXPECT_EQ(e.file(), "reg.csv") << "token '" << bad << "'";
    EXPECT_EQ(e.line(), 7) << "token '" << bad << "'";
    EXPECT_THAT(e.message(), HasSubstr("column 'dx'")) << "token '" << bad << "'";
  }
}

TEST(ParseDouble, RejectsNonFiniteUnlessAllowed) {
  for (const char* bad : {"nan", "NaN", "-nan", "inf", "-inf", "+inf", "infinity", "INF"}) {
    const InputError e = expect_input_error([&] { parse_double(bad, "tx", "t.tum", 4); });
    EXPECT_EQ(e.line(), 4) << bad;
    EXPECT_EQ(e.file(), "t.tum") << bad;
    EXPECT_THAT(e.message(), HasSubstr("not finite")) << bad;
  }
  EXPECT_TRUE(std::isnan(parse_double("nan", "v", "f", 1, true)));
  EXPECT_EQ(parse_double("inf", "v", "f", 1, true), std::numeric_limits<double>::infinity());
  EXPECT_EQ(parse_double("-inf", "v", "f", 1, true), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(parse_double("+inf", "v", "f", 1, true), std::numeric_limits<double>::infinity());
}

TEST(ParseDouble, OutOfRange) {
  for (const char* big : {"1e400", "-1e400", "1e-400"}) {
    const InputError e = expect_input_error([&] { parse_double(big, "v", "f.txt", 2); });
    EXPECT_THAT(e.message(), HasSubstr("out of range")) << big;
    EXPECT_EQ(e.line(), 2);
  }
}

TEST(ParseDouble, MessageQuotesTheTokenSafely) {
  const InputError e = expect_input_error([] { parse_double("1.0x", "tz", "a.tum", 3); });
  EXPECT_EQ(e.describe(), "tz: '1.0x' is not a number, in a.tum:3");
  // Long tokens are cut, control characters replaced: one readable error line.
  const std::string long_token = std::string(100, '7') + "x";
  const InputError l = expect_input_error([&] { parse_double(long_token, "v", "f", 1); });
  EXPECT_THAT(l.message(), HasSubstr(std::string(40, '7') + "..."));
  EXPECT_LT(l.message().size(), 80u);
  const InputError c = expect_input_error([] { parse_double(std::string("1\x01\x7f" "2", 4), "v", "f", 1); });
  EXPECT_THAT(c.message(), HasSubstr("'1??2'"));
  EXPECT_EQ(c.message().find('\x01'), std::string::npos);
  const InputError empty = expect_input_error([] { parse_double("", "'gain'", "cfg.yaml", 9); });
  EXPECT_EQ(empty.describe(), "'gain': empty value, in cfg.yaml:9");
}

TEST(ParseDouble, IgnoresTheGlobalLocale) {
  const GlobalLocaleGuard guard;
  EXPECT_EQ(parse_double("2.5", "v", "f", 1), 2.5);
  EXPECT_THROW(parse_double("2,5", "v", "f", 1), InputError);
}

TEST(ParseInt, AcceptsAndRejects) {
  EXPECT_EQ(parse_int("42", "step", "f", 1), 42);
  EXPECT_EQ(parse_int("+7", "step", "f", 1), 7);
  EXPECT_EQ(parse_int(" -3 ", "step", "f", 1), -3);
  EXPECT_EQ(parse_int("9223372036854775807", "step", "f", 1), INT64_MAX);
  EXPECT_EQ(parse_int("-9223372036854775808", "step", "f", 1), INT64_MIN);
  for (const char* bad : {"", "1.5", "1e3", "abc", "12a", "99999999999999999999", "+-1", "--1", "+",
                          "0x1F", "1 2"}) {
    const InputError e = expect_input_error([&] { parse_int(bad, "column 'step'", "odo.csv", 5); });
    EXPECT_EQ(e.file(), "odo.csv") << "'" << bad << "'";
    EXPECT_EQ(e.line(), 5) << "'" << bad << "'";
    EXPECT_THAT(e.message(), HasSubstr("column 'step'")) << "'" << bad << "'";
  }
}

// ---------------------------------------------------------------------------------------------
// format_double

TEST(FormatDouble, ShortestRoundTripText) {
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(1.0), "1");
  EXPECT_EQ(format_double(-2.5), "-2.5");
  EXPECT_EQ(format_double(0.0), "0");
  EXPECT_EQ(format_double(-0.0), "-0");
  EXPECT_EQ(format_double(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(parse_double(format_double(1e20), "v", "f", 1), 1e20);
  EXPECT_EQ(parse_double(format_double(1e-5), "v", "f", 1), 1e-5);
  EXPECT_EQ(format_double(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(format_double(std::numeric_limits<double>::quiet_NaN()), "nan");
}

TEST(FormatDouble, RoundTripsRandomDoublesExactly) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  std::uniform_int_distribution<int> e10(-300, 300);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    double v = 0.0;
    switch (i % 3) {
      case 0: {  // any bit pattern: subnormals, huge and tiny exponents
        const std::uint64_t bits = rng();
        std::memcpy(&v, &bits, sizeof v);
        break;
      }
      case 1: v = u(rng); break;
      default: v = u(rng) * std::pow(10.0, e10(rng)); break;
    }
    if (!std::isfinite(v)) continue;
    const std::string s = format_double(v);
    const double back = parse_double(s, "v", "f", 1);
    std::uint64_t a = 0, b = 0;
    std::memcpy(&a, &v, sizeof v);
    std::memcpy(&b, &back, sizeof back);
    ASSERT_EQ(a, b) << "value " << v << " written as '" << s << "'";
    ASSERT_LE(s.size(), 24u) << s;
    ++checked;
  }
  EXPECT_GT(checked, 19000);
}

TEST(FormatDouble, IgnoresTheGlobalLocale) {
  const GlobalLocaleGuard guard;
  EXPECT_EQ(format_double(1234567.5), "1234567.5");
  EXPECT_EQ(format_double(-0.25), "-0.25");
}

// ---------------------------------------------------------------------------------------------
// split_whitespace / trim

TEST(SplitWhitespace, SpacesTabsAndCarriageReturns) {
  std::vector<std::string_view> tok = {"stale"};
  split_whitespace("  1.0\t2  \t 3e4\r", tok);
  EXPECT_EQ(tok, (std::vector<std::string_view>{"1.0", "2", "3e4"}));
  split_whitespace("", tok);
  EXPECT_TRUE(tok.empty());
  split_whitespace(" \t \r", tok);
  EXPECT_TRUE(tok.empty());
  split_whitespace("one", tok);
  EXPECT_EQ(tok, (std::vector<std::string_view>{"one"}));
}

TEST(Trim, BothEnds) {
  EXPECT_EQ(trim("  a b \t\r\n"), "a b");
  EXPECT_EQ(trim(""), "");
  EXPECT_EQ(trim(" \t\r\n"), "");
  EXPECT_EQ(trim("x"), "x");
}

// ---------------------------------------------------------------------------------------------
// CSV

const std::vector<std::string> kOdoColumns = {"step", "time_s", "left_rad", "right_rad"};

TEST(Csv, ReadsAGoodTable) {
  std::istringstream in(
      "# wheel odometry\n"
      "step,time_s,left_rad,right_rad\n"
      "0,0,0,0\n"
      "\n"
      "# a comment between rows\n"
      "1, 0.5 ,1.25,-1e-3\r\n"
      "   \n"
      "2,1.0,2.5,true\n");
  const CsvTable t = CsvTable::read(in, "odometry.csv", kOdoColumns);
  EXPECT_EQ(t.file(), "odometry.csv");
  EXPECT_EQ(t.columns(), kOdoColumns);
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.line(0), 3);
  EXPECT_EQ(t.line(1), 6);
  EXPECT_EQ(t.line(2), 8);
  EXPECT_EQ(t.cell(1, 1), "0.5");  // cells are trimmed
  EXPECT_EQ(t.integer(1, 0), 1);
  EXPECT_EQ(t.number(1, 1), 0.5);
  EXPECT_EQ(t.number(1, 2), 1.25);
  EXPECT_EQ(t.number(1, 3), -1e-3);  // the CR of a CRLF line is not part of the cell
  EXPECT_EQ(t.optional_number(0, 2), std::optional<double>(0.0));
  EXPECT_TRUE(t.boolean(2, 3));
  EXPECT_FALSE(t.boolean(0, 3));
}

TEST(Csv, EmptyCellsAndOptionalNumbers) {
  std::istringstream in("a,b,c\n1,,\n");
  const CsvTable t = CsvTable::read(in, "x.csv", {"a", "b", "c"});
  ASSERT_EQ(t.rows(), 1u);
  EXPECT_EQ(t.cell(0, 1), "");
  EXPECT_FALSE(t.optional_number(0, 1).has_value());
  EXPECT_FALSE(t.optional_number(0, 2).has_value());
  const InputError e = expect_input_error([&] { t.number(0, 1); });
  EXPECT_THAT(e.message(), HasSubstr("column 'b'"));
  EXPECT_EQ(e.line(), 2);
}

TEST(Csv, WrongHeaderIsLineOne) {
  std::istringstream in("step,time,left_rad,right_rad\n0,0,0,0\n");
  const InputError e = expect_input_error([&] { CsvTable::read(in, "odometry.csv", kOdoColumns); });
  EXPECT_EQ(e.file(), "odometry.csv");
  EXPECT_EQ(e.line(), 1);
  EXPECT_THAT(e.message(), HasSubstr("step,time_s,left_rad,right_rad"));
}

TEST(Csv, HeaderAfterCommentsHasItsOwnLine) {
  std::istringstream in("# made by hand\n\nstep,time_s,left_rad\n");
  const InputError e = expect_input_error([&] { CsvTable::read(in, "o.csv", kOdoColumns); });
  EXPECT_EQ(e.line(), 3);
  // Columns in another order are a wrong header too.
  std::istringstream swapped("time_s,step,left_rad,right_rad\n");
  EXPECT_EQ(expect_input_error([&] { CsvTable::read(swapped, "o.csv", kOdoColumns); }).line(), 1);
  // Data where the header should be.
  std::istringstream data_only("0,0,0,0\n1,1,1,1\n");
  EXPECT_EQ(expect_input_error([&] { CsvTable::read(data_only, "o.csv", kOdoColumns); }).line(), 1);
}

TEST(Csv, WrongCellCountNamesTheLine) {
  std::istringstream in("step,time_s,left_rad,right_rad\n0,0,0,0\n1,0.5,1\n2,1,1,1\n");
  const InputError e = expect_input_error([&] { CsvTable::read(in, "o.csv", kOdoColumns); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_THAT(e.message(), HasSubstr("expected 4 cells, got 3"));
  std::istringstream extra("step,time_s,left_rad,right_rad\n0,0,0,0,\n");
  const InputError x = expect_input_error([&] { CsvTable::read(extra, "o.csv", kOdoColumns); });
  EXPECT_EQ(x.line(), 2);
  EXPECT_THAT(x.message(), HasSubstr("got 5"));
}

TEST(Csv, NaNCellNamesTheColumnAndLine) {
  std::istringstream in("step,time_s,left_rad,right_rad\n0,0,0,0\n1,nan,0,0\n");
  const CsvTable t = CsvTable::read(in, "odometry.csv", kOdoColumns);
  EXPECT_NO_THROW(t.number(0, 1));
  const InputError e = expect_input_error([&] { t.number(1, 1); });
  EXPECT_THAT(e.message(), HasSubstr("column 'time_s'"));
  EXPECT_EQ(e.file(), "odometry.csv");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.describe(), "column 'time_s': 'nan' is not finite, in odometry.csv:3");
}

TEST(Csv, BadIntegerAndBoolean) {
  std::istringstream in("n,flag\n1.5,maybe\n");
  const CsvTable t = CsvTable::read(in, "t.csv", {"n", "flag"});
  const InputError i = expect_input_error([&] { t.integer(0, 0); });
  EXPECT_THAT(i.message(), HasSubstr("column 'n'"));
  EXPECT_EQ(i.line(), 2);
  const InputError b = expect_input_error([&] { t.boolean(0, 1); });
  EXPECT_THAT(b.message(), HasSubstr("column 'flag'"));
  EXPECT_EQ(b.line(), 2);
}

TEST(Csv, EmptyFileAndCommentsOnly) {
  std::istringstream empty("");
  const InputError e = expect_input_error([&] { CsvTable::read(empty, "empty.csv", kOdoColumns); });
  EXPECT_EQ(e.file(), "empty.csv");
  EXPECT_THAT(e.message(), HasSubstr("empty"));
  std::istringstream comments("# nothing\n\n# here\n");
  EXPECT_THROW(CsvTable::read(comments, "c.csv", kOdoColumns), InputError);
  // A header and no rows is a valid, empty table.
  std::istringstream header_only("step,time_s,left_rad,right_rad\n");
  EXPECT_EQ(CsvTable::read(header_only, "h.csv", kOdoColumns).rows(), 0u);
}

TEST(Csv, QuotedCellsAreRejected) {
  std::istringstream in("a,b\n\"1\",2\n");
  const InputError e = expect_input_error([&] { CsvTable::read(in, "q.csv", {"a", "b"}); });
  EXPECT_EQ(e.line(), 2);
}

TEST(Csv, ReadFromPathAndMissingFile) {
  const TempDir dir;
  const auto p = dir.write("o.csv", "step,time_s,left_rad,right_rad\n0,0,0,0\n");
  const CsvTable t = CsvTable::read(p.string(), kOdoColumns);
  EXPECT_EQ(t.rows(), 1u);
  EXPECT_EQ(t.file(), p.string());
  const InputError e =
      expect_input_error([&] { CsvTable::read((dir / "nosuch.csv").string(), kOdoColumns); });
  EXPECT_THAT(e.file(), HasSubstr("nosuch.csv"));
  EXPECT_THAT(e.message(), HasSubstr("no such file"));
  EXPECT_THROW(CsvTable::read(dir.path().string(), kOdoColumns), InputError);  // a directory
}

TEST(Csv, WriteHeader) {
  std::ostringstream out;
  write_csv_header(out, kOdoColumns);
  EXPECT_EQ(out.str(), "step,time_s,left_rad,right_rad\n");
  std::istringstream in(out.str());
  EXPECT_EQ(CsvTable::read(in, "x", kOdoColumns).rows(), 0u);
}

// ---------------------------------------------------------------------------------------------
// YAML

TEST(Yaml, SyntaxErrorHasTheLine) {
  const InputError e = expect_input_error([] { load_yaml_string("a: 1\n  b: 2\n", "bad.yaml"); });
  EXPECT_EQ(e.file(), "bad.yaml");
  EXPECT_EQ(e.line(), 2);
  EXPECT_THAT(e.message(), HasSubstr("invalid YAML"));
  const InputError f =
      expect_input_error([] { load_yaml_string("a: 1\nb: [1, 2\nc: 3\n", "flow.yaml"); });
  EXPECT_EQ(f.file(), "flow.yaml");
  EXPECT_GE(f.line(), 2);
  EXPECT_LE(f.line(), 3);
}

TEST(Yaml, OneDocumentOnly) {
  // A second document after `---` was silently ignored (audit, 18 Dec 2026).
  const InputError e =
      expect_input_error([] { load_yaml_string("a: 1\n---\nname: x\n", "two.yaml"); });
  EXPECT_EQ(e.file(), "two.yaml");
  EXPECT_EQ(e.line(), 2);
  EXPECT_THAT(e.message(), HasSubstr("more than one YAML document"));
  EXPECT_EQ(expect_input_error([] { load_yaml_string("---\na: 1\n---\n", "y"); }).line(), 3);
  // One document may open with a marker (after comments and directives); `---` inside an
  // indented block scalar is text; a lone end marker is fine.
  EXPECT_EQ(load_yaml_string("# c\n%YAML 1.2\n---\na: 1\n", "y")["a"].as<int>(), 1);
  EXPECT_EQ(load_yaml_string("a: |\n  x\n  ---\nb: 2\n", "y")["b"].as<int>(), 2);
  EXPECT_EQ(load_yaml_string("a: 1\n...\n", "y")["a"].as<int>(), 1);
  // A hostile stream of markers is refused at once (YAML::LoadAll built every document).
  std::string many;
  for (int i = 0; i < 100000; ++i) many += "--- [\n";
  EXPECT_THROW(load_yaml_string(many, "y"), InputError);
}

TEST(Yaml, FileMissingOrEmpty) {
  const TempDir dir;
  const InputError m = expect_input_error([&] { load_yaml_file((dir / "none.yaml").string()); });
  EXPECT_THAT(m.file(), HasSubstr("none.yaml"));
  const auto empty = dir.write("empty.yaml", "");
  const InputError e = expect_input_error([&] { load_yaml_file(empty.string()); });
  EXPECT_THAT(e.message(), HasSubstr("empty"));
  EXPECT_EQ(e.file(), empty.string());
  const auto comment = dir.write("comment.yaml", "# nothing\n");
  EXPECT_THROW(load_yaml_file(comment.string()), InputError);
  const auto good = dir.write("good.yaml", "x: 1\n");
  EXPECT_EQ(load_yaml_file(good.string())["x"].as<int>(), 1);
}

YamlMap map_of(const std::string& text, const std::string& name = "cfg.yaml") {
  return YamlMap(load_yaml_string(text, name), name);
}

TEST(Yaml, ReadsTypedValues) {
  YamlMap m = map_of(
      "gain: 2.5\n"
      "count: -3\n"
      "flag: true\n"
      "off: no\n"
      "name: rover_a\n"
      "list: [1, 2.5, -3e-2]\n");
  EXPECT_TRUE(m.has("gain"));
  EXPECT_FALSE(m.has("nope"));
  EXPECT_EQ(m.get_double("gain"), 2.5);
  EXPECT_EQ(m.get_int("count"), -3);
  EXPECT_TRUE(m.get_bool("flag"));
  EXPECT_FALSE(m.get_bool("off"));
  EXPECT_EQ(m.get_string("name"), "rover_a");
  EXPECT_EQ(m.get_doubles("list"), (std::vector<double>{1, 2.5, -3e-2}));
  EXPECT_EQ(m.get_doubles("list", 3).size(), 3u);
  EXPECT_EQ(m.keys(), (std::vector<std::string>{"gain", "count", "flag", "off", "name", "list"}));
  EXPECT_NO_THROW(m.finish());
  EXPECT_EQ(m.line(), 1);
  EXPECT_EQ(m.file(), "cfg.yaml");
}

TEST(Yaml, FallbacksAndNulls) {
  YamlMap m = map_of("a: ~\nb:\nc: 4\n");
  EXPECT_FALSE(m.has("a"));
  EXPECT_FALSE(m.has("b"));
  EXPECT_EQ(m.get_double("a", 1.5), 1.5);
  EXPECT_EQ(m.get_int("b", 7), 7);
  EXPECT_EQ(m.get_int("c", 7), 4);
  EXPECT_EQ(m.get_string("absent", "dflt"), "dflt");
  EXPECT_TRUE(m.get_bool("absent2", true));
  EXPECT_NO_THROW(m.finish());  // null keys that were asked for are known
}

TEST(Yaml, UnknownKeyHasItsLine) {
  YamlMap m = map_of("alpha: 1\nbeta: 2\n\n# comment\nmax_iteratons: 50\n");
  m.get_double("alpha");
  m.get_double("beta");
  const InputError e = expect_input_error([&] { m.finish(); });
  EXPECT_EQ(e.describe(), "unknown key 'max_iteratons', in cfg.yaml:5");
}

TEST(Yaml, UnknownKeyInNestedMapHasDottedName) {
  YamlMap m = map_of("devices:\n  drive:\n    port: /dev/ttyUSB0\n    baud: 9600\n");
  YamlMap devices = m.get_map("devices");
  YamlMap drive = devices.get_map("drive");
  EXPECT_EQ(drive.get_string("port"), "/dev/ttyUSB0");
  const InputError e = expect_input_error([&] { drive.finish(); });
  EXPECT_THAT(e.message(), HasSubstr("'devices.drive.baud'"));
  EXPECT_EQ(e.line(), 4);
  // Missing keys in a nested map are named the same way.
  const InputError miss = expect_input_error([&] { drive.get_double("timeout_s"); });
  EXPECT_THAT(miss.message(), HasSubstr("missing key 'devices.drive.timeout_s'"));
  EXPECT_EQ(miss.line(), 3);  // where the mapping starts
}

TEST(Yaml, MissingKey) {
  YamlMap m = map_of("a: 1\nb: 2\n");
  const InputError e = expect_input_error([&] { m.get_double("c"); });
  EXPECT_EQ(e.describe(), "missing key 'c', in cfg.yaml:1");
  EXPECT_THROW(m.get_string("a_null_key"), InputError);
  YamlMap n = map_of("a: ~\n");
  EXPECT_THROW(n.get_double("a"), InputError);  // null is missing for a required key
}

TEST(Yaml, WrongTypesHaveTheValueLine) {
  YamlMap m = map_of(
      "d: abc\n"        // 1
      "i: 1.5\n"        // 2
      "b: maybe\n"      // 3
      "s: [1, 2]\n"     // 4
      "l: 5\n"          // 5
      "n: [1, x, 3]\n"  // 6
      "m: 3\n"          // 7
      "big: 3000000000\n"  // 8
      "seq: [1, 2]\n");    // 9
  const auto line_of = [&](auto&& f) { return expect_input_error(f).line(); };
  EXPECT_EQ(line_of([&] { m.get_double("d"); }), 1);
  EXPECT_EQ(line_of([&] { m.get_int("i"); }), 2);
  EXPECT_EQ(line_of([&] { m.get_bool("b"); }), 3);
  EXPECT_EQ(line_of([&] { m.get_string("s"); }), 4);
  EXPECT_EQ(line_of([&] { m.get_doubles("l"); }), 5);
  EXPECT_EQ(line_of([&] { m.get_doubles("n"); }), 6);
  EXPECT_EQ(line_of([&] { m.get_map("m"); }), 7);
  EXPECT_EQ(line_of([&] { m.get_int("big"); }), 8);
  EXPECT_EQ(line_of([&] { m.get_doubles("seq", 3); }), 9);
  EXPECT_EQ(line_of([&] { m.get_double("seq"); }), 9);
  const InputError d = expect_input_error([&] { m.get_double("d"); });
  EXPECT_THAT(d.message(), HasSubstr("'d'"));
  EXPECT_THAT(expect_input_error([&] { m.get_doubles("n"); }).message(), HasSubstr("'n'[1]"));
  EXPECT_THAT(expect_input_error([&] { m.get_doubles("seq", 3); }).message(),
              HasSubstr("expected 3 numbers, got 2"));
}

TEST(Yaml, NonFiniteNumbersAreRejected) {
  YamlMap m = map_of("a: .nan\nb: .inf\nc: -.inf\nd: nan\ne: [1, .NaN]\nf: inf\n");
  for (const char* key : {"a", "b", "c", "d", "f"}) {
    const InputError e = expect_input_error([&] { m.get_double(key); });
    EXPECT_THAT(e.message(), HasSubstr(std::string("'") + key + "'")) << key;
    EXPECT_EQ(e.file(), "cfg.yaml");
    EXPECT_GT(e.line(), 0) << key;
  }
  EXPECT_EQ(expect_input_error([&] { m.get_doubles("e"); }).line(), 5);
  EXPECT_EQ(expect_input_error([&] { m.get_double("c"); }).line(), 3);
}

TEST(Yaml, DuplicateKeysAreRejected) {
  const InputError e = expect_input_error([] { map_of("a: 1\nb: 2\na: 3\n"); });
  EXPECT_THAT(e.message(), HasSubstr("'a'"));
  EXPECT_EQ(e.line(), 3);
}

TEST(Yaml, GetMatrixIsRowMajor) {
  YamlMap m = map_of("K: [1, 2, 3,\n    4, 5, 6]\n");
  const Eigen::MatrixXd K = m.get_matrix("K", 2, 3);
  ASSERT_EQ(K.rows(), 2);
  ASSERT_EQ(K.cols(), 3);
  EXPECT_EQ(K(0, 0), 1);
  EXPECT_EQ(K(0, 2), 3);
  EXPECT_EQ(K(1, 0), 4);
  EXPECT_EQ(K(1, 2), 6);
  const InputError e = expect_input_error([&] { m.get_matrix("K", 3, 3); });
  EXPECT_THAT(e.message(), HasSubstr("expected 9 numbers, got 6"));
  EXPECT_EQ(e.line(), 1);
}

TEST(Yaml, DocumentMustBeAMapping) {
  const InputError e = expect_input_error([] { map_of("- 1\n- 2\n", "list.yaml"); });
  EXPECT_EQ(e.file(), "list.yaml");
  EXPECT_THAT(e.message(), HasSubstr("mapping"));
  EXPECT_THROW(map_of("just a scalar\n"), InputError);
}

TEST(Yaml, GetNodeMarksKeyRead) {
  YamlMap m = map_of("extra: {a: 1}\nx: 1\n");
  EXPECT_TRUE(m.get_node("extra").IsMap());
  EXPECT_FALSE(m.get_node("absent").IsDefined());
  m.get_int("x");
  EXPECT_NO_THROW(m.finish());
}

TEST(Yaml, NumbersFromScalarsAndNodeLines) {
  const YAML::Node n = load_yaml_string("a: 1\nb:\n  c: 2.5\n", "n.yaml");
  EXPECT_EQ(yaml_line(n["a"]), 1);
  EXPECT_EQ(yaml_line(n["b"]["c"]), 3);
  EXPECT_EQ(yaml_line(n["zzz"]), 0);
  EXPECT_EQ(yaml_to_double(n["b"]["c"], "c", "n.yaml"), 2.5);
  const InputError e = expect_input_error([&] { yaml_to_double(n["b"], "b", "n.yaml"); });
  EXPECT_EQ(e.line(), 3);  // a mapping is not a number
}

TEST(Yaml, EmitterRoundTripsDoubles) {
  YAML::Emitter e;
  configure_emitter(e);
  const double third = 1.0 / 3.0, tenth = 0.1, tiny = 1.2345678901234567e-300;
  e << YAML::BeginMap << YAML::Key << "third" << YAML::Value << third << YAML::Key << "tenth"
    << YAML::Value << tenth << YAML::Key << "tiny" << YAML::Value << tiny << YAML::EndMap;
  YamlMap m = map_of(e.c_str());
  EXPECT_EQ(m.get_double("third"), third);
  EXPECT_EQ(m.get_double("tenth"), tenth);
  EXPECT_EQ(m.get_double("tiny"), tiny);
}

}  // namespace
}  // namespace roverkit::io
