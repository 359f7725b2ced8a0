#pragma once
/// @file One stereo pair to a range map (methods.md §1): rectify with maps built once per rig,
/// match (SGBM), triangulate into the rover frame, filter. Used by stereo2range for one pair and
/// for every pair of a dataset.

#include <opencv2/core.hpp>
#include <string>

#include "roverkit/core/range_map.hpp"
#include "roverkit/stereo/matcher.hpp"
#include "roverkit/stereo/rectification.hpp"
#include "roverkit/stereo/subpixel_refinement.hpp"
#include "roverkit/stereo/triangulation.hpp"

namespace roverkit::stereo {

struct StereoOptions {
  MatcherOptions matcher;
  RectificationOptions rectification;
  RangeOptions range;
  RefinementOptions refinement;  ///< subpixel refinement after matching (off by default)
  /// Rigs with a rover frame: invalidate pixels where level ground would already lie beyond the
  /// searched disparity range (nearer than f b / (min + num disparities)): SGBM can only give
  /// wrong matches there (they showed as a +2 cm range bias near the hazcams).
  bool mask_near_ground = true;
};

struct StereoResult {
  cv::Mat disparity;  ///< CV_32FC1, rectified left image, +inf invalid
  RangeMap map;       ///< filtered points (may be empty)
};

/// The pair as the matcher takes it: InputError for images that differ in size, channels or bit
/// depth (naming the right image), or an image that is not 8- or 16-bit unsigned grey or
/// colour (1 or 3 channels; naming that image). StereoPipeline::process checks it first.
void check_pair(const cv::Mat& left, const cv::Mat& right, const std::string& left_name,
                const std::string& right_name);

class StereoPipeline {
 public:
  StereoPipeline(RectifiedRig rig, StereoOptions options);

  /// Images as read (8- or 16-bit, grey or colour; 16-bit is scaled to 8 bits, colour kept for
  /// the matcher). Names are used in error messages: InputError naming an image for images of
  /// the wrong size, depth or channels (check_pair), and naming the left image for options that do
  /// not suit the pair's points (a voxel too small for the map's extent).
  StereoResult process(const cv::Mat& left, const cv::Mat& right, const std::string& left_name,
                       const std::string& right_name) const;

  const RectifiedRig& rig() const { return rig_; }
  const StereoOptions& options() const { return options_; }

 private:
  RectifiedRig rig_;
  StereoOptions options_;
  cv::Mat unmatchable_;  // 255 where level ground is nearer than the disparity range reaches
};

}  // namespace roverkit::stereo
