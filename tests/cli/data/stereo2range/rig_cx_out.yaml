# The example-4 rig with the left principal point far outside the image (cx = 99999 px).
name: hazcam
left:
  model: pinhole
  width: 640
  height: 480
  K: [260, 0, 99999, 0, 260, 239.5, 0, 0, 1]
  distortion: [-0.12, 0.008, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22, -1, 0, 0, 0.05, 0, -0.8191520442889918, -0.573576436351046, 0.2, 0, 0, 0, 1]
right:
  model: pinhole
  width: 640
  height: 480
  K: [261, 0, 321, 0, 260.6, 238, 0, 0, 1]
  distortion: [-0.121, 0.0082, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22, -1, 0, 0, -0.05, 0, -0.8191520442889918, -0.573576436351046, 0.2, 0, 0, 0, 1]
