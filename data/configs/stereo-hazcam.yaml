# stereo2range settings for the simulated hazcam rig (data/rigs/hazcam.yaml), as a --config file:
#   stereo2range --config data/configs/stereo-hazcam.yaml --dataset DIR
# Keys are stereo2range's option names with '_'; flags override them; unknown keys are errors.
# Every value here is the tool's default except where a comment says otherwise (stereo2range --help).

# Matching: OpenCV StereoSGBM (methods.md §1.3; lib/include/roverkit/stereo/matcher.hpp)
mode: sgbm_3way            # sgbm's single-pass paths bias the hazcams' ground plane by -0.4 px
block_size: 5
num_disparities: 176       # set here explicitly; without it stereo2range derives 176 from the rig
min_disparity: 0
p1: 0                      # 0: 8 cn block_size^2
p2: 0                      # 0: 32 cn block_size^2
disp12_max_diff: 1
pre_filter_cap: 63
uniqueness_ratio: 10
speckle_window: 100
speckle_range: 1
lr_check: false
vertical_symmetric: true   # not the default: the upside-down second pass cancels SGBM's top-down path
                           # bias on the ground (1-2 m: 11 mm long -> -2.5 mm), at twice the matching time
# SGBM's left 176 columns stay empty: matched on padded images they add 18 % points, but points
# 1.3-1.5x noisier against their sigma that shift the registered heading by about -0.5 deg a run
# (paper-35 registration alone: 9 -> 7 of 10 seeds within 0.5 deg; docs/stereo.md).
match_left_band: false
threads: 1
# Subpixel refinement past SGBM's parabola (not the default): Gauss-Newton on a 9 px window slanted
# by the disparity's slope across it. bench_stereo_sim 4 (the same run): robust range std 0-1 m
# 0.8 -> 0.4 mm, 1-2 m 21.0 -> 18.1 mm, median error at 1-2 m -2.8 -> -1.1 mm (2-3 m 101 -> 114
# mm: the far ground's texture is below the pixel); paper-35 over 20 seeds, registration alone
# 0.65 -> 0.49 deg rms (docs/registration.md). About 0.28 s a pair more (36 pairs: 6.3 -> 16.3 s).
subpixel_refinement: true
refinement_window: 9

# Rectification (methods.md §1.1-1.2)
rectification: auto        # opencv for this pinhole rig
alpha: 0.0

# Triangulation and filters (methods.md §1.5)
sigma_disparity: 0.4       # px: 92.5 % of simulated points within 2 sigma (docs/stereo.md)
min_valid_disparity: 1.0
max_range: 5.0             # m
min_height: -0.5           # m, rover frame: below the ground by more than the relief (not the default)
max_height: 1.5            # m, rover frame (not the default)
voxel: 0.0
frame: rover
