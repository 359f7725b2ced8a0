#include "roverkit/sim/target_models.hpp"

#include <cmath>
#include <vector>

namespace roverkit::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

/// A quarter turn about x: a z-axis primitive (cylinder) turned to lie along y. Exact entries, so
/// the wheels' extreme vertices keep exact coordinates.
Eigen::Isometry3d axis_y_at(double x, double y, double z) {
  Eigen::Isometry3d T = at(x, y, z);
  T.linear() << 1.0, 0.0, 0.0,  //
      0.0, 0.0, -1.0,           //
      0.0, 1.0, 0.0;            // z -> y
  return T;
}

/// A quarter turn about y: z-axis primitive along x.
Eigen::Isometry3d axis_x_at(double x, double y, double z) {
  Eigen::Isometry3d T = at(x, y, z);
  T.linear() << 0.0, 0.0, 1.0,  //
      0.0, 1.0, 0.0,            //
      -1.0, 0.0, 0.0;           // z -> x
  return T;
}

// Science rover dimensions (m), body frame.
constexpr double kBodyLength = 0.60, kBodyWidth = 0.40, kBodyHeight = 0.15;
constexpr double kBodyBottom = 0.20;
constexpr double kBodyTop = kBodyBottom + kBodyHeight;  // 0.35
constexpr double kDeckThickness = 0.01;
constexpr double kDeckTop = kBodyTop + kDeckThickness;  // 0.36
constexpr double kWheelRadius = 0.10, kWheelWidth = 0.08, kWheelY = 0.29;
constexpr int kWheelSegments = 24;
constexpr double kWheelX[3] = {0.25, 0.0, -0.25};
constexpr double kCacheX = -0.18, kCacheY = -0.08;
constexpr double kMastX = 0.22, kMastRadius = 0.015;
constexpr double kHeadSize[3] = {0.06, 0.16, 0.06};
constexpr double kHeadTop = 0.90;

// Sample cache (m), cache frame.
constexpr double kCacheSize[3] = {0.10, 0.08, 0.06};
constexpr double kHandleWidth = 0.06, kHandleHeight = 0.03, kHandleBar = 0.01;
constexpr double kHandleSink = 0.002;  // legs reach this far into the lid

}  // namespace

TriangleMesh make_sample_cache() {
  TriangleMesh m;
  m.append(make_box(Eigen::Vector3d(kCacheSize[0], kCacheSize[1], kCacheSize[2]), target_albedo::kCache),
           at(0.0, 0.0, 0.5 * kCacheSize[2]));
  m.append(make_u_handle(kHandleWidth, kHandleHeight + kHandleSink, kHandleBar, 0.006, 3, 8,
                         target_albedo::kHandle),
           at(0.0, 0.0, kCacheSize[2] - kHandleSink));
  return m;
}

Eigen::Isometry3d sample_cache_T_cache_handle() {
  Eigen::Isometry3d T = at(0.0, 0.0, kCacheSize[2] + kHandleHeight - 0.5 * kHandleBar);
  T.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // half turn about x: z down
  return T;
}

ScienceRover make_science_rover() {
  namespace a = target_albedo;
  ScienceRover r;
  TriangleMesh& m = r.mesh;
  m.append(make_box(Eigen::Vector3d(kBodyLength, kBodyWidth, kBodyHeight), a::kBody),
           at(0.0, 0.0, kBodyBottom + 0.5 * kBodyHeight));
  m.append(make_box(Eigen::Vector3d(kBodyLength + 0.04, kBodyWidth + 0.04, kDeckThickness), a::kSolarDeck),
           at(0.0, 0.0, kBodyTop + 0.5 * kDeckThickness));

  // Running gear, mirrored left (+y) and right (-y).
  for (const double side : {1.0, -1.0}) {
    // Rocker beam along the body's side, struts down to the axles, axles into the wheels.
    m.append(make_box(Eigen::Vector3d(0.53, 0.03, 0.04), a::kSuspension), at(0.0, side * 0.215, 0.27));
    for (const double x : kWheelX) {
      m.append(make_box(Eigen::Vector3d(0.03, 0.03, 0.21), a::kSuspension), at(x, side * 0.215, 0.185));
      m.append(make_cylinder(0.015, 0.04, 12, a::kSuspension), axis_y_at(x, side * 0.24, kWheelRadius));
      m.append(make_cylinder(kWheelRadius, kWheelWidth, kWheelSegments, a::kWheel),
               axis_y_at(x, side * kWheelY, kWheelRadius));
    }
  }

  // Mast from inside the deck up to the camera head; two lenses on the head's front face.
  const double head_bottom = kHeadTop - kHeadSize[2];
  const double mast_bottom = kDeckTop - 0.005;
  m.append(make_cylinder(kMastRadius, head_bottom + 0.005 - mast_bottom, 12, a::kMast),
           at(kMastX, 0.0, 0.5 * (mast_bottom + head_bottom + 0.005)));
  m.append(make_box(Eigen::Vector3d(kHeadSize[0], kHeadSize[1], kHeadSize[2]), a::kCameraHead),
           at(kMastX, 0.0, kHeadTop - 0.5 * kHeadSize[2]));
  for (const double y : {0.05, -0.05}) {
    m.append(make_cylinder(0.012, 0.012, 12, a::kLens),
             axis_x_at(kMastX + 0.5 * kHeadSize[0] + 0.004, y, kHeadTop - 0.5 * kHeadSize[2]));
  }
  // Antenna at the rear left: a whip with a small cap.
  m.append(make_cylinder(0.004, 0.30, 8, a::kAntenna), at(-0.24, 0.16, mast_bottom + 0.15));
  m.append(make_cylinder(0.012, 0.01, 8, a::kAntenna), at(-0.24, 0.16, mast_bottom + 0.30));

  // The sample cache on the rear deck.
  r.T_target_cache = at(kCacheX, kCacheY, kDeckTop);
  m.append(make_sample_cache(), r.T_target_cache);
  r.T_target_handle = r.T_target_cache * sample_cache_T_cache_handle();
  return r;
}

