// Unit tests of atomic outputs onto special targets (FIFOs, devices through symlinks) and of the
// early output-path check (io/atomic_file). Devices are only reached through a symlink inside a
// temporary directory, never named as an output, so a regression cannot replace /dev/null.

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "expect_error.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "temp_dir.hpp"

namespace roverkit::io {
namespace {

namespace fs = std::filesystem;
using roverkit::testing::expect_error;
using roverkit::testing::read_file;
using roverkit::testing::TempDir;
using ::testing::HasSubstr;

// Both ends of a FIFO held open (O_RDWR, which Linux allows), so that a writer's open does not
// block and the test needs no thread: a regression that replaces the FIFO leaves this end with
// nothing to read, and the test fails instead of hanging.
class FifoEnd {
 public:
  explicit FifoEnd(const fs::path& path) : fd_(::open(path.c_str(), O_RDWR | O_NONBLOCK)) {
    EXPECT_GE(fd_, 0) << path;
  }
  ~FifoEnd() {
    if (fd_ >= 0) ::close(fd_);
  }
  FifoEnd(const FifoEnd&) = delete;
  FifoEnd& operator=(const FifoEnd&) = delete;
  /// What was written into the FIFO so far.
  std::string drain() {
    std::string s;
    char buffer[4096];
    for (ssize_t n; (n = ::read(fd_, buffer, sizeof buffer)) > 0;)
      s.append(buffer, static_cast<std::size_t>(n));
    return s;
  }

 private:
  int fd_;
};

fs::path make_fifo(const TempDir& dir, const std::string& name) {
  const fs::path p = dir / name;
  EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
  return p;
}

bool dev_null_is_a_device() { return fs::is_character_file(fs::symlink_status("/dev/null")); }

TEST(SpecialOutput, WhatCounts) {
  const TempDir dir;
  const fs::path fifo = make_fifo(dir, "p");
  const fs::path file = dir.write("f.txt", "x");
  fs::create_symlink("/dev/null", dir / "null");
  fs::create_symlink(fifo, dir / "to_fifo");
  fs::create_symlink(file, dir / "to_file");
  fs::create_symlink(dir / "null", dir / "to_null_link");
  EXPECT_TRUE(is_special_output("-"));
  EXPECT_TRUE(is_special_output(fifo.string()));
  EXPECT_TRUE(is_special_output((dir / "null").string()));
  EXPECT_TRUE(is_special_output((dir / "to_fifo").string()));
  EXPECT_TRUE(is_special_output((dir / "to_null_link").string()));
  EXPECT_TRUE(is_special_output("/dev/stdout"));  // a descriptor's link, whatever fd 1 is
  EXPECT_FALSE(is_special_output(""));
  EXPECT_FALSE(is_special_output(file.string()));
  EXPECT_FALSE(is_special_output((dir / "to_file").string()));
  EXPECT_FALSE(is_special_output((dir / "missing.txt").string()));
  EXPECT_FALSE(is_special_output(dir.path().string()));  // a directory is an error, not special
}

TEST(SpecialOutput, FifoIsWrittenIntoNotReplaced) {
  const TempDir dir;
  const fs::path fifo = make_fifo(dir, "p");
  FifoEnd reader(fifo);
  write_text_atomically(fifo, [](std::ostream& out) { out << "a b\n" << 2.5 << '\n'; });
  EXPECT_EQ(reader.drain(), "a b\n2.5\n");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"p"});  // no temporary beside it

  // The same through write_text_output and write_path_atomically (writers that need a path).
  write_text_output(fifo.string(), [](std::ostream& out) { out << "text\n"; });
  EXPECT_EQ(reader.drain(), "text\n");
  write_path_atomically(fifo, [](const fs::path& tmp) {
    EXPECT_TRUE(fs::is_regular_file(tmp));
    std::ofstream(tmp, std::ios::binary) << "by path";
  });
  EXPECT_EQ(reader.drain(), "by path");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"p"});
}

TEST(SpecialOutput, AFailedWriteGivesTheFifoNothing) {
  const TempDir dir;
  const fs::path fifo = make_fifo(dir, "p");
  FifoEnd reader(fifo);
  EXPECT_THROW(write_text_atomically(fifo,
                                     [](std::ostream& out) {
                                       out << "half";
                                       throw ComputationError("no convergence");
                                     }),
               ComputationError);
  EXPECT_EQ(reader.drain(), "");  // opened and closed: a lone reader would see the end of file
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"p"});
}

