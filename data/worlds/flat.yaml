# A flat, featureless patch for the registration degeneracy test (methods.md §2.4, "Flat
# terrain"): zero relief, no rocks, no soft soil, no objects. The ground texture is kept, so
# stereo still matches and the range maps are a plane: all normals about z, x, y and yaw free.
# Same structure as pit.yaml (roverkit::sim::WorldConfig); unknown keys are errors.

seed: 1                       # every random choice derives from this (integer >= 0)

terrain:
  size_m: 12.0                # side of the square map, centred on the origin (m)
  resolution_m: 0.01          # height-map grid spacing (m)
  octaves: 7                  # fractal noise octaves (no effect at zero relief)
  base_wavelength_m: 4.0      # wavelength of the coarsest octave (m)
  rms_height_m: 0.0           # zero relief: a plane at z = 0 (m)
  persistence: 0.5            # amplitude ratio of successive octaves (0..1]
  slope_dzdx: 0.0             # no tilt
  slope_dzdy: 0.0

rocks:
  density_per_m2: 0.0         # no rocks

soil:
  patches: 0                  # no soft soil: firm ground everywhere
  background_slip: 0.0

texture:                      # as pit.yaml: what stereo matches
  base_albedo: 0.25           # mean ground albedo (0..1)
  contrast: 0.08              # standard deviation of the albedo (0..1)
  coarse_scale_m: 0.64        # wavelength of the coarsest texture octave (m)
  finest_scale_m: 0.005       # wavelength of the finest texture octave (m)
  persistence: 0.8            # amplitude ratio of successive texture octaves (0..1]

sun:
  enabled: true               # uniform shading on a plane
  azimuth_deg: 135.0          # counter-clockwise from world +x, degrees
  elevation_deg: 45.0         # above the horizon, degrees

# No objects, no named starts (drive-rover --start origin only).
