// Registration benchmark of issue 5 (methods.md 2.6, "PCL protocol"): bun045 (moving) onto
// bun000 (fixed), roverkit's register_paper beside PCL's anchors in the same process, single
// thread, from the same start: PCL IterativeClosestPoint (point-to-point),
// IterativeClosestPointWithNormals (point-to-plane, normals from NormalEstimation with 10
// nearest neighbours, in the time) and GeneralizedIterativeClosestPoint. A plain program that
// prints tables; it never asserts on time.
//   bench_registration [full] [roverkit] [synthetic] [repeat=K]
//     full: add the full-resolution rows, 3 seeds; PCL takes 0.5-10 s a run there. roverkit: only
//     roverkit's default mode in the bunny tables. synthetic: only the synthetic scaling rows.
//     floor: only the floor table: what the anchor's time is made of, and what the least work a
//     point-to-surface method must do costs here (one k-NN query per fixed point for its local
//     surface, one nearest-point query per moving point per step) beside 1/10 of the anchor.
//     repeat=K (default 3): roverkit's two rows and PCL point-to-plane run K times per seed and
//     keep the fastest; the seeds run in the outer loop, every method for each in turn.
//     Other arguments, e.g. --benchmark_*, are ignored.
// Scaling: roverkit default against N, on the bunny (voxelised, up to its 40k points) and on a
// synthetic 1 m x 1 m terrain from 1k to 200k points per cloud (200k also at 2 threads).
//
// Start: the ground truth T_bun000_bun045 perturbed by 10 deg about a random axis through the
// fixed cloud's centroid, then a translation of 1 cm (or 10 cm) in a random direction; seeded
// std::mt19937_64 with portable draws (53-bit uniforms, no std:: distributions). Times include
// set-up (trees, fans, normals, covariances), not the reading or the PCL cloud copies.
// Errors: the angle of R_est R_gt^T [deg] and |t_est - t_gt| [mm] (at the moving frame's
// origin, 11 cm from the bunny: PCL's protocol). Success per methods.md: < 1 deg and < 2 mm; the
// issue's target: <= 0.10 deg and <= 0.1 mm. The bunny tables add `disp mm`, the rms over the
// moving scan's points of |T_est p - T_gt p|: how far the registered scan lies from where the
// reference puts it. The origin's error mixes the rotation error with where its axis passes (at
// full resolution PCL point-to-plane has 0.043 mm there but 0.115 mm over the scan).

#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nanoflann.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "roverkit/core/range_map.hpp"
#include "roverkit/io/range_map_io.hpp"
#include "roverkit/registration/icp.hpp"
#include "roverkit/sim/seeded_random.hpp"
#include "roverkit/stereo/triangulation.hpp"
#include "synthetic_terrain.hpp"

namespace {

using namespace roverkit;
using Clock = std::chrono::steady_clock;

const std::string kBunny = std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/";

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Eigen::Isometry3d read_transform(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> m(r, c))) throw std::runtime_error("cannot read 4x4 from " + path);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = m;
  return T;
}

using roverkit::sim::random_unit;  // portable draws (sim/seeded_random)
using roverkit::sim::uniform01;

struct Errors {
  double rot_deg;
  double trans_mm;
  double disp_mm = NAN;  ///< rms |T_est p - T_gt p| over the moving points p (when given)
};

