steps:
  - {drive_m: 0.10}
  - {approach: goal}
