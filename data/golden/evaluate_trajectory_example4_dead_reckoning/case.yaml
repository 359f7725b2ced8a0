# The example dataset's dead reckoning against its ground truth, aligned at the first pose as the
# paper compares tracks: the slip model's effect over four motions.
tool: evaluate-trajectory
args: [--estimate, "${DATA}/golden/fuse_odometry_example4_dead_reckoning/expected_deadreckoning.tum",
       --reference, "${DATA}/datasets/example-4/groundtruth.tum", --align, first, -o, "-"]
stdout: report.yaml
exit_code: 0
outputs:
  - actual: report.yaml
    expected: expected_report.yaml
    compare: yaml
    tolerance:
      default: {abs: 1.0e-9, rel: 1.0e-9}
