T_fixed_moving: [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 0, 0, 0, 0, 1]
diagnostics:
  converged: true
