#pragma once
/// @file Subpixel refinement of a disparity map past SGBM's parabola (methods.md §1.4): at each
/// valid pixel, Gauss-Newton on the zero-mean SSD between the left window and the right image
/// sampled at the disparity (linear interpolation along the rectified row), the window slanted by
/// the disparity's slope across the window's own extent (the hazcams' ground rises by up to a
/// pixel of disparity every few rows). Off by default; on in data/configs/stereo-hazcam.yaml.

#include <opencv2/core.hpp>

namespace roverkit::stereo {

/// Options of refine_disparity: the one source of its defaults.
struct RefinementOptions {
  bool enabled = false;  ///< stereo2range --subpixel-refinement
  /// Side of the square window [px]; odd, 3..31.
  int window = 9;
  int iterations = 4;  ///< Gauss-Newton steps at most (each clipped to 0.5 px); 1..20
  /// Slant the window by the disparity's slope between its edges, d(+h) - d(-h) over 2h per axis
  /// (a slope over 1 px/px is a depth edge and taken as 0).
  bool slanted = true;
  /// A pixel whose refined disparity moved this far or more from SGBM's keeps SGBM's [px]; > 0.
  double max_change_px = 1.0;

  /// Throws InputError whose message starts with the field's name ("window must be odd ...").
  void check() const;
};

/// The refined disparity (CV_32FC1, non-finite values kept as they are) of `disparity` (CV_32FC1,
/// the rectified left image's) on the rectified 8-bit pair (grey or colour: colour is converted
/// to grey). Pixels whose window leaves the image, or whose window has no texture, keep SGBM's.
cv::Mat refine_disparity(const cv::Mat& disparity, const cv::Mat& left_rect,
                         const cv::Mat& right_rect, const RefinementOptions& options);

}  // namespace roverkit::stereo
