# The example-4 rig scaled to 20000x20000 px: plausible on its own, but not for the 640x480
# frames (its rectification maps alone would take 12 GB: the sizes are compared first).
name: hazcam
left:
  model: pinhole
  width: 20000
  height: 20000
  K: [8125, 0, 9999.5, 0, 8125, 9999.5, 0, 0, 1]
  distortion: [-0.12, 0.008, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22, -1, 0, 0, 0.05, 0, -0.8191520442889918, -0.573576436351046, 0.2, 0, 0, 0, 1]
right:
  model: pinhole
  width: 20000
  height: 20000
  K: [8156, 0, 10030, 0, 8143, 9937, 0, 0, 1]
  distortion: [-0.121, 0.0082, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22, -1, 0, 0, -0.05, 0, -0.8191520442889918, -0.573576436351046, 0.2, 0, 0, 0, 1]