TriangleMesh make_lander() {
  namespace a = target_albedo;
  TriangleMesh m;
  // Base: an equilateral triangle (side 1.4 m, corners at 90, 210, 330 deg) with its corners cut
  // 0.2 m along each side; counter-clockwise.
  constexpr double kSide = 1.4, kCut = 0.2, kBaseHeight = 0.42;
  const double circumradius = kSide / std::sqrt(3.0);
  const double inradius = 0.5 * circumradius;
  std::vector<Eigen::Vector2d> corner;
  for (int k = 0; k < 3; ++k) {
    const double ang = 0.5 * kPi + 2.0 * kPi * k / 3.0;
    corner.emplace_back(circumradius * std::cos(ang), circumradius * std::sin(ang));
  }
  std::vector<Eigen::Vector2d> base;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d& p = corner[static_cast<std::size_t>(k)];
    const Eigen::Vector2d& prev = corner[static_cast<std::size_t>((k + 2) % 3)];
    const Eigen::Vector2d& next = corner[static_cast<std::size_t>((k + 1) % 3)];
    base.push_back(p + kCut * (prev - p).normalized());
    base.push_back(p + kCut * (next - p).normalized());
  }
  m.append(make_prism(base, kBaseHeight, a::kLanderBase));

  // Petals: the same cut triangle, hinged on the base's long sides (outward at 150, 270, 30 deg),
  // lying open with the far end on the ground. Petal frame: u along the hinge, v outward, w up.
  constexpr double kPetalThickness = 0.03, kPetalInset = 0.02;  // hinge 2 cm inside the base wall
  const double petal_height = kSide * std::sqrt(3.0) / 2.0;      // of the uncut triangle
  const double cut_v = kCut * std::sqrt(3.0) / 2.0;
  const std::vector<Eigen::Vector2d> petal{{-0.5 * kSide + kCut, 0.0},
                                           {0.5 * kSide - kCut, 0.0},
                                           {0.5 * kSide - 0.5 * kCut, cut_v},
                                           {0.5 * kCut, petal_height - cut_v},
                                           {-0.5 * kCut, petal_height - cut_v},
                                           {-0.5 * kSide + 0.5 * kCut, cut_v}};
  const double petal_length = petal_height - cut_v;
  const TriangleMesh petal_mesh = make_prism(petal, kPetalThickness, a::kLanderPetal);
  const double outward_deg[3] = {150.0, 270.0, 30.0};
  const double tilt_deg[3] = {3.0, 4.0, 5.0};
  for (int k = 0; k < 3; ++k) {
    const double tilt = tilt_deg[k] * kPi / 180.0;
    const double out = outward_deg[k] * kPi / 180.0;
    const double reach = petal_length - kPetalInset;  // from the base wall to the tip
    // Tip's bottom edge on the ground: the hinge's bottom edge is reach * sin(tilt) up.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(Eigen::Vector3d(inradius * std::cos(out), inradius * std::sin(out), reach * std::sin(tilt)));
    T.rotate(Eigen::AngleAxisd(out - 0.5 * kPi, Eigen::Vector3d::UnitZ()));  // v -> outward
    T.rotate(Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitX()));           // far end down
    T.translate(Eigen::Vector3d(0.0, -kPetalInset, 0.0));
    m.append(petal_mesh, T);
  }

  // On the base: an instrument box, the camera mast and head, the high-gain dish, the low-gain
  // antenna; each reaches 1 cm into what it stands on.
  m.append(make_box(Eigen::Vector3d(0.30, 0.25, 0.09), a::kLanderInstrument), at(-0.10, 0.15, kBaseHeight + 0.035));
  m.append(make_cylinder(0.025, 0.55, 12, a::kMast), at(0.10, 0.0, kBaseHeight - 0.01 + 0.275));
  m.append(make_box(Eigen::Vector3d(0.08, 0.20, 0.10), a::kCameraHead), at(0.10, 0.0, 1.0));
  for (const double y : {0.06, -0.06}) {
    m.append(make_cylinder(0.02, 0.02, 12, a::kLens), axis_x_at(0.10 + 0.04 + 0.005, y, 1.0));
  }
  m.append(make_cylinder(0.02, 0.22, 12, a::kLanderInstrument), at(-0.20, -0.18, kBaseHeight - 0.01 + 0.11));
  m.append(make_frustum(0.03, 0.14, 0.05, 16, a::kLanderDish), at(-0.20, -0.18, kBaseHeight + 0.20 + 0.025));
  m.append(make_cylinder(0.006, 0.31, 8, a::kAntenna), at(0.25, 0.22, kBaseHeight - 0.01 + 0.155));
  return m;
}

}  // namespace roverkit::sim
