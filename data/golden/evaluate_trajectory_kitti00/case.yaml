# KITTI 00, ORB-SLAM2 against ground truth (../shared/data/trajectories). The reference tools
# give: evo APE (SE(3) Umeyama) rmse 1.30345 m, mean 1.15700, max 3.58795; evo RPE (10 m,
# consecutive pairs) rmse 0.22626 m; KITTI devkit metric 0.6997 % and 0.002533 deg/m.
# tests/unit/test_evaluation.cpp asserts those reference values independently of this file.
tool: evaluate-trajectory
args: [--estimate, "${SHARED}/trajectories/KITTI_00_ORB.txt",
       --reference, "${SHARED}/trajectories/KITTI_00_gt.txt",
       --format, kitti, --kitti, --delta, "10", --delta-unit, m, --rpe-pairs, consecutive,
       -o, "${OUT}/report.yaml", --plot, "${OUT}/plot.png", --plot-plane, xz]
exit_code: 0
outputs:
  - actual: report.yaml
    expected: expected_report.yaml
    compare: yaml
    tolerance:
      default: {abs: 1.0e-9, rel: 1.0e-9}
      alignment.T_ref_est: {abs: 1.0e-7}
