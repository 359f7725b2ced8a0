steps:
  - {drive_m: 0.10}
  - {drive: 0.10}