Errors errors(const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt,
              const RangeMap* moving = nullptr) {
  const Eigen::AngleAxisd aa(est.linear() * gt.linear().transpose());
  Errors e{std::abs(aa.angle()) * 180.0 / M_PI,
           (est.translation() - gt.translation()).norm() * 1e3};
  if (moving != nullptr && moving->size() > 0) {
    double sum2 = 0.0;
    for (Eigen::Index i = 0; i < moving->points.cols(); ++i) {
      const Eigen::Vector3d p = moving->points.col(i).cast<double>();
      sum2 += (est * p - gt * p).squaredNorm();
    }
    e.disp_mm = std::sqrt(sum2 / static_cast<double>(moving->points.cols())) * 1e3;
  }
  return e;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const RangeMap& m) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->resize(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    const auto p = m.points.col(static_cast<Eigen::Index>(i));
    (*c)[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  c->width = static_cast<std::uint32_t>(m.size());
  c->height = 1;
  c->is_dense = true;
  return c;
}

struct Pair {
  RangeMap fixed, moving;
  pcl::PointCloud<pcl::PointXYZ>::Ptr fixed_pcl, moving_pcl;
  pcl::PointCloud<pcl::PointXYZ>::Ptr fixed_pcl_x10, moving_pcl_x10;  ///< Scaled by 10.
};

pcl::PointCloud<pcl::PointXYZ>::Ptr scaled(const RangeMap& m, float s) {
  RangeMap c = m;
  c.points *= s;
  return to_pcl(c);
}

Pair make_pair(const RangeMap& fixed, const RangeMap& moving) {
  return {fixed, moving, to_pcl(fixed), to_pcl(moving), scaled(fixed, 10.0f), scaled(moving, 10.0f)};
}

int g_last_iterations = 0, g_last_levels = 0;

struct Run {
  double seconds;
  Errors err;
  int iterations = 0;  ///< roverkit default: steps over all levels
  int levels = 0;
};

// kPclGicpX10: GICP on both clouds scaled by 10 (gate too; the translation scaled back), since
// its BFGS tolerances are absolute and tuned for metre-scale scenes, not the bunny's millimetres.
// kRoverkitScan: the default mode with data/configs/register-scan.yaml's two values (dense laser
// scans without sigma): robust-scale floor 2 mm, gates of 8 voxels.
enum class Method {
  kRoverkit,
  kRoverkitScan,
  kRoverkitPaper,
  kPclPoint,
  kPclPlane,
  kPclGicp,
  kPclGicpX10
};
const char* method_name(Method m) {
  switch (m) {
    case Method::kRoverkit: return "roverkit default";
    case Method::kRoverkitScan:
      return "roverkit scan config";
    case Method::kRoverkitPaper: return "roverkit paper";
    case Method::kPclPoint: return "PCL point-to-point";
    case Method::kPclPlane: return "PCL point-to-plane";
    case Method::kPclGicp: return "PCL GICP";
    case Method::kPclGicpX10: return "PCL GICP (x10)";
  }
  return "?";
}

template <typename Reg>
void pcl_common(Reg& reg, double gate_m) {
  reg.setMaxCorrespondenceDistance(gate_m);
  reg.setMaximumIterations(100);
  reg.setTransformationEpsilon(1e-10);
  reg.setEuclideanFitnessEpsilon(1e-12);
}

Eigen::Isometry3d to_iso(const Eigen::Matrix4f& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = m.cast<double>();
  return T;
}

pcl::PointCloud<pcl::PointNormal>::Ptr with_normals(
    const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setKSearch(10);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr out(new pcl::PointCloud<pcl::PointNormal>);
  pcl::concatenateFields(*cloud, normals, *out);
  // Points whose normal could not be estimated would poison the LLS; drop them.
  pcl::PointCloud<pcl::PointNormal>::Ptr clean(new pcl::PointCloud<pcl::PointNormal>);
  clean->reserve(out->size());
  for (const auto& p : *out)
    if (std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z))
      clean->push_back(p);
  return clean;
}

/// PCL point-to-plane ICP of `src` onto `tgt` (normals given) from `guess`, the bench's stops.
Eigen::Isometry3d align_pcl_plane(const pcl::PointCloud<pcl::PointNormal>::Ptr& src,
                                  const pcl::PointCloud<pcl::PointNormal>::Ptr& tgt,
                                  const Eigen::Matrix4f& guess, double gate_m) {
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  pcl_common(icp, gate_m);
  icp.setInputSource(src);
  icp.setInputTarget(tgt);
  pcl::PointCloud<pcl::PointNormal> out;
  icp.align(out, guess);
  return to_iso(icp.getFinalTransformation());
}

