# Simulated SRR-like rover: 4-wheel skid steer with a hazard-camera stereo pair and a 3-DOF arm.
# Nominal values are what odometry and the plan executor believe; `sim:` holds the simulator's truth.
name: srr-sim
wheels: 4
wheel_radius: 0.0635                  # m
track_width: 0.38                     # m, between wheel contact lines
wheelbase: 0.40                       # m, front to rear axle
effective_track_factor: 1.45          # skid-steer ICR expansion, >= 1 (design.md)
rig: ../rigs/hazcam.yaml              # stereo rig, relative to this file
devices:
  drive:
    backend: sim                      # roboclaw | sim
  arm:
    backend: sim                      # dynamixel | sim | none
    model: ../arms/sra-arm.yaml       # kinematics, joint limits
  cameras:
    backend: sim                      # v4l2 | aravis | replay | sim
safety: {max_speed_mps: 0.05, max_step_m: 0.25, max_turn_deg: 20, max_travel_m: 30,
         min_battery_v: 11.0, deadline_factor: 1.5, stall_s: 0.5, preflight_nudge: true}
sim:
  world: ../worlds/pit.yaml            # the simulated world, relative to this file
  true_wheel_radius: 0.0635           # m, the truth (here equal to the nominal radius)
  true_track_factor: 1.60             # effective track factor on firm ground (soil_slip 0): the sandy pit digs in, turns 9.4 % short
  firm_slip: 0.08                     # along-track slip on firm ground: drives cover 92 % (sand)
  soil_slip_gain: 0.10                # slip added at soil_slip 1 (total 18 %, at most 25 %): drives cover 82 %
  track_factor_soil_gain: 0.15        # factor added at soil_slip 1: 1.75, turns 17 % short
  dig_in_std: 0.02                    # 1-sigma yaw error per command, fraction of its turn
  encoder_counts_per_rev: 4096        # counts per wheel revolution
  seed_offset: 0                      # added to the run's seed
