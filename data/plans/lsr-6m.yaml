# An obstacle-avoidance traverse of about 6 m by the 6-wheel LSR-like rover in soft soil (the
# paper's Figure 4 experiment): legs of 0.6-1.0 m between avoidance turns, 220 deg of turning, net +100.
# Drives are split into steps of at most 20 cm and turns into steps of at most 20 deg, the rover's
# safety limits, with a stereo pair after each. The paper: odometry alone drifts by nearly 3 m;
# the EKF with registration ends within 22 cm (64 cm at most along the path).
# Run: build/bin/drive-rover --rover data/rovers/lsr-sim.yaml --plan data/plans/lsr-6m.yaml --out DIR
name: lsr-6m
description: "about 6.0 m obstacle-avoidance traverse in soft soil, 6-wheel rover"
speed_mps: 0.05
accel_mps2: 0.05
settle_s: 0.5
steps:
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {turn_deg: 20}
  - {turn_deg: 20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {turn_deg: 20}
  - {turn_deg: 20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {turn_deg: -20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {turn_deg: 20}
  - {turn_deg: 20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {turn_deg: -20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {turn_deg: 20}
  - {turn_deg: 20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {turn_deg: -20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
