# A short plan for the example dataset (data/datasets/example-4) and the CLI tests: four motions of
# the SRR, a pair after each. Run: build/bin/drive-rover --rover data/rovers/srr-sim.yaml
#   --plan data/plans/example-4.yaml --out DIR
name: example-4
description: "four motions: drive, turn, drive, turn"
speed_mps: 0.04
accel_mps2: 0.05
settle_s: 0.5
steps:
  - {drive_m: 0.15}
  - {turn_deg: 10}
  - {drive_m: 0.20}
  - {turn_deg: -10}
