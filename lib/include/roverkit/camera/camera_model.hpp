#pragma once
/// @file The camera model interface: a central camera that maps points in its optical frame to
/// pixels and pixels back to rays. Models (pinhole with OpenCV distortion now; CAHV and CAHVOR
/// later) live behind this one interface, so stereo, simulation and calibration code never needs
/// to know which model a rig uses.

#include <Eigen/Core>
#include <memory>
#include <string>

namespace roverkit::camera {

/// A central camera model. Camera optical frame: x right, y down, z forward (metres).
/// Pixels: 0-based, the centre of the top-left pixel is (0, 0), u right, v down.
class CameraModel {
 public:
  virtual ~CameraModel() = default;

  /// The model's name as the rig YAML spells it: "pinhole" (later "cahv", "cahvor").
  virtual std::string kind() const = 0;
  /// Image size [pixels].
  virtual int width() const = 0;
  virtual int height() const = 0;

  /// Pixel of a point in the camera frame; false when the point is behind the camera or outside
  /// the model's valid field (e.g. beyond the radius where the distortion stops being monotonic).
  /// The pixel may lie outside the image; callers check in_image().
  virtual bool project(const Eigen::Vector3d& p_camera, Eigen::Vector2d& pixel) const = 0;

  /// Unit direction (camera frame, z > 0 for pinhole) of the ray through a pixel; the exact
  /// inverse of project() within the valid field (round trip < 1e-9 px). Each model documents
  /// what it does for a pixel outside its valid field.
  virtual Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const = 0;

  /// A deep copy.
  virtual std::unique_ptr<CameraModel> clone() const = 0;

  /// True when the pixel lies on the image: -0.5 <= u < width - 0.5 and -0.5 <= v < height - 0.5
  /// (the outer edges of the border pixels). NaN is never in the image.
  bool in_image(const Eigen::Vector2d& px) const;

 protected:
  CameraModel() = default;
  CameraModel(const CameraModel&) = default;
  CameraModel& operator=(const CameraModel&) = default;
};

}  // namespace roverkit::camera