Run run_one(Method method, const Pair& pair, const Eigen::Isometry3d& T_init,
            const Eigen::Isometry3d& T_gt, double gate_m) {
  const Eigen::Matrix4f guess = T_init.matrix().cast<float>();
  Eigen::Isometry3d est = Eigen::Isometry3d::Identity();
  const auto t0 = Clock::now();
  switch (method) {
    case Method::kRoverkit: {
      // The default mode as shipped: its gates come from the pyramid, not from gate_m.
      const auto r = registration::register_maps(pair.fixed, pair.moving, T_init);
      est = r.T_fixed_moving;
      g_last_iterations = r.total_iterations;
      g_last_levels = r.levels;
      break;
    }
    case Method::kRoverkitScan: {
      registration::RegistrationOptions o;
      o.noise_m = 0.002;    // data/configs/register-scan.yaml: noise
      o.gate_factor = 8.0;  // ... and gate_factor
      const auto r = registration::register_maps(pair.fixed, pair.moving, T_init, o);
      est = r.T_fixed_moving;
      break;
    }
    case Method::kRoverkitPaper: {
      registration::RegistrationOptions o;
      o.mode = "paper";
      o.gate_m = gate_m;
      o.stop_rotation_deg = 0.001;
      o.stop_translation_m = 1e-6;
      o.max_iterations = 100;
      est = registration::register_paper(pair.fixed, pair.moving, T_init, o).T_fixed_moving;
      break;
    }
    case Method::kPclPoint: {
      pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
      pcl_common(icp, gate_m);
      icp.setInputSource(pair.moving_pcl);
      icp.setInputTarget(pair.fixed_pcl);
      pcl::PointCloud<pcl::PointXYZ> out;
      icp.align(out, guess);
      est = to_iso(icp.getFinalTransformation());
      break;
    }
    case Method::kPclPlane:
      est = align_pcl_plane(with_normals(pair.moving_pcl), with_normals(pair.fixed_pcl), guess,
                            gate_m);
      break;
    case Method::kPclGicp: {
      pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
      pcl_common(gicp, gate_m);
      gicp.setInputSource(pair.moving_pcl);
      gicp.setInputTarget(pair.fixed_pcl);
      pcl::PointCloud<pcl::PointXYZ> out;
      gicp.align(out, guess);
      est = to_iso(gicp.getFinalTransformation());
      break;
    }
    case Method::kPclGicpX10: {
      Eigen::Matrix4f g10 = guess;
      g10.block<3, 1>(0, 3) *= 10.0f;
      pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
      pcl_common(gicp, 10.0 * gate_m);
      gicp.setInputSource(pair.moving_pcl_x10);
      gicp.setInputTarget(pair.fixed_pcl_x10);
      pcl::PointCloud<pcl::PointXYZ> out;
      gicp.align(out, g10);
      est = to_iso(gicp.getFinalTransformation());
      est.translation() /= 10.0;
      break;
    }
  }
  const double seconds = seconds_since(t0);
  return {seconds, errors(est, T_gt, &pair.moving), g_last_iterations, g_last_levels};
}

/// The start of seed s: T_gt perturbed by angle_deg about a random axis through `pivot` (the
/// fixed cloud's centroid), then by trans_m in a random direction.
Eigen::Isometry3d perturbed_start(const Eigen::Isometry3d& T_gt, const Eigen::Vector3d& pivot,
                                  double angle_deg, double trans_m, unsigned seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d axis = random_unit(rng);
  const Eigen::Vector3d dir = random_unit(rng);
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis).toRotationMatrix();
  D.translation() = pivot - D.linear() * pivot + trans_m * dir;
  return D * T_gt;
}

Eigen::Vector3d centroid(const RangeMap& m) {
  return m.points.cast<double>().rowwise().mean();
}

bool g_roverkit_only = false;  ///< `roverkit`: only roverkit's default mode (while tuning).
/// `repeat=K`: runs of roverkit (default, scan config) and PCL point-to-plane per seed, the
/// fastest kept (their ratio is the target; the other methods run once).
int g_repeats = 3;

struct Summary {
  double t_med_s = NAN;
};

/// "better" / "equal" / "worse" for a median error of roverkit against PCL's: equal within 10 %
/// of the larger (or both under 1e-3, deg or mm), since medians over a few seeds are noisy.
const char* verdict(double rk, double pcl) {
  if (std::max(rk, pcl) < 1e-3 || std::abs(rk - pcl) <= 0.1 * std::max(rk, pcl)) return "equal";
  return rk < pcl ? "better" : "worse";
}

