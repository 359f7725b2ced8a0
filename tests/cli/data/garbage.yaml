align: [se3
  delta: {{{
