# The goal approach (for the goal-localization issue): the SRR starts 1 m short of the science
# rover's retrieval pose, facing the target (data/worlds/pit.yaml, start "approach"), and drives
# the last metre in five 20 cm steps with a stereo pair after each, so localize-goal can register
# the target and cache models against every view. Slip leaves it short of the retrieval pose; the
# goal issue closes that loop with an {approach: goal} step.
# Run: build/bin/drive-rover --rover data/rovers/srr-sim.yaml --plan data/plans/approach.yaml
#        --start approach --out DIR
name: approach
description: "last metre to the science rover's retrieval pose, five 20 cm steps"
speed_mps: 0.03
accel_mps2: 0.05
settle_s: 0.5
steps:
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
  - {drive_m: 0.20}
