#pragma once
/// @file Dense disparity from a rectified pair with OpenCV's StereoSGBM (methods.md §1.3, §1.4).
/// The output is CV_32F disparity in pixels of the left (reference) image, x_right = x_left - d,
/// with +inf for every invalid pixel (the PFM convention of methods.md §1.6): SGBM's invalid value
/// ((min_disparity - 1)·16), the left band u < min_disparity + num_disparities, and pixels that
/// fail the optional explicit left-right check never carry a finite value.

#include <opencv2/core.hpp>
#include <string>

namespace roverkit::io {
class YamlMap;
}

namespace roverkit::stereo {

/// Options of compute_disparity: the one source of its defaults. Keys in YAML are the field
/// names.
///
/// The defaults are methods.md §1.3's SGBM set-up (block 5, P1 = 8·cn·bs², P2 = 32·cn·bs²,
/// disp12MaxDiff 1, preFilterCap 63, uniqueness 10, speckle window 100) with two changes, mode
/// `sgbm_3way` and speckle_range 1 px, chosen by tests/bench/bench_stereo_middlebury.cpp on all
/// four Middlebury pairs together (tsukuba, venus, teddy, cones; colour; noc, filled): bad-2
/// 2.9 / 1.1 / 8.1 / 5.3 % against 3.6 / 1.3 / 9.0 / 5.4 % for §1.3's set-up, lower on every
/// pair, with fewer wrong pixels among the valid ones (mean 2.6 % against 3.1 %) and the same
/// time. (bad-1 drops too except on venus, 2.7 % against 2.6 %.) The pair of changes also wins on
/// every pair with the images converted to grey, and with noise (σ 2 DN) and a 3 % gain and
/// 2 DN offset on the right image (each checked once by hand, not tuned on). On the simulated
/// hazcam pairs of tests/bench/bench_stereo_sim (grey, rendered depth; also not tuned on)
/// sgbm_3way puts 92.5 % of the points within 2 predicted sigma of the true range against 78.7 %
/// for sgbm, and speckle_range 1 against 2 has 1.81 against 1.95 % gross errors.
///
/// Neither change moves subpixel values (the 3-way mode keeps SGBM's parabola; the speckle filter
/// only invalidates): the subpixel RMS on synthetic planes stays §1.3's, 0.125 px. That is why
/// the larger gains the benchmark also finds are not the defaults: block_size 3 with P1, P2 ×1.5
/// (bad-2 mean 3.8 % against 4.35 %) or with P1 ×1.5 and pre_filter_cap 31 (3.6 %) raise the
/// subpixel RMS to 0.149 and 0.188 px; a larger P1 and a lower prefilter cap both pull
/// disparities towards integers, and subpixel accuracy matters more than bad-2 for range
/// (methods.md §1.5).
struct MatcherOptions {
  /// SGBM variant: `sgbm` (OpenCV MODE_SGBM, 5 paths, one pass), `sgbm_3way` (MODE_SGBM_3WAY,
  /// OpenCV's parallel-friendly variant), `hh` (MODE_HH, full 8-path Hirschmüller, O(W·H·D)
  /// memory), `hh4` (MODE_HH4, 4 paths). methods.md §1.3 uses `sgbm`.
  std::string mode = "sgbm_3way";
  int block_size = 5;  ///< matched block side [px]; odd, 1..31
  /// SGM penalty for a ±1 px disparity change between neighbours [cost units];
  /// 0 = 8·cn·block_size² (cn = image channels).
  int p1 = 0;
  /// SGM penalty for larger changes [cost units]; 0 = 32·cn·block_size²; must end up > p1.
  int p2 = 0;
  int min_disparity = 0;  ///< smallest disparity searched [px]
  /// Number of disparities searched [px], a positive multiple of 16: d ∈ [min_disparity,
  /// min_disparity + num_disparities). Columns u < min_disparity + num_disparities are invalid.
  /// Stereo callers set it to ceil16(f·b/z_min); do not oversize it (methods.md §1.3).
  /// match_left_band recovers what it can of that band.
  int num_disparities = 64;
  /// SGBM's built-in left-right check: max difference [px] between the left disparity and the one
  /// its match implies; >= 1. OpenCV 4.6 reads 0 or less as 1, so the check cannot be turned off.
  int disp12_max_diff = 1;
  /// Clip of SGBM's x-derivative prefilter [intensity levels]; 15..63 (OpenCV raises smaller
  /// values to 15 and even ones to the next odd value).
  int pre_filter_cap = 63;
  /// Best cost must beat the second best (outside ±1 px) by this margin [%]; 0..100, 0 = off.
  int uniqueness_ratio = 10;
  /// Speckle filter: connected regions of fewer pixels than this are invalidated [px]; 0 = off.
  int speckle_window_size = 100;
  /// Speckle filter: neighbours within this many pixels of disparity are connected [px]
  /// (SGBM scales it ×16 internally); 0..64. methods.md §1.3 uses 2; 1 splits off more of the
  /// wrong-disparity blobs on slanted surfaces (venus bad-2 1.37 -> 1.11 % with sgbm_3way, the
  /// other pairs within ±0.06).
  int speckle_range = 1;
  /// Explicit left-right check of methods.md §1.4: also match right-to-left (SGBM on the flipped,
  /// swapped pair, positive disparities) and keep (u, v) iff
  /// |d_L(u, v) - d_R(u - round(d_L), v)| <= lr_max_diff. Unlike ximgproc's right matcher, the
  /// right pass keeps uniqueness and speckle filtering. Off by default: disp12_max_diff already
  /// checks inside SGBM; the explicit check doubles the time and, on the four Middlebury pairs,
  /// leaves fewer wrong pixels among the valid ones (mean 1.75 % against 2.6 %) but invalidates
  /// more, so that bad-2 after the fill rises (mean 4.5 % against 4.35 %; worse on teddy and
  /// cones, better on tsukuba and venus).
  bool left_right_check = false;
  double lr_max_diff = 1.0;  ///< tolerance of the explicit left-right check [px]; > 0
  /// Also match the upside-down pair (both images flipped about the horizontal axis) and keep
  /// the mean of the two disparities where both are valid and within lr_max_diff (else the pixel
  /// is invalid). SGBM's paths run top-down only (`sgbm`, `sgbm_3way`), which biases the
  /// disparity of surfaces slanted in v, such as the ground seen by a hazcam: the rendered pit
  /// (bench_stereo_sim, no image noise) ranges 1-2 m away 11.4 mm long with sgbm_3way,
  /// 40.9 mm with sgbm, -2.0 mm with the 8-path hh (at 10x the time). Off by default here; see
  /// the stereo options of data/configs and docs/decisions.md for where it is used.
  bool vertical_symmetric = false;
  /// Also match the left band that SGBM leaves out (columns u < min_disparity +
  /// num_disparities, 176 of the hazcams' 640): both images are padded on the left by that many
  /// columns of their edge pixels, matched, and cropped back; a disparity d at column u is kept
  /// where its match's block lies inside the right image (u - d >= block_size / 2), so only the
  /// band's points that the right camera sees come back (on the hazcams most of the band: 18 %
  /// more points). Off by default (OpenCV's behaviour) and in data/configs/stereo-hazcam.yaml,
  /// whose registered headings it shifts (docs/stereo.md, "The left band").
  bool match_left_band = false;
  /// OpenCV worker threads while matching (cv::setNumThreads, restored afterwards); 1 = single
  /// thread (the default, so that timings compare like with like); 0 = OpenCV's default.
  /// @note cv::setNumThreads is process-wide: do not match concurrently with other OpenCV work
  ///       that sets its own thread count.
  int threads = 1;

