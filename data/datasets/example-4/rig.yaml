# stereo rig (design.md "Files"): per camera the model, the image size [px],
# K (row-major 3x3 [px]), distortion (OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6]]) and
# T_rover_camera (row-major 4x4, camera optical frame -> rover frame [m])
name: hazcam
left:
  model: pinhole
  width: 640
  height: 480
  K: [260, 0, 319.5, 0, 260, 239.5, 0, 0, 1]
  distortion: [-0.12, 0.008, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22, -1, 0, 0, 0.05, 0, -0.8191520442889918, -0.573576436351046, 0.2, 0, 0, 0, 1]
right:
  model: pinhole
  width: 640
  height: 480
  K: [261, 0, 321, 0, 260.6, 238, 0, 0, 1]
  distortion: [-0.121, 0.0082, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22, -1, 0, 0, -0.05, 0, -0.8191520442889918, -0.573576436351046, 0.2, 0, 0, 0, 1]
