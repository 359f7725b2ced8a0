# register, default mode: the Stanford bunny's bun045 onto bun000 at 3 mm voxels from a 34 deg
# start about y (the reference rotation is 34.3 deg about y): the transform, its covariance and
# the diagnostics. The numbers are deterministic for a build; the tolerance allows other
# compilers' rounding. Time varies and is not compared.
tool: register
args: [--fixed, "${SHARED}/bunny/bun000.ply", --moving, "${SHARED}/bunny/bun045.ply",
       --init-xyzrpy, "0,0,0,0,0.6,0", --voxel, "0.003", -o, "${OUT}/T.yaml"]
exit_code: 0
outputs:
  - actual: T.yaml
    expected: expected_T.yaml
    compare: yaml
    tolerance:
      default: {abs: 1.0e-7, rel: 1.0e-5}
      covariance: {abs: 1.0e-12, rel: 1.0e-3}
      diagnostics.eigen_ratio: {rel: 1.0e-3}
      diagnostics.time_s: {abs: 1.0e6}
