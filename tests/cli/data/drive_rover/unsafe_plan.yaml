# A drive longer than srr-sim's safety.max_step_m (0.25 m): refused before anything moves.
steps:
  - {drive_m: 0.10}
  - {drive_m: 0.50}