/// The "roverkit default vs PCL" lines at the end of a bunny table: PCL point-to-plane's median
/// time over roverkit default's, and whether roverkit's median errors are equal or better: the
/// rotation with the translation at the origin (PCL's protocol), and the rotation with the rms
/// displacement over the moving scan.
void summary_vs_pcl(const char* name, double t_rk, double t_plane, double rot_rk, double rot_plane,
                    double tr_rk, double tr_plane, double disp_rk, double disp_plane, int ok_rk,
                    int ok_plane, int seeds) {
  const char* vr = verdict(rot_rk, rot_plane);
  const char* vt = verdict(tr_rk, tr_plane);
  const char* vd = verdict(disp_rk, disp_plane);
  const bool equal_or_better = std::strcmp(vr, "worse") != 0 && std::strcmp(vt, "worse") != 0;
  const bool scan_equal_or_better = std::strcmp(vr, "worse") != 0 && std::strcmp(vd, "worse") != 0;
  std::printf(
      "-- %s vs PCL point-to-plane: time ratio PCL / roverkit %.1fx "
      "(%.1f / %.1f ms)\n",
      name, t_plane / t_rk, t_plane * 1e3, t_rk * 1e3);
  std::printf("   median rot %.3f vs %.3f deg (%s), trans %.3f vs %.3f mm (%s), ok .1/.1 %d vs "
              "%d of %d: roverkit error %s\n",
              rot_rk, rot_plane, vr, tr_rk, tr_plane, vt, ok_rk, ok_plane, seeds,
              equal_or_better ? "equal or better" : "WORSE");
  std::printf("   median disp %.3f vs %.3f mm (%s): over the moving scan roverkit error %s\n",
              disp_rk, disp_plane, vd, scan_equal_or_better ? "equal or better" : "WORSE");
}

/// One block of rows: every method over `seeds` seeds from the same starts.
void table(const char* title, const Pair& pair, const Eigen::Isometry3d& T_gt, double angle_deg,
           double trans_m, double gate_m, int seeds) {
  std::printf("\n== %s: fixed %zu / moving %zu points, start %.0f deg + %.0f mm, gate %.0f mm, "
              "%d seeds\n",
              title, pair.fixed.size(), pair.moving.size(), angle_deg, trans_m * 1e3, gate_m * 1e3,
              seeds);
  if (g_repeats > 1)
    std::printf(
        "(median over seeds; roverkit's rows and PCL point-to-plane: the fastest of %d runs "
        "per seed)\n",
        g_repeats);
  std::printf("%-20s %12s %10s %10s %10s %10s %10s %12s\n", "method", "median ms", "rot deg",
              "trans mm", "disp mm", "max rot", "ok <1/2", "ok .1/.1");
  const Eigen::Vector3d pivot = centroid(pair.fixed);
  std::vector<Eigen::Isometry3d> starts;
  for (int s = 0; s < seeds; ++s)
    starts.push_back(perturbed_start(T_gt, pivot, angle_deg, trans_m, static_cast<unsigned>(s + 1)));
  struct Stats {
    double t_med = NAN, rot = NAN, trans = NAN, disp = NAN, max_rot = NAN;
    int ok = 0, ok_target = 0;
  } rk, scan, plane;
  std::vector<Method> methods = {Method::kRoverkit, Method::kRoverkitScan};
  if (!g_roverkit_only)
    methods.insert(methods.end(), {Method::kRoverkitPaper, Method::kPclPoint, Method::kPclPlane,
                                   Method::kPclGicp, Method::kPclGicpX10});
  // Seeds outer, methods inner: a change of the machine's load during the table slows every
  // method alike. The compared methods run g_repeats times per seed and keep the fastest run
  // (the noise of a shared machine only ever slows a run); their results are deterministic.
  struct Column {
    std::vector<double> ts, rs, tr, ds, its;
    int ok = 0, ok_target = 0, levels = 0;
  };
  std::vector<Column> columns(methods.size());
  for (const auto& T_init : starts) {
    for (std::size_t k = 0; k < methods.size(); ++k) {
      const Method m = methods[k];
      const bool compared =
          m == Method::kRoverkit || m == Method::kRoverkitScan || m == Method::kPclPlane;
      Run r = run_one(m, pair, T_init, T_gt, gate_m);
      for (int rep = 1; compared && rep < g_repeats; ++rep)
        r.seconds = std::min(r.seconds, run_one(m, pair, T_init, T_gt, gate_m).seconds);
      Column& c = columns[k];
      c.ts.push_back(r.seconds);
      c.rs.push_back(r.err.rot_deg);
      c.tr.push_back(r.err.trans_mm);
      c.ds.push_back(r.err.disp_mm);
      c.its.push_back(r.iterations);
      c.levels = r.levels;
      if (r.err.rot_deg < 1.0 && r.err.trans_mm < 2.0) ++c.ok;
      if (r.err.rot_deg <= 0.10 && r.err.trans_mm <= 0.1) ++c.ok_target;
    }
  }
  for (std::size_t k = 0; k < methods.size(); ++k) {
    const Method m = methods[k];
    const Column& c = columns[k];
    const std::vector<double>&ts = c.ts, &rs = c.rs, &tr = c.tr, &its = c.its;
    const int ok = c.ok, ok_target = c.ok_target, levels = c.levels;
    const double t_med = median(ts);
    const Stats st{
        t_med, median(rs), median(tr), median(c.ds), *std::max_element(rs.begin(), rs.end()),
        ok,    ok_target};
    if (m == Method::kRoverkit) rk = st;
    if (m == Method::kRoverkitScan) scan = st;
    if (m == Method::kPclPlane) plane = st;
    std::printf("%-20s %12.1f %10.3f %10.3f %10.3f %10.3f %7d/%-2d %9d/%-2d\n", method_name(m),
                t_med * 1e3, median(rs), median(tr), median(c.ds),
                *std::max_element(rs.begin(), rs.end()), ok, seeds, ok_target, seeds);
    if (m == Method::kRoverkit)
      std::printf("  (roverkit default: %d levels, median %.0f steps over all levels)\n", levels, median(its));
    std::fflush(stdout);
  }
  if (!g_roverkit_only) {
    summary_vs_pcl("roverkit default", rk.t_med, plane.t_med, rk.rot, plane.rot, rk.trans,
                   plane.trans, rk.disp, plane.disp, rk.ok_target, plane.ok_target, seeds);
    summary_vs_pcl("roverkit scan config", scan.t_med, plane.t_med, scan.rot, plane.rot, scan.trans,
                   plane.trans, scan.disp, plane.disp, scan.ok_target, plane.ok_target, seeds);
  }
}

