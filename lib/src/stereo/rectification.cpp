#include "roverkit/stereo/rectification.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "roverkit/camera/pinhole_model.hpp"
#include "roverkit/core/error.hpp"

namespace roverkit::stereo {
namespace {

cv::Mat to_cv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

Eigen::Matrix3d from_cv(const cv::Mat& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

/// Focal length [px] at the image centre of any central model: the inverse angular size of a
/// pixel there, along u.
double central_focal_px(const camera::CameraModel& m) {
  const double cu = 0.5 * (m.width() - 1), cv_ = 0.5 * (m.height() - 1);
  const Eigen::Vector3d a = m.ray(Eigen::Vector2d(cu - 0.5, cv_));
  const Eigen::Vector3d b = m.ray(Eigen::Vector2d(cu + 0.5, cv_));
  return 1.0 / std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

/// Valid-pixel mask of a remap: 255 where the source pixel is inside the image.
cv::Mat remap_mask(const cv::Mat& map1, const cv::Mat& map2, cv::Size source) {
  const cv::Mat full(source, CV_8UC1, cv::Scalar(255));
  cv::Mat mask;
  cv::remap(full, mask, map1, map2, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  return mask;
}

void finish_maps(RectifiedRig& r, const cv::Mat& lx, const cv::Mat& ly, const cv::Mat& rx,
                 const cv::Mat& ry) {
  cv::convertMaps(lx, ly, r.map_left1, r.map_left2, CV_16SC2);
  cv::convertMaps(rx, ry, r.map_right1, r.map_right2, CV_16SC2);
  r.valid_left = remap_mask(r.map_left1, r.map_left2, r.size);
  r.valid_right = remap_mask(r.map_right1, r.map_right2, r.size);
}

RectifiedRig rectify_opencv(const camera::StereoRig& rig, const RectificationOptions& o,
                            const std::string& file) {
  const auto* pl = dynamic_cast<const camera::PinholeModel*>(rig.left.model.get());
  const auto* pr = dynamic_cast<const camera::PinholeModel*>(rig.right.model.get());
  if (!pl || !pr) {
    throw InputError("rectification 'opencv' needs pinhole cameras (use 'generic' for " +
                         rig.left.model->kind() + ")",
                     file);
  }
  RectifiedRig r;
  r.method = "opencv";
  r.size = cv::Size(pl->width(), pl->height());
  // OpenCV's (R, T): X_right = R X_left + T.
  const Eigen::Isometry3d T_right_left = rig.right.T_rover_camera.inverse() * rig.left.T_rover_camera;
  const cv::Mat R = to_cv(T_right_left.linear());
  const cv::Mat T = (cv::Mat_<double>(3, 1) << T_right_left.translation().x(),
                     T_right_left.translation().y(), T_right_left.translation().z());
  const cv::Mat K1 = to_cv(pl->K()), K2 = to_cv(pr->K());
  const cv::Mat D1(pl->distortion(), true), D2(pr->distortion(), true);
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K1, D1, K2, D2, r.size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY,
                    o.alpha, r.size);
  r.f_px = P1.at<double>(0, 0);
  r.cx_px = P1.at<double>(0, 2);
  r.cy_px = P1.at<double>(1, 2);
  r.baseline_m = -P2.at<double>(0, 3) / r.f_px;
  r.T_rover_rect = rig.left.T_rover_camera;
  r.T_rover_rect.linear() = rig.left.T_rover_camera.linear() * from_cv(R1).transpose();
  cv::Mat lx, ly, rx, ry;
  cv::initUndistortRectifyMap(K1, D1, R1, P1, r.size, CV_32FC1, lx, ly);
  cv::initUndistortRectifyMap(K2, D2, R2, P2, r.size, CV_32FC1, rx, ry);
  finish_maps(r, lx, ly, rx, ry);
  return r;
}

RectifiedRig rectify_generic(const camera::StereoRig& rig, const RectificationOptions& o) {
  RectifiedRig r;
  r.method = "generic";
  r.size = cv::Size(rig.left.model->width(), rig.left.model->height());
  const Eigen::Vector3d c_l = rig.left.T_rover_camera.translation();
  const Eigen::Vector3d c_r = rig.right.T_rover_camera.translation();
  const Eigen::Vector3d x_hat = (c_r - c_l).normalized();
  const Eigen::Vector3d a_sum = rig.left.T_rover_camera.linear().col(2) + rig.right.T_rover_camera.linear().col(2);
  const Eigen::Vector3d a_hat = (a_sum - a_sum.dot(x_hat) * x_hat).normalized();
  const Eigen::Vector3d y_hat = a_hat.cross(x_hat);
  Eigen::Matrix3d R_rover_rect;
  R_rover_rect << x_hat, y_hat, a_hat;
  r.baseline_m = (c_r - c_l).norm();
  r.f_px = o.rectify_scale * std::min(central_focal_px(*rig.left.model), central_focal_px(*rig.right.model));
  r.cx_px = 0.5 * (r.size.width - 1);
  r.cy_px = 0.5 * (r.size.height - 1);
  r.T_rover_rect = Eigen::Isometry3d::Identity();
  r.T_rover_rect.linear() = R_rover_rect;
  r.T_rover_rect.translation() = c_l;
  cv::Mat maps[2][2];
  const camera::RigCamera* cams[2] = {&rig.left, &rig.right};
  for (int k = 0; k < 2; ++k) {
    maps[k][0].create(r.size, CV_32FC1);
    maps[k][1].create(r.size, CV_32FC1);
    const Eigen::Matrix3d R_cam_rect = cams[k]->T_rover_camera.linear().transpose() * R_rover_rect;
    for (int v = 0; v < r.size.height; ++v) {
      float* mx = maps[k][0].ptr<float>(v);
      float* my = maps[k][1].ptr<float>(v);
      for (int u = 0; u < r.size.width; ++u) {
        // The rectified ray from this camera's own centre (a central model: any point on it).
        const Eigen::Vector3d ray((u - r.cx_px) / r.f_px, (v - r.cy_px) / r.f_px, 1.0);
        Eigen::Vector2d px;
        if (cams[k]->model->project(R_cam_rect * ray, px) && cams[k]->model->in_image(px)) {
          mx[u] = static_cast<float>(px.x());
          my[u] = static_cast<float>(px.y());
        } else {
          mx[u] = my[u] = -1e6f;  // outside: the mask and the border constant take it
        }
      }
    }
  }
  finish_maps(r, maps[0][0], maps[0][1], maps[1][0], maps[1][1]);
  return r;
}

}  // namespace

void RectificationOptions::check() const {
  if (method != "auto" && method != "opencv" && method != "generic") {
    throw InputError("method must be auto, opencv or generic, not '" + method + "'");
  }
  if (!(alpha >= -1.0 && alpha <= 1.0)) throw InputError("alpha must be in [-1, 1]");
  if (!(rectify_scale > 0.0 && rectify_scale <= 2.0)) throw InputError("rectify_scale must be in (0, 2]");
}

RectifiedRig build_rectification(const camera::StereoRig& rig, const RectificationOptions& o,
                                 const std::string& file) {
  o.check();
  if (rig.left.model->width() != rig.right.model->width() ||
      rig.left.model->height() != rig.right.model->height()) {
    throw InputError("the rig's cameras differ in image size", file);
  }
  // The right camera must lie along +x of the left optical frame (methods.md §1.1).
  const Eigen::Vector3d b_left = rig.T_left_right().translation();
  if (!(b_left.x() > 0.0) || std::abs(b_left.x()) < 2.0 * std::hypot(b_left.y(), b_left.z())) {
    throw InputError("the right camera is not along +x of the left camera's optical frame "
                     "(left and right swapped, or a vertical rig?)",
                     file);
  }
  const bool pinhole = rig.left.model->kind() == "pinhole" && rig.right.model->kind() == "pinhole";
  const std::string method = o.method == "auto" ? (pinhole ? "opencv" : "generic") : o.method;
  return method == "opencv" ? rectify_opencv(rig, o, file) : rectify_generic(rig, o);
}

void check_image_size(const camera::StereoRig& rig, cv::Size size, const std::string& image_name) {
  const int w = rig.left.model->width(), h = rig.left.model->height();
  if (w != rig.right.model->width() || h != rig.right.model->height()) return;
  if (size.width != w || size.height != h) {
    throw InputError("image is " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                         " but the rig's cameras are " + std::to_string(w) + "x" +
                         std::to_string(h),
                     image_name);
  }
}

RectifiedRig from_rectified(cv::Size size, double f_px, double baseline_m, double doffs_px,
                            double cx_px, double cy_px) {
  // Each message starts with the parameter it is about (a tool names its option).
  if (!(f_px > 0.0) || !std::isfinite(f_px)) throw InputError("f_px must be finite and > 0 px");
  if (!(baseline_m > 0.0) || !std::isfinite(baseline_m))
    throw InputError("baseline_m must be finite and > 0 m");
  // The offset is the principal points' difference (cx_right - cx_left): both lie on the
  // image, so |doffs| < width. Beyond, z = f b / (d + doffs) collapses every point onto the
  // camera centre (1e308: all at the origin, sigma 0).
  if (!(std::abs(doffs_px) < size.width)) {
    throw InputError("doffs_px must be finite and in (-" + std::to_string(size.width) + ", " +
                     std::to_string(size.width) + ") px (less than the image width)");
  }
  RectifiedRig r;
  r.method = "rectified";
  r.size = size;
  r.f_px = f_px;
  r.baseline_m = baseline_m;
  r.disparity_offset_px = doffs_px;
  r.cx_px = cx_px >= 0.0 ? cx_px : 0.5 * (size.width - 1);
  r.cy_px = cy_px >= 0.0 ? cy_px : 0.5 * (size.height - 1);
  r.valid_left = cv::Mat(size, CV_8UC1, cv::Scalar(255));
  r.valid_right = r.valid_left;
  return r;
}

void rectify_pair(const RectifiedRig& rig, const cv::Mat& left, const cv::Mat& right,
                  cv::Mat& left_rect, cv::Mat& right_rect, const std::string& left_name,
                  const std::string& right_name) {
  const auto check = [&](const cv::Mat& m, const std::string& name) {
    if (m.size() != rig.size) {
      throw InputError("image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                           " but the rig's cameras are " + std::to_string(rig.size.width) + "x" +
                           std::to_string(rig.size.height),
                       name);
    }
  };
  check(left, left_name);
  check(right, right_name);
  if (!rig.needs_remap()) {
    left_rect = left;
    right_rect = right;
    return;
  }
  cv::remap(left, left_rect, rig.map_left1, rig.map_left2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(right, right_rect, rig.map_right1, rig.map_right2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

cv::Mat ground_disparity(const RectifiedRig& rig, double ground_z_m) {
  ROVERKIT_ASSERT(rig.method != "rectified", "ground_disparity needs a rig with a rover frame");
  cv::Mat d(rig.size, CV_32FC1);
  const Eigen::Matrix3d R = rig.T_rover_rect.linear();
  const double h = rig.T_rover_rect.translation().z() - ground_z_m;  // camera height above it
  const double fb = rig.f_px * rig.baseline_m;
  for (int v = 0; v < rig.size.height; ++v) {
    float* row = d.ptr<float>(v);
    const std::uint8_t* valid = rig.valid_left.ptr<std::uint8_t>(v);
    for (int u = 0; u < rig.size.width; ++u) {
      // The ray through (u, v) with unit depth in the rectified frame: depth to the ground.
      const double dz = (R * Eigen::Vector3d((u - rig.cx_px) / rig.f_px, (v - rig.cy_px) / rig.f_px, 1.0)).z();
      row[u] = (valid[u] && dz < 0.0) ? static_cast<float>(fb / (h / -dz))
                                       : std::numeric_limits<float>::infinity();
    }
  }
  return d;
}

int ground_num_disparities(const RectifiedRig& rig) {
  const cv::Mat d = ground_disparity(rig);
  std::vector<float> v;
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c)
      if (std::isfinite(d.at<float>(r, c))) v.push_back(d.at<float>(r, c));
  const int cap = std::max(16, (rig.size.width / 2) / 16 * 16);
  if (v.empty()) return 16;
  const std::size_t k = static_cast<std::size_t>(0.995 * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  const int need = static_cast<int>(std::ceil(static_cast<double>(v[k]) / 16.0)) * 16;
  return std::clamp(need, 16, cap);
}

Eigen::Vector4d project_rectified(const RectifiedRig& rig, const Eigen::Vector3d& p_rover) {
  const Eigen::Vector3d p = rig.T_rover_rect.inverse() * p_rover;
  const double u_l = rig.cx_px + rig.f_px * p.x() / p.z();
  const double v = rig.cy_px + rig.f_px * p.y() / p.z();
  const double u_r = u_l - rig.f_px * rig.baseline_m / p.z();
  return Eigen::Vector4d(u_l, v, u_r, p.z());
}

}  // namespace roverkit::stereo
