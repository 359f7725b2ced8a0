#pragma once
/// @file Disparity-map scoring on the Middlebury pairs, as methods.md §1.6 defines it:
/// - GT scales: tsukuba ÷16 (an 18 px border ignored), venus ÷8, teddy and cones ÷4; 0 = unknown.
/// - The non-occluded (noc) mask: GT known, visible under a z-buffer of the left GT, and, where a
///   right-view GT exists, left-right GT agreement within 1 px. Cones has its own mask file.
/// - bad-k: % of noc pixels with |d - gt| > k px after KITTI-style background fill (each invalid
///   pixel takes the smaller of its nearest valid row neighbours); also unfilled (invalid pixels
///   count as bad) and the invalid %.
/// Disparities are CV_32FC1 in pixels, x_right = x_left - d; any non-finite value is invalid.

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace roverkit::evaluation {

/// One Middlebury pair with its ground truth and scoring mask.
struct StereoBenchmarkPair {
  std::string name;         ///< tsukuba, venus, teddy or cones
  cv::Mat left, right;      ///< the images as stored (CV_8UC3, BGR)
  cv::Mat gt;               ///< left-view GT [px], CV_32FC1, +inf where unknown
  cv::Mat gt_right;         ///< right-view GT [px] (x_left = x_right + d); empty when absent
  cv::Mat noc;              ///< CV_8UC1, 255 = scored (non-occluded, known GT, inside the border)
  int num_disparities = 0;  ///< methods.md §1.6 set-up: 16/32/64/64
};

/// The pairs load_middlebury_pair knows, in methods.md's order.
const std::vector<std::string>& middlebury_pair_names();

/// Loads `<root>/<name>/` (the layout of shared/data/middlebury, see its README), converts the GT
/// with the pair's scale and builds the noc mask (cones: nonocc_mask_2b-t.png ∧ GT known).
/// Throws InputError for an unknown name or a missing or inconsistent file.
StereoBenchmarkPair load_middlebury_pair(const std::string& root, const std::string& name);

/// Non-occluded mask from GT: known, seen in the right image (x_left - d >= -0.5, and no pixel
/// further right in the row lands on or left of it, i.e. nearer: the z-buffer), and, when
/// `gt_right` is not empty, |gt(u) - gt_right(round(u - gt(u)))| <= lr_tol_px.
/// @return CV_8UC1, 255 = non-occluded
cv::Mat gt_nonoccluded_mask(const cv::Mat& gt, const cv::Mat& gt_right, double lr_tol_px = 1.0);

/// KITTI-style background fill along rows: each run of invalid pixels takes the smaller of the
/// nearest valid values left and right of it (the one there is, at a row end). A row with no
/// valid pixel stays invalid.
cv::Mat fill_invalid_background(const cv::Mat& disparity);

/// % of mask pixels with |d - gt| > k_px; invalid (non-finite) d counts as bad.
double bad_pixel_percent(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask,
                         double k_px);

/// methods.md §1.6's figures for one disparity map.
struct DisparityScore {
  std::size_t pixels = 0;        ///< scored (mask) pixels
  double bad1_pct = 0;           ///< bad-1 after the background fill [%]
  double bad2_pct = 0;           ///< bad-2 after the background fill [%]
  double bad1_unfilled_pct = 0;  ///< bad-1, invalid pixels counted bad [%]
  double bad2_unfilled_pct = 0;  ///< bad-2, invalid pixels counted bad [%]
  double invalid_pct = 0;        ///< invalid mask pixels before the fill [%]
};

/// Scores `disparity` against `gt` on `mask` (CV_8UC1, non-zero = scored). Throws InputError for
/// mismatched sizes or types.
DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask);

}  // namespace roverkit::evaluation