/// The voxel size whose downsampled `m` has about `target` points (bisection on a log scale).
double voxel_for(const RangeMap& m, std::size_t target) {
  double lo = 1e-4, hi = 0.05;  // [m]: many points at lo, few at hi
  for (int i = 0; i < 20; ++i) {
    const double mid = std::sqrt(lo * hi);
    if (stereo::voxel_downsample(m, mid).size() > target) lo = mid; else hi = mid;
  }
  return std::sqrt(lo * hi);
}

void scaling(const RangeMap& fixed, const RangeMap& moving, const Eigen::Isometry3d& T_gt,
             int seeds) {
  std::printf("\n== roverkit scaling (10 deg + 10 mm, gate 5 mm, %d seeds; voxel on both clouds)\n",
              seeds);
  std::printf("%10s %10s %10s %12s %10s %10s %16s\n", "voxel mm", "N fixed", "N moving",
              "median ms", "rot deg", "trans mm", "t/(NlogN) norm");
  double ref = NAN;
  for (std::size_t target : {1000u, 4000u, 16000u, 0u}) {
    double voxel = 0.0;
    Pair pair;
    if (target == 0) {
      pair = make_pair(fixed, moving);
    } else {
      voxel = voxel_for(moving, target);
      pair = make_pair(stereo::voxel_downsample(fixed, voxel), stereo::voxel_downsample(moving, voxel));
    }
    const Eigen::Vector3d pivot = centroid(pair.fixed);
    std::vector<double> ts, rs, tr;
    for (int s = 0; s < seeds; ++s) {
      const auto T_init = perturbed_start(T_gt, pivot, 10.0, 0.01, static_cast<unsigned>(s + 1));
      const Run r = run_one(Method::kRoverkit, pair, T_init, T_gt, 0.005);
      ts.push_back(r.seconds);
      rs.push_back(r.err.rot_deg);
      tr.push_back(r.err.trans_mm);
    }
    const double n = 0.5 * static_cast<double>(pair.fixed.size() + pair.moving.size());
    const double t = median(ts);
    const double norm = t / (n * std::log(n));
    if (std::isnan(ref)) ref = norm;
    std::printf("%10.3f %10zu %10zu %12.1f %10.3f %10.3f %16.2f\n", voxel * 1e3, pair.fixed.size(),
                pair.moving.size(), t * 1e3, median(rs), median(tr), norm / ref);
    std::fflush(stdout);
  }
  std::printf("(voxel 0: full resolution; N = mean of the two counts; normalised to the first row)\n");
}

