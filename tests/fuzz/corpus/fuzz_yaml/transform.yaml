# T_fixed_moving: row-major 4x4, maps a point in frame 'moving' into frame 'fixed'
T_fixed_moving: [1, 0, 0, 0.5, 0, 1, 0, -0.25, 0, 0, 1, 0.125, 0, 0, 0, 1]
covariance: [1e-4, 0, 0, 0, 0, 0, 0, 1e-4, 0, 0, 0, 0, 0, 0, 1e-4, 0, 0, 0, 0, 0, 0, 1e-6, 0, 0, 0, 0, 0, 0, 1e-6, 0, 0, 0, 0, 0, 0, 1e-6]
diagnostics:
  rmse: 0.0012
  converged: true
  iterations: 42
tool: register
version: 0.1.0
