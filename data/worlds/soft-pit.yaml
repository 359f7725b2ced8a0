# A soft-soil field for the 6-wheel LSR-like rover (data/plans/lsr-6m.yaml, the paper's Figure 4
# traverse): 16 m square so a 6 m traverse from the origin stays well inside the map, fewer large
# rocks, and many soft patches, so most of the route slips (roverkit::sim::WorldConfig, see
# pit.yaml for every key). Fully determined by this file.
seed: 7

terrain:
  size_m: 16.0
  resolution_m: 0.01
  rms_height_m: 0.05

rocks:
  density_per_m2: 1.0
  max_diameter_m: 0.25
  clear_radius_m: 0.6

soil:
  patches: 60                 # soft discs over much of the field
  radius_min_m: 0.6
  radius_max_m: 1.6
  slip: 0.8                   # slip factor inside a patch (0 firm .. 1 no traction)
  edge_m: 0.3
  background_slip: 0.7        # the ground between the patches is soft too

objects:
  - {model: lander, x_m: -4.0, y_m: -4.0, yaw_deg: 0.0}
