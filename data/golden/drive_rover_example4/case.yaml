# drive-rover on the SRR with the example-4 plan, seed 1: the recorded files must equal the
# example dataset data/datasets/example-4 byte for byte (odometry, ground truth, rig, every frame).
# dataset.yaml and events.log name paths and the build, so they are checked by the CLI tests instead.
# rover.yaml, the dataset's copy of the rover config, is the config byte for byte.
# Re-bless after an intended change of the simulation: scripts/bless-golden drive_rover_example4,
# then regenerate the example dataset (data/datasets/README.md).
tool: drive-rover
args: [-q, --rover, "${DATA}/rovers/srr-sim.yaml", --plan, "${DATA}/plans/example-4.yaml", --out, "${OUT}/ds"]
exit_code: 0
outputs:
  - {actual: ds/odometry.csv, expected: ../../datasets/example-4/odometry.csv, compare: exact}
  - {actual: ds/groundtruth.tum, expected: ../../datasets/example-4/groundtruth.tum, compare: exact}
  - {actual: ds/rig.yaml, expected: ../../datasets/example-4/rig.yaml, compare: exact}
  - {actual: ds/rover.yaml, expected: ../../rovers/srr-sim.yaml, compare: exact}
  - {actual: ds/frames/000000_left.png, expected: ../../datasets/example-4/frames/000000_left.png, compare: exact}
  - {actual: ds/frames/000000_right.png, expected: ../../datasets/example-4/frames/000000_right.png, compare: exact}
  - {actual: ds/frames/000001_left.png, expected: ../../datasets/example-4/frames/000001_left.png, compare: exact}
  - {actual: ds/frames/000001_right.png, expected: ../../datasets/example-4/frames/000001_right.png, compare: exact}
  - {actual: ds/frames/000002_left.png, expected: ../../datasets/example-4/frames/000002_left.png, compare: exact}
  - {actual: ds/frames/000002_right.png, expected: ../../datasets/example-4/frames/000002_right.png, compare: exact}
  - {actual: ds/frames/000003_left.png, expected: ../../datasets/example-4/frames/000003_left.png, compare: exact}
  - {actual: ds/frames/000003_right.png, expected: ../../datasets/example-4/frames/000003_right.png, compare: exact}
  - {actual: ds/frames/000004_left.png, expected: ../../datasets/example-4/frames/000004_left.png, compare: exact}
  - {actual: ds/frames/000004_right.png, expected: ../../datasets/example-4/frames/000004_right.png, compare: exact}
