# roverkit dataset: what made it (design.md, Files)
source: simulation
rover: rover.yaml
rig: rig.yaml
plan: data/plans/example-4.yaml
seed: 1
start_time: 2000-01-01T12:00:00.000Z
tool_version: 0.1.0 (f4de688)
plan_sha256: b3f86c163e5d7f120037c79985e45813795372e3e8b7988ab282edb9e37c533e
rover_sha256: 857ab3a7ec6d413a5892b086cfbb8b148e39e7a4baaa764e2ad69483c9da7bb6
