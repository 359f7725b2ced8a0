#pragma once
/// @file The ground under the simulated rover: height and soil softness at a world position.

namespace roverkit::sim {

/// The ground as rover motion sees it (world frame, z up). sim::Terrain implements it;
/// PlaneGround and FlatGround serve tests.
class GroundModel {
 public:
  virtual ~GroundModel() = default;
  virtual double height(double x_m, double y_m) const = 0;     ///< m
  virtual double soil_slip(double x_m, double y_m) const = 0;  ///< [0, 1]: 0 firm, 1 softest
};

/// z = z0 + dz_dx·x + dz_dy·y, with uniform soil.
class PlaneGround : public GroundModel {
 public:
  explicit PlaneGround(double z0_m = 0.0, double dz_dx = 0.0, double dz_dy = 0.0, double soil = 0.0)
      : z0_m_(z0_m), dz_dx_(dz_dx), dz_dy_(dz_dy), soil_(soil) {}
  double height(double x_m, double y_m) const override {
    return z0_m_ + dz_dx_ * x_m + dz_dy_ * y_m;
  }
  double soil_slip(double, double) const override { return soil_; }

 private:
  double z0_m_, dz_dx_, dz_dy_, soil_;
};

/// Level ground at z = 0 with uniform soil.
class FlatGround : public PlaneGround {
 public:
  explicit FlatGround(double soil = 0.0) : PlaneGround(0.0, 0.0, 0.0, soil) {}
};

}  // namespace roverkit::sim
