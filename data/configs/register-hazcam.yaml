# register settings for maps from the simulated hazcam rig (stereo2range with
# data/configs/stereo-hazcam.yaml), as a --config file:
#   register --config data/configs/register-hazcam.yaml --dataset DIR
# Keys are register's option names with '_'; flags override them; unknown keys are errors.
# Values not listed are the tool's defaults (register --help).

mode: default
# Each map onto the two before it (register --dataset): the row from two steps back measures the
# same motion as the two consecutive rows with an error they only partly share (paper-35 yaw
# errors correlate by 0.43), and the registration-only pose graph and the EKF fuse all three.
# Paper-35, 20 seeds: registration alone 0.49 -> 0.35 deg rms (14 -> 17 of 20 within 0.5 deg),
# the EKF 0.45 -> 0.32 deg; 3 back gives the same at 1.5x the time. Twice the registrations.
pairs_back: 2
# Blended normals (the fixed and moving points' own normals, weighted by inverse range variance):
# a normal fitted to one noisy map tilts with the noise that displaces its closest points, so
# either map's normals alone bias the motion (the rows' forward error -0.2 % with the fixed
# map's). With the weights along the rays from the cameras (18 Dec 2026, docs/registration.md),
# paper-35 seeds 1-30 against point normals with the rover-origin rays before it: registration
# alone 0.33 -> 0.32 deg rms (26 -> 27 of 30 within 0.5 deg), final position rms 1.18 -> 0.74 cm;
# the EKF 0.32 -> 0.31 deg, 1.39 -> 1.12 cm, ANEES 4.0 -> 3.3 (covariance_scale below); the rows'
# forward error -0.26 % -> +0.05 %. With the rover-origin rays blended had moved seed 1 to +0.71.
normals: blended
# Walker's step alone above the finest level (the default is hybrid: Walker's, then point-to-plane
# once a level settles). The odometry's guess leaves the coarse levels little to cross, and the
# rows are as good either way (paper-35 seeds 1-20, per-row yaw rms 0.142 / 0.114 / 0.102 deg on
# drives / left / right turns against 0.144 / 0.118 / 0.090 with hybrid), but the chained heading
# moves: hybrid puts paper-35's registration-only heading at -0.21 deg mean (rms 0.41, 14 of 20
# within 0.5 deg) against +0.05 (rms 0.32, 18 of 20), and lsr-6m's at +0.34 against +0.89.
coarse_solver: dual_quaternion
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
# The far returns go: beyond 2 m from the rover the hazcams see the ground at grazing angles, and
# their errors (bench_stereo_sim: std / sigma 1.6 at 2-3 m, 2.1 at 3-4 m) are systematic rather
# than noise, so weighting by sigma does not tame them (sigma grown with range made it worse).
# Paper-35, 20 seeds (docs/registration.md): per-pair yaw rms on straight drives 0.25 -> 0.16 deg,
# registration alone ends 1.40 -> 0.65 deg rms from the true heading, the EKF 0.71 -> 0.55 deg;
# any limit from 2 to 3 m does about as well, 1.5 m worse. On maps rendered from the true depth
# the registration itself errs by 0.006 deg a pair: the rest is the stereo's.
max_range: 2.0             # m, from the rover frame's origin
# Censi's covariance as it is (methods.md 2.4 "Optimism"): the rows' planar NEES (x, y, yaw
# against the truth) average 2.8 (one step back) and 3.6 (two) on paper-35 seeds 1-20, the EKF's
# ANEES 3.3 (seeds 21-30 alike). With point normals and the rover-origin rays it had to be scaled
# by 1.5 (unscaled NEES 3.8 and 4.7, ANEES 6.2); with the far returns it was 100-200x optimistic.
covariance_scale: 1.0
# Degeneracy on the terrain at 8 cm (the normals of the 8 cm level), where stereo noise no
# longer passes for relief. Eigen ratios with the 2 m limit, blended normals and the weights along
# the rays from the cameras (18 Dec 2026): the flat patch (tests/cli/register_flat.sh)
# 3.2e-5..1.33e-4; paper-35 (30 seeds, 2070 pairs) none under 1.65e-4, the lowest found 1.74e-4.
# The threshold sits between them; the gap is narrower than with point normals and the rays from
# the rover's origin (flat 1.4e-4, paper-35 3.5e-4): the far ground, whose relief constrains yaw,
# weighs less with the true rays.
degeneracy_scale: 0.08     # m
degeneracy_ratio: 1.5e-4
