# roverkit dataset: what made it (design.md, Files)
source: simulation
rover: rovers/default.yaml
rig: rig.yaml
plan: plans/square.yaml
seed: 7
start_time: 2026-12-13T19:43:01.123Z
tool_version: 0.1.0
