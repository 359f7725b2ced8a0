#include "roverkit/stereo/matcher.hpp"

#include <cmath>
#include <limits>
#include <mutex>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <string>

#include "roverkit/core/error.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::stereo {
namespace {

// Comparisons are written so that NaN fails them (NaN compares false).
void require(bool ok, const char* key, const std::string& what) {
  if (!ok) throw InputError(std::string("'") + key + "' " + what);
}

int sgbm_mode(const std::string& mode) {
  if (mode == "sgbm") return cv::StereoSGBM::MODE_SGBM;
  if (mode == "sgbm_3way") return cv::StereoSGBM::MODE_SGBM_3WAY;
  if (mode == "hh") return cv::StereoSGBM::MODE_HH;
  if (mode == "hh4") return cv::StereoSGBM::MODE_HH4;
  throw InputError("'mode' must be sgbm, sgbm_3way, hh or hh4, not '" + mode + "'");
}

std::string size_text(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

std::string type_text(const cv::Mat& m) {
  const int depth = m.depth();
  const char* d = depth == CV_8U    ? "8U"
                  : depth == CV_8S  ? "8S"
                  : depth == CV_16U ? "16U"
                  : depth == CV_16S ? "16S"
                  : depth == CV_32S ? "32S"
                  : depth == CV_32F ? "32F"
                                    : "64F";
  return std::string(d) + "C" + std::to_string(m.channels());
}

cv::Ptr<cv::StereoSGBM> make_sgbm(const MatcherOptions& o, int channels) {
  const int p1 = o.resolved_p1(channels);
  const int p2 = o.resolved_p2(channels);
  if (!(p2 > p1)) {
    throw InputError("'p2' must be greater than 'p1' (" + std::to_string(p2) +
                     " <= " + std::to_string(p1) + " after resolving the 0 defaults)");
  }
  return cv::StereoSGBM::create(o.min_disparity, o.num_disparities, o.block_size, p1, p2,
                                o.disp12_max_diff, o.pre_filter_cap, o.uniqueness_ratio,
                                o.speckle_window_size, o.speckle_range, sgbm_mode(o.mode));
}

/// Columns of padding that match_left_band puts left of both images: SGBM's left band.
int left_band_columns(const MatcherOptions& o) {
  return o.match_left_band ? std::max(o.min_disparity + o.num_disparities, 0) : 0;
}

// CV_16S ×16 -> CV_32F px, +inf for SGBM's invalid value and outside SGBM's valid columns.
// `raw` was matched on images padded on the left by `pad` columns (match_left_band) and cropped
// back: its band is valid where the match's block lies inside the right image.
cv::Mat to_float_disparity(const cv::Mat& raw, const MatcherOptions& o, int pad) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const int invalid = (o.min_disparity - 1) * 16;
  const int max_d = o.min_disparity + o.num_disparities;
  // SGBM computes columns [max(max_d, 0), width + min(min_disparity, 0)) only.
  const int u0 = std::max(max_d - pad, 0);
  const int u1 = raw.cols + std::min(o.min_disparity, 0);
  const int half = o.block_size / 2;
  cv::Mat out(raw.size(), CV_32FC1);
  for (int v = 0; v < raw.rows; ++v) {
    const short* r = raw.ptr<short>(v);
    float* d = out.ptr<float>(v);
    for (int u = 0; u < raw.cols; ++u) {
      bool ok = u >= u0 && u < u1 && r[u] != invalid && r[u] >= o.min_disparity * 16;
      // The match u - d with its block inside the right image, not in the padding (x16 fixed).
      if (ok && pad > 0) ok = 16 * (u - half) >= r[u];
      d[u] = ok ? static_cast<float>(r[u]) / 16.0f : kInf;
    }
  }
  return out;
}

}  // namespace