// --- synthetic scene for scaling beyond the bunny's 40k points -------------------------------

// terrain_height, sample_terrain and synthetic_pair: tests/support/synthetic_terrain.hpp (shared
// with the registration unit tests).
using test::synthetic_pair;
using test::SyntheticPair;

double max_abs_diff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

/// register_maps (default options but `threads`) against N on the synthetic terrain: seed s
/// gives the clouds, T_gt and the start (T_gt perturbed by 10 deg about a random axis through
/// the fixed centroid + 1 cm). N = 200k is also run at 2 threads (identical result expected).
void synthetic_scaling(int seeds) {
  std::printf("\n== roverkit scaling, synthetic terrain 1 m x 1 m (3 sines + 4 bumps), N fixed = N "
              "moving (independent samples), 0.5 mm noise, true motion 5 cm / 5 deg, start 10 deg + "
              "10 mm off it, default options, %d seeds (scene and start per seed)\n",
              seeds);
  std::printf("%8s %8s %12s %10s %10s %10s %6s %8s %8s %16s %14s\n", "N", "threads", "median ms",
              "rot deg", "trans mm", "max rot", "conv", "steps", "levels", "t/(NlogN) norm",
              "per-step norm");
  double ref = NAN, ref_step = NAN;
  const std::vector<std::size_t> ns = {1000, 2000, 5000, 10000, 20000, 50000, 100000, 200000};
  for (std::size_t n : ns) {
    const bool last = n == ns.back();
    std::vector<double> t1, t2, rs, tr, steps;
    int conv = 0, levels = 0;
    double max_dT = 0.0;
    for (int s = 0; s < seeds; ++s) {
      const SyntheticPair sp = synthetic_pair(n, static_cast<unsigned>(s + 1));
      const Eigen::Isometry3d T_init = perturbed_start(sp.T_gt, centroid(sp.fixed), 10.0, 0.01,
                                                       static_cast<unsigned>(s + 1));
      registration::RegistrationOptions o;
      o.threads = 1;
      auto t0 = Clock::now();
      const auto r = registration::register_maps(sp.fixed, sp.moving, T_init, o);
      t1.push_back(seconds_since(t0));
      const Errors e = errors(r.T_fixed_moving, sp.T_gt);
      rs.push_back(e.rot_deg);
      tr.push_back(e.trans_mm);
      steps.push_back(r.total_iterations);
      levels = r.levels;
      if (r.converged) ++conv;
      else
        std::printf("  (N %zu, seed %d: not converged: %s; %zu inliers)\n", n, s + 1,
                    r.failure.c_str(), r.inliers);
      if (last) {
        o.threads = 2;
        t0 = Clock::now();
        const auto r2 = registration::register_maps(sp.fixed, sp.moving, T_init, o);
        t2.push_back(seconds_since(t0));
        max_dT = std::max(max_dT, max_abs_diff(r.T_fixed_moving, r2.T_fixed_moving));
      }
    }
    const double nd = static_cast<double>(n);
    const double t = median(t1);
    const double norm = t / (nd * std::log(nd));
    const double norm_step = norm / median(steps);
    if (std::isnan(ref)) ref = norm;
    if (std::isnan(ref_step)) ref_step = norm_step;
    std::printf("%8zu %8d %12.1f %10.4f %10.4f %10.4f %4d/%-1d %8.0f %8d %16.2f %14.2f\n", n, 1,
                t * 1e3, median(rs), median(tr), *std::max_element(rs.begin(), rs.end()), conv,
                seeds, median(steps), levels, norm / ref, norm_step / ref_step);
    if (last)
      std::printf("%8zu %8d %12.1f %43s speed-up %.2fx, max |dT| 1 vs 2 threads %.1e\n", n, 2,
                  median(t2) * 1e3, "", t / median(t2), max_dT);
    std::fflush(stdout);
  }
  std::printf("(errors against T_gt: angle of R_est R_gt^T, |t_est - t_gt| at the terrain centre; "
              "conv: converged flag; steps: over all levels, median; t/(NlogN) with natural log, "
              "normalised to the first row; per-step: t/(steps NlogN), normalised alike; times "
              "include set-up)\n");
}

