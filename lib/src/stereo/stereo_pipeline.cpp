#include "roverkit/stereo/stereo_pipeline.hpp"

#include <limits>

#include "roverkit/core/error.hpp"

namespace roverkit::stereo {
namespace {
const char* depth_text(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_8S:
      return "8-bit signed";
    case CV_16U:
      return "16-bit";
    case CV_16S:
      return "16-bit signed";
    case CV_32S:
      return "32-bit integer";
    case CV_32F:
      return "32-bit float";
    case CV_64F:
      return "64-bit float";
    default:
      return "unknown-depth";
  }
}

/// What the matcher takes (after to_8bit): 8- or 16-bit unsigned, grey or colour.
void check_matchable_image(const cv::Mat& m, const std::string& name) {
  if (m.depth() != CV_8U && m.depth() != CV_16U) {
    throw InputError(
        std::string("stereo images must be 8- or 16-bit, not ") + depth_text(m.depth()), name);
  }
  if (m.channels() != 1 && m.channels() != 3) {
    throw InputError("stereo images must be grey or colour (1 or 3 channels), not " +
                         std::to_string(m.channels()) + " channels",
                     name);
  }
}

cv::Mat to_8bit(const cv::Mat& m) {
  if (m.depth() == CV_8U) return m;
  cv::Mat out;
  m.convertTo(out, CV_8U, 1.0 / 256.0);  // CV_16U: check_pair refused every other depth
  return out;
}
}  // namespace

void check_pair(const cv::Mat& left, const cv::Mat& right, const std::string& left_name,
                const std::string& right_name) {
  if (left.size() != right.size()) {
    throw InputError("left and right images differ in size (" + std::to_string(left.cols) + "x" +
                         std::to_string(left.rows) + " and " + std::to_string(right.cols) + "x" +
                         std::to_string(right.rows) + ")",
                     right_name);
  }
  check_matchable_image(left, left_name);
  check_matchable_image(right, right_name);
  if (left.channels() != right.channels()) {
    throw InputError("left and right images differ in channels (" +
                         std::to_string(left.channels()) + " and " +
                         std::to_string(right.channels()) + ")",
                     right_name);
  }
  if (left.depth() != right.depth()) {
    // A 16-bit image is scaled to 8 bits, an 8-bit one is not: the pair would not match.
    throw InputError(std::string("left and right images differ in bit depth (") +
                         depth_text(left.depth()) + " and " + depth_text(right.depth()) + ")",
                     right_name);
  }
}

StereoPipeline::StereoPipeline(RectifiedRig rig, StereoOptions options)
    : rig_(std::move(rig)), options_(std::move(options)) {
  options_.matcher.check();
  options_.range.check();
  options_.refinement.check();
  if (options_.mask_near_ground && rig_.method != "rectified") {
    const double d_max = options_.matcher.min_disparity + options_.matcher.num_disparities - 1;
    const cv::Mat g = ground_disparity(rig_);
    unmatchable_ = g > d_max;  // +inf (sky) compares false... and so stays matchable
    cv::Mat inf_mask = g == std::numeric_limits<float>::infinity();
    unmatchable_.setTo(0, inf_mask);
  }
}

StereoResult StereoPipeline::process(const cv::Mat& left, const cv::Mat& right,
                                     const std::string& left_name, const std::string& right_name) const {
  check_pair(left, right, left_name, right_name);
  cv::Mat l, r;
  rectify_pair(rig_, to_8bit(left), to_8bit(right), l, r, left_name, right_name);
  StereoResult out;
  out.disparity = compute_disparity(l, r, options_.matcher);
  if (options_.refinement.enabled)
    out.disparity = refine_disparity(out.disparity, l, r, options_.refinement);
  if (!unmatchable_.empty()) out.disparity.setTo(std::numeric_limits<float>::infinity(), unmatchable_);
  try {
    out.map = triangulate_disparity(out.disparity, l, rig_, options_.range);
  } catch (const VoxelSizeError& e) {
    // A voxel too small for this pair's extent: named after the pair, still a VoxelSizeError.
    if (!e.file().empty()) throw;
    throw VoxelSizeError(e.voxel_size_m(), e.reach_m(), left_name);
  } catch (const InputError& e) {
    // Options that do not suit this pair's points: name it.
    if (!e.file().empty()) throw;
    throw InputError(e.message(), left_name);
  }
  return out;
}

}  // namespace roverkit::stereo
