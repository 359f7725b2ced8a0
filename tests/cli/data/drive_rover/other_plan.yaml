# Not example-4: a resume with this plan must be refused.
steps:
  - {drive_m: 0.15}
  - {turn_deg: 10}
  - {drive_m: 0.20}
  - {turn_deg: 10}
