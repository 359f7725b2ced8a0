# resolved configuration of drive-rover 0.1.0 (f4de688) (replay with --config)
rover: "data/rovers/srr-sim.yaml"
plan: "data/plans/example-4.yaml"
out: "data/datasets/example-4"
seed: 1
start: "origin"
world: ""
resume: false
force: false
arm: false
preflight_only: false
max_steps: -1
check: ""
