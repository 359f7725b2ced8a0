# a config with a typo
align: first
deltta: 2