// --- the floor: the least work of any point-to-surface registration, beside 1/10 the anchor ---

struct FloorCloud {
  const Eigen::Matrix3Xd* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(pts->cols()); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*pts)(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i));
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*bb*/) const {
    return false;
  }
};
using FloorTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, FloorCloud>,
                                        FloorCloud, 3, std::uint32_t>;

/// Median seconds of `reps` calls of f.
template <class F>
double median_time(int reps, F&& f) {
  std::vector<double> ts;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    f();
    ts.push_back(seconds_since(t0));
  }
  return median(ts);
}

/// One pair's floor rows: PCL point-to-plane's normals and ICP apart (seed 1's start), and with
/// nanoflann (the fastest k-D tree here, roverkit's) the tree, a k-NN query per fixed point
/// (k = 7: the fewest a 6-face fan or PCL's 10-NN normal needs, and roverkit's 11) and one
/// nearest-point pass of the moving points at the reference pose. The floor assumes 3 steps,
/// fewer than either method takes (PCL 5-6, roverkit's finest level 4-5 after its coarse ones).
void floor_table(const char* title, const Pair& pair, const Eigen::Isometry3d& T_gt, int reps) {
  const Eigen::Isometry3d T_init = perturbed_start(T_gt, centroid(pair.fixed), 10.0, 0.01, 1u);
  const Eigen::Matrix4f guess = T_init.matrix().cast<float>();
  const double gate_m = 0.005;  // the bunny tables' gate from this start
  volatile double sink = 0.0;
  const double t_normals = median_time(reps, [&] {
    const auto a = with_normals(pair.moving_pcl);
    const auto b = with_normals(pair.fixed_pcl);
    sink = sink + static_cast<double>(a->size() + b->size());
  });
  const auto src = with_normals(pair.moving_pcl);
  const auto tgt = with_normals(pair.fixed_pcl);
  const double t_icp = median_time(
      reps, [&] { sink = sink + align_pcl_plane(src, tgt, guess, gate_m).translation().x(); });
  std::vector<double> t_rk;  // run_one's own time: the registration alone
  for (int r = 0; r < reps; ++r)
    t_rk.push_back(run_one(Method::kRoverkit, pair, T_init, T_gt, gate_m).seconds);
  const double t_roverkit = median(t_rk);
  const Eigen::Matrix3Xd fixed = pair.fixed.points.cast<double>();
  const Eigen::Matrix3Xd moving = T_gt * pair.moving.points.cast<double>();
  FloorCloud cloud{&fixed};
  const double t_tree = median_time(reps, [&] {
    FloorTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    sink = sink + static_cast<double>(tree.size(tree));
  });
  FloorTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const auto knn_pass = [&](const Eigen::Matrix3Xd& q, std::size_t k) {
    std::vector<std::uint32_t> idx(k);
    std::vector<double> d2(k);
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      const Eigen::Vector3d p = q.col(i);
      tree.knnSearch(p.data(), k, idx.data(), d2.data());
      sink = sink + d2[k - 1];
    }
  };
  const double t_knn7 = median_time(reps, [&] { knn_pass(fixed, 7); });
  const double t_knn11 = median_time(reps, [&] { knn_pass(fixed, 11); });
  const double t_nn = median_time(reps, [&] { knn_pass(moving, 1); });
  const double anchor = t_normals + t_icp;
  const double floor = t_tree + t_knn7 + 3.0 * t_nn;
  std::printf("\n== floor, %s: fixed %zu / moving %zu points, seed 1's start, median of %d runs\n",
              title, pair.fixed.size(), pair.moving.size(), reps);
  std::printf("%-58s %10s\n", "part", "ms");
  std::printf("%-58s %10.2f\n", "PCL point-to-plane: NormalEstimation (10-NN), both clouds",
              t_normals * 1e3);
  std::printf("%-58s %10.2f\n", "PCL point-to-plane: ICP, normals given", t_icp * 1e3);
  std::printf("%-58s %10.2f\n", "PCL point-to-plane: total (the anchor)", anchor * 1e3);
  std::printf("%-58s %10.2f\n", "  1/10 of the anchor (the issue's 10x)", anchor * 1e2);
  std::printf("%-58s %10.2f\n", "roverkit default: total", t_roverkit * 1e3);
  std::printf("%-58s %10.2f\n", "nanoflann: tree on the fixed cloud", t_tree * 1e3);
  std::printf("%-58s %10.2f\n", "nanoflann: 7-NN of every fixed point", t_knn7 * 1e3);
  std::printf("%-58s %10.2f\n", "nanoflann: 11-NN of every fixed point (roverkit's normals)",
              t_knn11 * 1e3);
  std::printf("%-58s %10.2f\n", "nanoflann: 1-NN of every moving point (one step)", t_nn * 1e3);
  std::printf("%-58s %10.2f\n", "floor: tree + 7-NN of the fixed + 3 moving passes", floor * 1e3);
  std::printf("-- floor / (1/10 anchor) %.2f; roverkit / floor %.2f; anchor / roverkit %.1fx\n",
              floor / (anchor * 0.1), t_roverkit / floor, anchor / t_roverkit);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  bool full = false, synthetic_only = false, floor_only = false;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "full") == 0) full = true;
    else if (std::strcmp(argv[i], "roverkit") == 0) g_roverkit_only = true;
    else if (std::strcmp(argv[i], "synthetic") == 0) synthetic_only = true;
    else if (std::strcmp(argv[i], "floor") == 0)
      floor_only = true;
    else if (std::strncmp(argv[i], "repeat=", 7) == 0)
      g_repeats = std::max(1, std::atoi(argv[i] + 7));
  try {
    if (synthetic_only) {
      std::printf("bench_registration synthetic: one thread unless said; times include set-up\n");
      synthetic_scaling(3);
      return 0;
    }
    const RangeMap fixed = io::read_range_map(kBunny + "bun000.ply");
    const RangeMap moving = io::read_range_map(kBunny + "bun045.ply");
    const Eigen::Isometry3d T_gt = read_transform(kBunny + "T_bun000_bun045.txt");
    std::printf("bench_registration: bun045 (%zu) -> bun000 (%zu), GT T_bun000_bun045; one thread; "
                "times include set-up\n",
                moving.size(), fixed.size());
    std::printf("ok <1/2: < 1 deg and < 2 mm (methods.md 2.6); ok .1/.1: <= 0.10 deg and <= 0.1 mm "
                "(issue 5 target)\n");

    const double voxel = 0.003;
    const Pair vox = make_pair(stereo::voxel_downsample(fixed, voxel),
                               stereo::voxel_downsample(moving, voxel));
    if (floor_only) {
      floor_table("3 mm voxel", vox, T_gt, 21);
      floor_table("full resolution", make_pair(fixed, moving), T_gt, 5);
      return 0;
    }
    table("3 mm voxel (roverkit voxel_downsample)", vox, T_gt, 10.0, 0.01, 0.005, 10);
    // methods.md 2.6 runs the 10 cm starts with a 20 mm gate (a 5 mm gate cannot see 10 cm).
    table("3 mm voxel, far start", vox, T_gt, 10.0, 0.10, 0.020, 10);
    scaling(fixed, moving, T_gt, 3);
    synthetic_scaling(3);
    floor_table("3 mm voxel", vox, T_gt, 11);
    if (full) {
      table("full resolution", make_pair(fixed, moving), T_gt, 10.0, 0.01, 0.005, 3);
      floor_table("full resolution", make_pair(fixed, moving), T_gt, 3);
    } else {
      std::printf("\n(full-resolution rows skipped: run `bench_registration full`)\n");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_registration: %s\n", e.what());
    return 1;
  }
  return 0;
}
