# Dead reckoning (exact arcs in alpha, methods.md §3.2) over the example dataset's odometry with the
# SRR's nominal geometry.
tool: fuse-odometry
args: [--odometry, "${DATA}/datasets/example-4/odometry.csv", --rover, "${DATA}/rovers/srr-sim.yaml",
       --mode, dead-reckoning, -o, "${OUT}/deadreckoning.tum"]
exit_code: 0
outputs:
  - {actual: deadreckoning.tum, expected: expected_deadreckoning.tum, compare: exact}
