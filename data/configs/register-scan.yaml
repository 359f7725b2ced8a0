# register settings for dense laser scans without per-point sigma, at about 1 mm spacing (the
# Stanford bunny's range scans, ../shared/data/bunny), as a --config file:
#   register --config data/configs/register-scan.yaml --fixed bun000.ply --moving bun045.ply ...
# Keys are register's option names with '_'; flags override them; unknown keys are errors.
# Values not listed are the tool's defaults (register --help).

mode: default
# The robust scale's floor (Geman-McClure, c = max(3 x 1.4826 MAD, noise)). The default floor,
# 5 % of the finest spacing, lets the kernel down-weight the scans' own misfit at full
# resolution (overlap areas where the two scans' calibrations differ), and the estimate settles
# on a subset: 0.080 deg / 0.108 mm from the reference pose without boundary_margin. A 2 mm
# floor keeps every pair within a few mm near full weight: 0.086 deg / 0.093 mm then. With the
# boundary margin (default since 14 Dec 2026) the default options reach 0.050 deg / 0.073 mm and
# this file 0.050 deg / 0.076 mm (tests/bench/bench_registration); with the hybrid coarse levels
# (default since 18 Dec 2026) 0.052 / 0.075 and 0.050 / 0.075.
noise: 0.002               # m
# Gates of 8 voxels a level instead of 3: the finest level sees the whole overlap, not only the
# pairs the coarse levels left within 3 spacings (the 2 mm floor with gates of 3: 0.107 mm).
gate_factor: 8