  /// Throws InputError naming the key for a value out of range, non-finite or inconsistent.
  void check() const;
  /// The penalties SGBM gets for images of `channels` channels: p1, or 8·channels·block_size²
  /// for 0; p2, or 32·channels·block_size² for 0 (compute_disparity needs p2 > p1).
  int resolved_p1(int channels) const;
  int resolved_p2(int channels) const;
};

/// Throws InputError unless SGBM has columns and rows to match in images of `size` with these
/// options: the columns left of min_disparity + num_disparities (and right of width +
/// min_disparity) are never matched, and OpenCV's output is nondeterministic when no more than
/// block_size/2 columns or rows remain (opencv#25828). compute_disparity calls it; callers that
/// know the size before matching (stereo2range) call it first to name their options.
void check_matchable(const MatcherOptions& options, cv::Size size);

/// Reads matcher options from a YAML mapping (keys = field names, all optional, defaults from
/// MatcherOptions); an unknown key, a wrong type or a failed check() throws InputError with the
/// file and line.
MatcherOptions read_matcher_options(io::YamlMap& map);

/// Disparity of a rectified pair in pixels of the left image.
/// @param left_rect, right_rect  rectified images of equal size and type, CV_8UC1 or CV_8UC3
/// @return CV_32FC1, same size; +inf where invalid (see the file comment)
/// @throws InputError for empty, mismatched or non-8-bit images, bad options, or a disparity
///         range that leaves no more than block_size/2 columns to match (OpenCV's output is then
///         nondeterministic, methods.md §1.3)
cv::Mat compute_disparity(const cv::Mat& left_rect, const cv::Mat& right_rect,
                          const MatcherOptions& options);

/// Sets OpenCV's worker-thread count (process-wide) for one scope and restores it afterwards
/// (threads <= 0: leaves it alone). Scopes may overlap on several threads: the first one in sets
/// the count, the last one out restores what was there before, and one asking for another count
/// meanwhile runs with the first one's (which does not change disparities). A batch that runs
/// pairs on several threads holds one for the whole run, so that the count never changes while
/// another thread is inside OpenCV (setNumThreads reconfigures the pool that a concurrent
/// parallel_for_, e.g. a remap outside the matcher, is using).
class OpenCvThreadScope {
 public:
  explicit OpenCvThreadScope(int threads);
  ~OpenCvThreadScope();
  OpenCvThreadScope(const OpenCvThreadScope&) = delete;
  OpenCvThreadScope& operator=(const OpenCvThreadScope&) = delete;

 private:
  bool active_;
};

}  // namespace roverkit::stereo
