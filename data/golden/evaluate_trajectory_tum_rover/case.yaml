# A rover-scale TUM pair with known drift (0.05 deg per step, 3 % short steps, stamps jittered
# by up to 5 ms): aligned at the first pose as fuse-odometry tracks are, RPE over 1 s.
tool: evaluate-trajectory
args: [--estimate, "${CASE}/estimate.tum", --reference, "${CASE}/reference.tum",
       --align, first, --delta, "1", --delta-unit, s, -o, "-"]
stdout: report.yaml
exit_code: 0
outputs:
  - actual: report.yaml
    expected: expected_report.yaml
    compare: yaml
    tolerance:
      default: {abs: 1.0e-9, rel: 1.0e-9}
