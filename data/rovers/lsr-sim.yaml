# Simulated LSR-like rover: a bigger 6-wheel skid steer, tuned for soft, slip-prone soil.
# Nominal values are what odometry and the plan executor believe; `sim:` holds the simulator's truth.
name: lsr-sim
wheels: 6
wheel_radius: 0.10                    # m
track_width: 0.50                     # m, between wheel contact lines
wheelbase: 0.70                       # m, front to rear axle (middle wheels at 0)
effective_track_factor: 1.45          # skid-steer ICR expansion, >= 1 (design.md)
rig: ../rigs/hazcam.yaml              # stereo rig, relative to this file
devices:
  drive:
    backend: sim                      # roboclaw | sim
  arm:
    backend: none                     # dynamixel | sim | none
  cameras:
    backend: sim                      # v4l2 | aravis | replay | sim
safety: {max_speed_mps: 0.08, max_step_m: 0.30, max_turn_deg: 20, max_travel_m: 50,
         min_battery_v: 22.0, deadline_factor: 1.5, stall_s: 0.5, preflight_nudge: true}
sim:
  world: ../worlds/soft-pit.yaml            # the simulated world, relative to this file
  true_wheel_radius: 0.1005           # m, the truth: 0.5 % larger than nominal (tyre)
  true_track_factor: 1.55             # effective track factor on firm ground: turns 6 % short (with the radius)
  firm_slip: 0.04                     # along-track slip on firm ground: drives cover 96 %
  soil_slip_gain: 0.20                # slip added at soil_slip 1 (total 24 %, at most 25 %): drives cover 76 %
  track_factor_soil_gain: 0.60        # factor added at soil_slip 1: 2.15, turns 33 % short
  dig_in_std: 0.03                    # 1-sigma yaw error per command, fraction of its turn
  encoder_counts_per_rev: 4096        # counts per wheel revolution
  seed_offset: 1                      # added to the run's seed
