# Simulated front hazard-camera pair, like the JPL SRR's hazcams: 640x480, about 120 degrees
# horizontal field of view with strong wide-angle barrel distortion, 10 cm baseline, 20 cm above
# the ground, looking forward and pitched down 35 degrees. Read by camera::read_stereo_rig
# (lib/include/roverkit/camera/stereo_rig.hpp); every key is required.
#
# model: pinhole — OpenCV's pinhole model with lens distortion (cv::projectPoints).
# width, height: image size [px]. Pixel centres are 0-based: the top-left pixel is (0, 0), so
#   the image centre of a 640x480 image is (319.5, 239.5).
# K: row-major 3x3 [fx 0 cx; 0 fy cy; 0 0 1] [px]. fx = 260 px puts the image edge, 320 px from
#   the centre, at a distorted normalized radius of 320/260 = 1.23; undistorted that is
#   r = 1.72, i.e. atan(1.72) = 60 degrees off axis: about 120 degrees horizontal field of view
#   (about 93 degrees vertical). test_camera measures it from ray() of the edge pixels.
# distortion: OpenCV order k1 k2 p1 p2 k3. Radial only: r_d = r (1 + k1 r^2 + k2 r^4) with
#   k1 = -0.12 (barrel) and k2 = 0.008. Its slope 1 + 3 k1 r^2 + 5 k2 r^4 never reaches 0
#   (discriminant 9 k1^2 - 20 k2 < 0), so the model is monotonic at every radius.
#   The right camera differs a little (fx, fy, cx, cy and k1, k2), as real pairs do.
# T_rover_camera: row-major 4x4 mapping camera optical frame (x right, y down, z forward) to the
#   rover body frame (REP 103: x forward, y left, z up, origin on the ground under the centre of
#   the 0.40 m wheelbase). With s = sin 35 deg = 0.573576436351046 and c = cos 35 deg =
#   0.8191520442889918 the rotation columns are the camera axes in the rover frame:
#     camera x (image right)  -> ( 0, -1,  0)   the rover's right
#     camera y (image down)   -> (-s,  0, -c)   down, tilted backwards by the pitch
#     camera z (optical axis) -> ( c,  0, -s)   forward, 35 degrees below the horizontal
#   Translation: x = 0.22 m (at the front of the body, 0.02 m ahead of the front axle),
#   y = +0.05 m (left) / -0.05 m (right), z = 0.20 m above the ground.
name: hazcam
left:
  model: pinhole
  width: 640
  height: 480
  K: [260, 0, 319.5, 0, 260, 239.5, 0, 0, 1]
  distortion: [-0.12, 0.008, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22,
                   -1, 0, 0, 0.05,
                   0, -0.8191520442889918, -0.573576436351046, 0.2,
                   0, 0, 0, 1]
right:
  model: pinhole
  width: 640
  height: 480
  distortion: [-0.121, 0.0082, 0, 0, 0]
  T_rover_camera: [0, -0.573576436351046, 0.8191520442889918, 0.22,
                   -1, 0, 0, -0.05,
                   0, -0.8191520442889918, -0.573576436351046, 0.2,
                   0, 0, 0, 1]
