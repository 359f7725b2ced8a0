align: first
delta: 2
