# Three short motions of the SRR on the flat patch (data/rovers/srr-flat.yaml), a pair after
# each: the registration degeneracy test (tests/cli/register_flat.sh). Run:
#   build/bin/drive-rover --rover data/rovers/srr-flat.yaml --plan data/plans/flat-3.yaml --out DIR
name: flat-3
description: "flat patch: 10 cm forward, a 5 deg turn, 10 cm forward"
speed_mps: 0.04                # wheel rim speed (m/s)
accel_mps2: 0.05               # (m/s^2)
settle_s: 0.5                  # after each move, before the stereo grab (s)
steps:
  - {drive_m: 0.10}
  - {turn_deg: 5}
  - {drive_m: 0.10}
