# register settings for maps from the simulated hazcam rig (stereo2range with
# data/configs/stereo-hazcam.yaml), as a --config file:
#   register --config data/configs/register-hazcam.yaml --dataset DIR
# Keys are register's option names with '_'; flags override them; unknown keys are errors.
# Values not listed are the tool's defaults (register --help).

mode: default
# The raw maps (about 190k points, dense near the rover, noisy far out) at 1 cm voxels: the raw
# near-field spacing makes the stop rule chase stereo noise (5 s a pair), and their noise
# fools the degeneracy test on a flat patch (eigen ratio 3.8e-4 raw, 4e-6..7e-6 at 1 cm).
voxel: 0.01                # m
# Rover steps from the wheel-odometry guess: 10 cm / 10 deg is the tool's default reach.
initial_error_m: 0.1
initial_error_deg: 10.0
# Turns on soft soil converge slowly at the finest level (the pairs slide on rolling terrain):
# 50 iterations left 2 of lsr-6m's 41 pairs unconverged; 150 converges them all (paper-35 alike).
max_iterations: 150
# The Censi covariance of 1 cm hazcam maps is optimistic: correlated stereo errors. Calibrated
# (methods.md 2.4) so that the per-pair planar NEES averages 3: paper-35 (seed 1), 35 converged,
# non-degenerate pairs gave a mean NEES of 238 at scale 1 (median 90): 238 / 3 ~ 80.
covariance_scale: 80
# Degeneracy on the terrain at 8 cm (the normals of the 8 cm level), where stereo noise no
# longer passes for relief: eigen ratios on the flat patch (flat.yaml) 1.8e-4..3.3e-4, on
# paper-35 >= 8.0e-4, lsr-6m >= 1.3e-3, the pit's example-4 >= 2.6e-3.
degeneracy_scale: 0.08     # m
degeneracy_ratio: 5.0e-4
