# a filter config with a negative noise density
mode: ekf
q_phi: -1.0e-4
