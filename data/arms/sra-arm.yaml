# The SRR's 3-DOF sample-return arm (yaw-pitch-pitch, design.md "arm"): nominal kinematics in the
# arm base frame (z up, x along q1 = 0). The HIPS issue reads the kinematics; the `sim` servo
# backend reads joint_limits, and a simulated arm's true geometry is in `true:`.
type: yaw_pitch_pitch
a1: 0.05                      # m, shoulder offset along the arm's radial direction
d1: 0.10                      # m, shoulder height above the arm base
l2: 0.25                      # m, upper link
l3: 0.25                      # m, forearm, to the link tip
cue_offset: [0.02, 0.0, 0.0]  # m, the cue in the last link's frame (x along the link)
joint_offsets: [0.0, 0.0, 0.0]   # rad, added to commanded angles
joint_limits: [[-1.6, 1.6], [-0.6, 1.8], [-2.8, 0.0]]   # rad, [min, max] for q1, q2, q3
elbow: up                     # q3 <= 0
true:                         # the simulated arm's real geometry: what HIPS calibrates away
  a1: 0.052
  d1: 0.097
  l2: 0.2535
  l3: 0.2470
  cue_offset: [0.021, 0.001, -0.002]
  joint_offsets: [0.010, -0.015, 0.020]
