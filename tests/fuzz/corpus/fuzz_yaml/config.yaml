drive:
  wheel_radius: 0.125
  track_width: 0.5
  ticks: 4096
  enabled: yes
  name: "left bogie"
  gains: [0.1, 0.2, 0.3]
  K: [1, 0, 0, 1]
  nested: {a: 1, b: [2, 3], c: {d: .inf}}
flags: [true, false, on, off]
empty:
