# The default simulated world: a 12 m x 12 m sandy pit with Mars-like rocks and a few soft-soil
# patches (roverkit::sim::WorldConfig, lib/include/roverkit/sim/world_config.hpp).
# World frame: z up, metres, origin at the rover's start pose (the relief is 0 there).
# Every key is optional (the struct default applies); unknown keys are errors.
# The world is fully determined by this file: same seed, same world.

seed: 1                       # every random choice derives from this (integer >= 0)

terrain:
  size_m: 12.0                # side of the square map, centred on the origin (m)
  resolution_m: 0.01          # height-map grid spacing (m)
  octaves: 7                  # fractal noise octaves; the wavelength halves per octave
  base_wavelength_m: 4.0      # wavelength of the coarsest octave (m)
  rms_height_m: 0.04          # RMS of the fractal relief about its mean (m)
  persistence: 0.5            # amplitude ratio of successive octaves (0..1]
  slope_dzdx: 0.0             # planar tilt added, dz/dx (dimensionless)
  slope_dzdy: 0.0             # planar tilt added, dz/dy (dimensionless)

rocks:
  density_per_m2: 2.0         # rocks per m^2 with diameter >= min_diameter_m
  sfd_exponent: 2.5           # b of the cumulative size-frequency law N(>D) ~ D^-b
  min_diameter_m: 0.03        # smallest rock (m)
  max_diameter_m: 0.30        # largest rock (m)
  height_ratio: 0.5           # rock height / diameter
  clear_radius_m: 0.5         # no rock within this distance of the start pose (m)
  albedo_delta: 0.05          # rocks are this much brighter than the ground (albedo units)

soil:
  patches: 3                  # number of soft-soil discs
  radius_min_m: 0.4           # smallest patch radius (m)
  radius_max_m: 1.0           # largest patch radius (m)
  slip: 0.6                   # slip factor inside a patch (0 firm .. 1 no traction)
  edge_m: 0.15                # width of the smooth rim (m)
  background_slip: 0.0        # slip factor of the ground between the patches (0 firm .. 1)

texture:
  base_albedo: 0.25           # mean ground albedo (0..1)
  contrast: 0.08              # standard deviation of the albedo (0..1)
  coarse_scale_m: 0.64        # wavelength of the coarsest texture octave (m)
  finest_scale_m: 0.005       # wavelength of the finest texture octave (m): what stereo matches
  persistence: 0.8            # amplitude ratio of successive texture octaves (0..1]

sun:
  enabled: true               # false: no sun, ambient light only
  azimuth_deg: 135.0          # counter-clockwise from world +x, degrees
  elevation_deg: 45.0         # above the horizon, degrees

# Objects on the ground (lib/include/roverkit/sim/target_models.hpp), each placed by its body
# origin (on the ground under its centre) and heading; they settle sink_m into the relief.
objects:
  - {model: science_rover, x_m: 3.0, y_m: -1.2, yaw_deg: 90.0}   # the target, with its sample cache
  - {model: lander, x_m: -3.5, y_m: 2.5, yaw_deg: 30.0}

# Named start poses for drive-rover --start (map frame; "origin" is 0, 0, 0). The science rover's
# retrieval pose puts the SRR's body origin 0.90 m behind the target's centre, facing it (map
# (3.0, -2.1), heading 90 deg): its cache (0.18 m behind the target's centre, on the rear deck, 0.36 m
# up) is then 0.72 m ahead of the SRR's origin, 0.52 m from the arm's base at the front; "approach" starts 1 m further back (data/plans/approach.yaml).
starts:
  approach: {x_m: 3.0, y_m: -3.1, yaw_deg: 90.0}
