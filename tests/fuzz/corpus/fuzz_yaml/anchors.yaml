%YAML 1.2
---
base: &b {x: 1.5, y: -2, z: +3e2}
copy: *b
? [complex, key]
: value
text: |
  multi
  line
folded: >-
  a
  b
tagged: !!str 12
hex: 0x1F