void MatcherOptions::check() const {
  sgbm_mode(mode);
  require(block_size >= 1 && block_size <= 31 && block_size % 2 == 1, "block_size",
          "must be odd, in 1..31 px");
  require(p1 >= 0, "p1", "must be >= 0 (0: 8·channels·block size²)");
  require(p2 >= 0, "p2", "must be >= 0 (0: 32·channels·block size²)");
  require(p1 == 0 || p2 == 0 || p2 > p1, "p2", "must be greater than 'p1'");
  require(min_disparity >= -4096 && min_disparity <= 4096, "min_disparity",
          "must be in [-4096, 4096] px");
  require(
      num_disparities > 0 && num_disparities <= 4096 && num_disparities % 16 == 0,
      "num_disparities",
      "must be a positive multiple of 16 (at most 4096), not " + std::to_string(num_disparities));
  // OpenCV reads disp12MaxDiff <= 0 as 1 and preFilterCap < 15 as 15: refuse what it ignores.
  require(disp12_max_diff >= 1 && disp12_max_diff <= 4096, "disp12_max_diff",
          "must be in 1..4096 px (OpenCV's SGBM cannot turn its check off)");
  require(pre_filter_cap >= 15 && pre_filter_cap <= 63, "pre_filter_cap", "must be in 15..63");
  require(uniqueness_ratio >= 0 && uniqueness_ratio <= 100, "uniqueness_ratio",
          "must be in 0..100 %");
  require(speckle_window_size >= 0 && speckle_window_size <= 1000000, "speckle_window_size",
          "must be in [0, 1e6] px");
  require(speckle_range >= 0 && speckle_range <= 64, "speckle_range", "must be in 0..64 px");
  require(lr_max_diff > 0.0 && lr_max_diff <= 4096.0, "lr_max_diff", "must be in (0, 4096] px");
  require(threads >= 0 && threads <= 1024, "threads", "must be in 0..1024 (0 = OpenCV's default)");
}

int MatcherOptions::resolved_p1(int channels) const {
  return p1 > 0 ? p1 : 8 * channels * block_size * block_size;
}
int MatcherOptions::resolved_p2(int channels) const {
  return p2 > 0 ? p2 : 32 * channels * block_size * block_size;
}

void check_matchable(const MatcherOptions& o, cv::Size size) {
  // OpenCV matches columns [max(min_d + num_d, 0), width + min(min_d, 0)).
  const int width = size.width;
  const int matched =
      width + std::min(o.min_disparity, 0) - std::max(o.min_disparity + o.num_disparities, 0);
  if (!(matched > o.block_size / 2)) {
    throw InputError("the disparity range [" + std::to_string(o.min_disparity) + ", " +
                     std::to_string(o.min_disparity + o.num_disparities) + ") leaves " +
                     std::to_string(std::max(matched, 0)) + " of " + std::to_string(width) +
                     " columns to match, needs more than half the block size, " +
                     std::to_string(o.block_size / 2) + " (search fewer disparities)");
  }
  if (!(size.height > o.block_size / 2)) {
    throw InputError("images of " + std::to_string(size.height) + " rows are too short for a " +
                     std::to_string(o.block_size) + " px block");
  }
}

MatcherOptions read_matcher_options(io::YamlMap& m) {
  MatcherOptions o;
  o.mode = m.get_string("mode", o.mode);
  o.block_size = m.get_int("block_size", o.block_size);
  o.p1 = m.get_int("p1", o.p1);
  o.p2 = m.get_int("p2", o.p2);
  o.min_disparity = m.get_int("min_disparity", o.min_disparity);
  o.num_disparities = m.get_int("num_disparities", o.num_disparities);
  o.disp12_max_diff = m.get_int("disp12_max_diff", o.disp12_max_diff);
  o.pre_filter_cap = m.get_int("pre_filter_cap", o.pre_filter_cap);
  o.uniqueness_ratio = m.get_int("uniqueness_ratio", o.uniqueness_ratio);
  o.speckle_window_size = m.get_int("speckle_window_size", o.speckle_window_size);
  o.speckle_range = m.get_int("speckle_range", o.speckle_range);
  o.left_right_check = m.get_bool("left_right_check", o.left_right_check);
  o.lr_max_diff = m.get_double("lr_max_diff", o.lr_max_diff);
  o.vertical_symmetric = m.get_bool("vertical_symmetric", o.vertical_symmetric);
  o.match_left_band = m.get_bool("match_left_band", o.match_left_band);
  o.threads = m.get_int("threads", o.threads);
  m.finish();
  try {
    o.check();
  } catch (const InputError& e) {
    throw InputError(e.message(), m.file(), m.line());
  }
  return o;
}

namespace {
// OpenCvThreadScope's shared state: the scopes open and the count found before the first.
std::mutex& scope_mutex() {
  static std::mutex m;
  return m;
}
int& scope_depth() {
  static int d = 0;
  return d;
}
int& scope_saved() {
  static int s = 0;
  return s;
}
}  // namespace

OpenCvThreadScope::OpenCvThreadScope(int threads) : active_(threads > 0) {
  if (!active_) return;
  const std::lock_guard<std::mutex> lock(scope_mutex());
  if (scope_depth()++ == 0) {
    scope_saved() = cv::getNumThreads();
    cv::setNumThreads(threads);
  }
}

OpenCvThreadScope::~OpenCvThreadScope() {
  if (!active_) return;
  const std::lock_guard<std::mutex> lock(scope_mutex());
  if (--scope_depth() == 0) cv::setNumThreads(scope_saved());
}

cv::Mat compute_disparity(const cv::Mat& left_rect, const cv::Mat& right_rect,
                          const MatcherOptions& o) {
  o.check();
  if (left_rect.empty() || right_rect.empty()) throw InputError("empty stereo image");
  if (left_rect.size() != right_rect.size()) {
    throw InputError("left and right images differ in size (" + size_text(left_rect) + " vs " +
                     size_text(right_rect) + ")");
  }
  if (left_rect.type() != right_rect.type()) {
    throw InputError("left and right images differ in type (" + type_text(left_rect) + " vs " +
                     type_text(right_rect) + ")");
  }
  if (left_rect.depth() != CV_8U || (left_rect.channels() != 1 && left_rect.channels() != 3)) {
    throw InputError("stereo images must be 8-bit grey or colour (CV_8UC1 or CV_8UC3), not " +
                     type_text(left_rect));
  }
  check_matchable(o, left_rect.size());

  const OpenCvThreadScope thread_scope(o.threads);
  const cv::Ptr<cv::StereoSGBM> sgbm = make_sgbm(o, left_rect.channels());
  // The inputs are checked above; what OpenCV still refuses (e.g. memory for `hh`) is a failed
  // computation (exit 1), reported with OpenCV's reason.
  // match_left_band: both images padded on the left with their edge columns, the result
  // cropped back to the images' columns.
  const int pad = left_band_columns(o);
  const auto match = [&](const cv::Mat& l, const cv::Mat& r) {
    cv::Mat raw;
    try {
      if (pad == 0) {
        sgbm->compute(l, r, raw);
        return raw;
      }
      cv::Mat l_pad, r_pad;
      cv::copyMakeBorder(l, l_pad, 0, 0, pad, 0, cv::BORDER_REPLICATE);
      cv::copyMakeBorder(r, r_pad, 0, 0, pad, 0, cv::BORDER_REPLICATE);
      sgbm->compute(l_pad, r_pad, raw);
    } catch (const cv::Exception& e) {
      throw ComputationError("OpenCV StereoSGBM (" + o.mode + ") failed: " + e.msg);
    }
    return cv::Mat(raw.colRange(pad, raw.cols).clone());
  };
  // SGBM on the pair (a, b) both flipped by cv::flip's `code`, the disparity flipped back.
  const auto match_flipped = [&](const cv::Mat& a, const cv::Mat& b, int code) {
    cv::Mat a_flip, b_flip, d;
    cv::flip(a, a_flip, code);
    cv::flip(b, b_flip, code);
    cv::flip(to_float_disparity(match(a_flip, b_flip), o, pad), d, code);
    return d;
  };
  cv::Mat disparity = to_float_disparity(match(left_rect, right_rect), o, pad);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (o.vertical_symmetric) {
    // The same pair upside down: SGBM's top-down paths become bottom-up; the mean of the two
    // cancels their vertical bias (MatcherOptions::vertical_symmetric).
    const cv::Mat disparity_up = match_flipped(left_rect, right_rect, 0);
    for (int v = 0; v < disparity.rows; ++v) {
      float* d = disparity.ptr<float>(v);
      const float* du = disparity_up.ptr<float>(v);
      for (int u = 0; u < disparity.cols; ++u) {
        const bool ok = std::isfinite(d[u]) && std::isfinite(du[u]) &&
                        static_cast<double>(std::abs(d[u] - du[u])) <= o.lr_max_diff;
        d[u] = ok ? 0.5f * (d[u] + du[u]) : kInf;
      }
    }
  }
  if (!o.left_right_check) return disparity;

  // Right-to-left: SGBM on the mirrored, swapped pair gives positive right-view disparities
  // (x_left = x_right + d_R) in mirrored columns.
  const cv::Mat disparity_right = match_flipped(right_rect, left_rect, 1);
  for (int v = 0; v < disparity.rows; ++v) {
    float* dl = disparity.ptr<float>(v);
    const float* dr = disparity_right.ptr<float>(v);
    for (int u = 0; u < disparity.cols; ++u) {
      if (!std::isfinite(dl[u])) continue;
      const int ur = u - static_cast<int>(std::lround(dl[u]));
      const bool ok = ur >= 0 && ur < disparity.cols && std::isfinite(dr[ur]) &&
                      static_cast<double>(std::abs(dl[u] - dr[ur])) <= o.lr_max_diff;
      if (!ok) dl[u] = kInf;
    }
  }
  return disparity;
}

}  // namespace roverkit::stereo
