# The paper's Figure 2 experiment (Baumgartner et al.): the 4-wheel SRR makes 35 motions through
# rocky terrain, 15 point turns of 10 degrees and 20 drives of 5-20 cm, stopping after each to grab a
# stereo pair. Here: 2.70 m of drives and 13 left / 2 right turns (net +110 deg), so the skid-steer
# turn error accumulates as it did on the rover. The paper reports dead-reckoning errors of 25 cm and
# 10 deg at the end (registration: 27 cm and 1 deg).
# Run: build/bin/drive-rover --rover data/rovers/srr-sim.yaml --plan data/plans/paper-35.yaml --out DIR
name: paper-35
description: "Figure 2: 35 motions, 15 turns of 10 deg and 20 drives of 5-20 cm, rocky terrain"
speed_mps: 0.04                # wheel rim speed (m/s), within the SRR's safety.max_speed_mps
accel_mps2: 0.05               # (m/s^2)
settle_s: 0.5                  # after each move, before the stereo grab (s)
steps:
  - {drive_m: 0.10}
  - {drive_m: 0.15}
  - {turn_deg: 10}
  - {drive_m: 0.20}
  - {drive_m: 0.05}
  - {turn_deg: 10}
  - {drive_m: 0.10}
  - {drive_m: 0.20}
  - {turn_deg: 10}
  - {drive_m: 0.15}
  - {drive_m: 0.10}
  - {turn_deg: -10}
  - {drive_m: 0.05}
  - {drive_m: 0.20}
  - {turn_deg: 10}
  - {drive_m: 0.15}
  - {turn_deg: 10}
  - {drive_m: 0.10}
  - {turn_deg: 10}
  - {drive_m: 0.20}
  - {turn_deg: 10}
  - {drive_m: 0.05}
  - {turn_deg: 10}
  - {drive_m: 0.15}
  - {turn_deg: 10}
  - {drive_m: 0.10}
  - {turn_deg: 10}
  - {drive_m: 0.20}
  - {turn_deg: 10}
  - {drive_m: 0.15}
  - {turn_deg: -10}
  - {drive_m: 0.10}
  - {turn_deg: 10}
  - {drive_m: 0.20}
  - {turn_deg: 10}
