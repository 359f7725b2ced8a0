#include "roverkit/camera/camera_model.hpp"

namespace roverkit::camera {

bool CameraModel::in_image(const Eigen::Vector2d& px) const {
  // Written so that NaN fails every comparison.
  return px.x() >= -0.5 && px.x() < width() - 0.5 && px.y() >= -0.5 && px.y() < height() - 0.5;
}

}  // namespace roverkit::camera