TEST(SpecialOutput, SymlinkToDevNullStaysALink) {
  ASSERT_TRUE(dev_null_is_a_device());
  const TempDir dir;
  const fs::path link = dir / "null.yaml";
  fs::create_symlink("/dev/null", link);
  write_text_atomically(link, [](std::ostream& out) { out << "gone\n"; });
  write_binary_atomically(link, [](std::ostream& out) { out << "bytes"; });
  write_text_output(link.string(), [](std::ostream& out) { out << "text\n"; });
  write_path_atomically(link, [](const fs::path& tmp) {
    EXPECT_EQ(tmp.extension(), ".yaml");  // format-by-extension writers see the link's name
    std::ofstream(tmp) << "x";
  });
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(fs::read_symlink(link), fs::path("/dev/null"));
  EXPECT_TRUE(dev_null_is_a_device());
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"null.yaml"});
}

TEST(AtomicOutput, SymlinkToARegularFileStaysALink) {
  const TempDir dir;
  fs::create_directory(dir / "runs");
  const fs::path real = dir.write("runs/T.yaml", "old\n");
  const fs::path link = dir / "latest.yaml";
  fs::create_symlink("runs/T.yaml", link);  // relative to the link's directory
  write_text_atomically(link, [](std::ostream& out) { out << "new\n"; });
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(read_file(real), "new\n");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"latest.yaml", "runs"}));
  // A dangling link: its target is created.
  fs::create_symlink("runs/new.yaml", dir / "next.yaml");
  write_text_atomically(dir / "next.yaml", [](std::ostream& out) { out << "made\n"; });
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "next.yaml")));
  EXPECT_EQ(read_file(dir / "runs" / "new.yaml"), "made\n");
}

TEST(CheckOutputPath, BadPathsAreUsageErrorsNamingThePath) {
  const TempDir dir;
  const std::string missing = (dir / "nodir" / "r.csv").string();
  const UsageError m = expect_error<UsageError>([&] { check_output_path(missing); });
  EXPECT_THAT(m.message(), HasSubstr("output directory does not exist"));
  EXPECT_EQ(m.file(), missing);
  const UsageError d = expect_error<UsageError>([&] { check_output_path(dir.path().string()); });
  EXPECT_THAT(d.message(), HasSubstr("output is a directory"));
  fs::create_directory(dir / "out.yaml.config.yaml");
  EXPECT_THROW(check_output_path((dir / "out.yaml.config.yaml").string()), UsageError);
  dir.write("file.txt", "x");
  const UsageError f =
      expect_error<UsageError>([&] { check_output_path((dir / "file.txt" / "x").string()); });
  EXPECT_THAT(f.message(), HasSubstr("not a directory"));
  fs::create_symlink("nodir/r.csv", dir / "dangling.csv");
  EXPECT_THROW(check_output_path((dir / "dangling.csv").string()), UsageError);
  EXPECT_THROW(check_output_path(""), UsageError);
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directory(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    const UsageError w =
        expect_error<UsageError>([&] { check_output_path((dir / "ro" / "x").string()); });
    EXPECT_THAT(w.message(), HasSubstr("not writable"));
    fs::permissions(dir / "ro", fs::perms::owner_all);
  }
  EXPECT_EQ(dir.entries(),
            (std::vector<std::string>{"dangling.csv", "file.txt", "out.yaml.config.yaml"}));
}

TEST(CheckOutputPath, GoodPathsPass) {
  const TempDir dir;
  make_fifo(dir, "p");
  fs::create_symlink("/dev/null", dir / "null");
  dir.write("old.yaml", "x");
  EXPECT_NO_THROW(check_output_path("-"));
  EXPECT_NO_THROW(check_output_path((dir / "new.yaml").string()));
  EXPECT_NO_THROW(check_output_path((dir / "old.yaml").string()));
  EXPECT_NO_THROW(check_output_path((dir / "p").string()));
  EXPECT_NO_THROW(check_output_path((dir / "null").string()));
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"null", "old.yaml", "p"}));  // nothing made
}

}  // namespace
}  // namespace roverkit::io
