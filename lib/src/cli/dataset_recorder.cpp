#include "roverkit/cli/dataset_recorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "roverkit/core/error.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/io/dataset.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::cli {

namespace fs = std::filesystem;

namespace {

void write_all(int fd, const char* data, std::size_t size, const fs::path& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      throw OutputError(std::string("write failed (") + std::strerror(errno) + ")", path.string());
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw OutputError("cannot open the directory to fsync it", dir.string());
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw OutputError("fsync of the directory failed", dir.string());
}

}  // namespace

void write_file_durably(const fs::path& path, const std::vector<unsigned char>& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw OutputError(std::string("cannot create (") + std::strerror(errno) + ")", tmp.string());
  }
  try {
    write_all(fd, reinterpret_cast<const char*>(bytes.data()), bytes.size(), tmp);
    if (::fsync(fd) != 0) throw OutputError("fsync failed", tmp.string());
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    throw OutputError(std::string("rename failed (") + std::strerror(errno) + ")", path.string());
  }
  fsync_dir(path.parent_path());
}

AppendFile::AppendFile(fs::path path, const std::string& header) : path_(std::move(path)) {
  const bool existed = fs::exists(path_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw OutputError(std::string("cannot open for appending (") + std::strerror(errno) + ")",
                      path_.string());
  }
  if (!existed) {
    append_line(header);
    fsync_dir(path_.parent_path());
  }
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::append_line(const std::string& line) {
  const std::string text = line + '\n';
  write_all(fd_, text.data(), text.size(), path_);
  if (::fdatasync(fd_) != 0) throw OutputError("fdatasync failed", path_.string());
}

std::string format_odometry_row(const io::OdometryRow& r) {
  return std::to_string(r.step) + ',' + io::format_double(r.time_s) + ',' +
         io::format_double(r.left_rad) + ',' + io::format_double(r.right_rad);
}

std::string format_tum_line(double stamp, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Quaterniond q = canonical_quaternion(T);
  return io::format_double(stamp) + ' ' + io::format_double(p.x()) + ' ' + io::format_double(p.y()) +
         ' ' + io::format_double(p.z()) + ' ' + io::format_double(q.x()) + ' ' +
         io::format_double(q.y()) + ' ' + io::format_double(q.z()) + ' ' + io::format_double(q.w());
}

DatasetRecorder::DatasetRecorder(fs::path dir, bool with_groundtruth)
    : dir_(std::move(dir)),
      journal_(dir_ / "events.log"),
      odometry_(dir_ / "odometry.csv", "step,time_s,left_rad,right_rad") {
  if (with_groundtruth) groundtruth_.emplace(dir_ / "groundtruth.tum", "# timestamp tx ty tz qx qy qz qw");
}

void DatasetRecorder::commit_step(long long step, const devices::StereoFrame& frames,
                                  const io::OdometryRow& row,
                                  const std::optional<Eigen::Isometry3d>& T_world_rover,
                                  const io::EventTime& time, io::EventFields fields) {
  const std::string stem = io::step_stem(step);
  for (const auto& [frame, side] : {std::pair{&frames.left, "left"}, std::pair{&frames.right, "right"}}) {
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", frame->image, png)) {
      throw OutputError("cannot encode the " + std::string(side) + " image of step " + stem);
    }
    write_file_durably(dir_ / "frames" / (stem + "_" + side + ".png"), png);
  }
  odometry_.append_line(format_odometry_row(row));
  if (groundtruth_ && T_world_rover) groundtruth_->append_line(format_tum_line(row.time_s, *T_world_rover));
  journal_.append(time, step, "step_done", fields);
}

}  // namespace roverkit::cli
