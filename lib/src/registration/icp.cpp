// Range-map registration (methods.md 2.1-2.4): the paper's loop and the default mode.
#include "roverkit/registration/icp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "prepared_map_impl.hpp"
#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/ordered_parallel.hpp"
#include "roverkit/core/pose.hpp"
#include "roverkit/registration/dual_quaternion.hpp"
#include "roverkit/registration/point_to_plane.hpp"
#include "roverkit/registration/prepared_map.hpp"
#include "roverkit/registration/robust_kernel.hpp"
#include "roverkit/registration/surface_fans.hpp"
#include "roverkit/registration/voxel_pyramid.hpp"

namespace roverkit::registration {
namespace {

constexpr std::size_t kMinPoints = 100;
constexpr std::size_t kMinLevelPoints = 300;  // a coarser voxel leaving fewer points is not used (bunny far starts: 7/10 at 100, 8/10 at 300, 9/10 at 600 but 2x slower)
constexpr std::size_t kStallWindow = 5;       // steps a limit cycle is watched over
constexpr double kStallFactor = 10.0;         // ... and its bound, x the level's stop threshold
// Levels above the finest stop at this multiple of stop_factor: they only need to hand the next
// level a start inside its gate (bunny 3 mm: 20 -> 17 ms at equal results).
constexpr double kCoarseStopMultiple = 30.0;
constexpr double kBeyondInitialError = 1.5;  // estimates further from T_init than 1.5x the reach fail

using Clock = std::chrono::steady_clock;

void need_points(const SigmaCloud& c, MapInputError::Map map, const char* detail = "",
                 std::size_t duplicates = 0) {
  const char* which = map == MapInputError::Map::kFixed ? "fixed" : "moving";
  if (static_cast<std::size_t>(c.size()) < kMinPoints) {
    throw MapInputError(
        map, std::to_string(c.size()) + " usable points in the " + which + " map" + detail +
                 " (finite, not at the sensor origin" +
                 (duplicates > 0 ? ", " + std::to_string(duplicates) + " exact duplicates dropped"
                                 : std::string()) +
                 "); at least 100 are needed");
  }
  // Points that all lie at one place (a map of one point repeated) have no surface.
  const Eigen::Vector3d lo = c.points.rowwise().minCoeff(), hi = c.points.rowwise().maxCoeff();
  if (!((hi - lo).maxCoeff() > 1e-9 * std::max(1.0, hi.cwiseAbs().maxCoeff()))) {
    throw MapInputError(map, std::string("the ") + which + " map's " + std::to_string(c.size()) +
                                 " usable points all lie at one place");
  }
}

// One level of the pyramid: the fixed cloud's surface and the moving points at voxel v.
struct Level {
  double voxel_m = 0.0;
  double gate_m = 0.0;
  std::shared_ptr<const SurfaceFans> fans;  // shared by levels that differ only in the gate
  bool sigma = false;                       // both maps carry per-point sigma
  std::shared_ptr<const SigmaCloud> fixed;  // the fixed cloud, uncentred: its sigma (sigma only)
  Eigen::Matrix3Xd fixed_rays;              // unit rays from the fixed sensor (sigma only)
  std::shared_ptr<const SigmaCloud> moving;        // moving points (their own frame, uncentred)
  std::shared_ptr<const SurfaceFans> moving_fans;  // their own normals (normals "blended" only)
  std::vector<std::uint32_t> hint;         // per moving point: its last nearest fixed point
  bool widened = false;                    // gate above gate_factor x voxel (the pyramid's top)
  double sampling_var_m2 = 0.0;            // v_0^2 / 12 of the finest level, added to sigma_e^2
};

// The pairs of the moving points under T_c within the gate; order and content do not depend on
// the thread count (each thread fills its own contiguous chunk, joined in order). The pairs that
// boundary_margin drops go to `margin_pairs` (when given) instead of being lost: the degeneracy
// test counts them.
void match_all(Level& level, const Eigen::Isometry3d& T_c, int threads, bool reject_boundary,
               bool boundary_margin, bool face_normals, bool warm, std::vector<PairTerm>& pairs,
               std::vector<PairTerm>* margin_pairs = nullptr) {
  const SigmaCloud& moving = *level.moving;
  if (level.hint.size() != static_cast<std::size_t>(moving.size())) {
    level.hint.assign(static_cast<std::size_t>(moving.size()), 0);
    warm = false;
  }
  const Eigen::Index n = moving.size();
  const bool sigma = level.sigma;
  const double sampling_var = level.sampling_var_m2;
  const auto work = [&](Eigen::Index begin, Eigen::Index end, std::vector<PairTerm>& out,
                        std::vector<PairTerm>* margin_out) {
    out.clear();
    if (margin_out != nullptr) margin_out->clear();
    for (Eigen::Index i = begin; i < end; ++i) {
      const Eigen::Vector3d m = moving.points.col(i);
      const Eigen::Vector3d p = T_c * m;
      const std::size_t ii = static_cast<std::size_t>(i);
      const SurfaceMatch c = warm ? level.fans->closest_from(p, level.hint[ii], face_normals)
                                  : level.fans->closest(p, face_normals);
      level.hint[ii] = static_cast<std::uint32_t>(c.nearest);
      if (!(c.distance_m < level.gate_m)) continue;
      if (reject_boundary && !c.interior) continue;
      const bool in_margin =
          reject_boundary && boundary_margin && level.fans->near_open_fan(c.nearest);
      if (in_margin && margin_out == nullptr) continue;
      PairTerm t;
      t.p = p;
      t.c = c.point;
      // The residual's direction: the PCA normal at p2 (smoother than the face's, and less
      // biased on the bunny: docs/decisions.md) or the face normal at c.
      t.n = face_normals ? c.normal : Eigen::Vector3d(level.fans->normals().col(static_cast<Eigen::Index>(c.nearest)));
      if (level.moving_fans && !level.moving_fans->near_open_fan(ii)) {
        // Blended normals: the moving point's own normal, turned into the fixed frame and to the
        // fixed normal's side, weighted against the fixed one by inverse range variance.
        Eigen::Vector3d nm = T_c.linear() * level.moving_fans->normals().col(i);
        if (nm.dot(t.n) < 0.0) nm = -nm;
        double w_fixed = 1.0, w_moving = 1.0;
        if (sigma) {
          const double sp = moving.sigma[ii], sc = level.fixed->sigma[c.nearest];
          w_fixed = 1.0 / (sc * sc);
          w_moving = 1.0 / (sp * sp);
        }
        const Eigen::Vector3d blend = w_fixed * t.n + w_moving * nm;
        if (blend.squaredNorm() > 0.0) t.n = blend.normalized();
      }
      if (sigma) {
        // sigma_e^2 = n^T (Sigma_p + Sigma_c) n, each Sigma = sigma^2 d d^T along its viewing
        // ray d (methods.md 2.4), the rays from each map's sensor (RangeMap::T_map_sensor).
        const Eigen::Vector3d dp = T_c.linear() * (m - moving.sensor_origin).normalized();
        const double sp = moving.sigma[ii];
        const double sc = level.fixed->sigma[c.nearest];
        const double a = t.n.dot(dp), b = t.n.dot(level.fixed_rays.col(static_cast<Eigen::Index>(c.nearest)));
        t.sigma2 = a * a * sp * sp + b * b * sc * sc;
        // A ray grazing the surface still carries the lateral error of the surface sampling.
        t.sigma2 = std::max(t.sigma2, 1e-4 * (sp * sp + sc * sc));
        // ... plus the surface sampling error the range sigma does not carry: where within
        // its voxel (or spacing) a point sits, v_0^2 / 12 of the finest level at every level
        // (paper-35 at 1 cm: every pair converges, yaw rms 0.285 -> 0.246 deg, and the
        // covariance 100x less optimistic; the coarse levels' own v^2 / 12 was worse).
        t.sigma2 += sampling_var;
      }
      (in_margin ? *margin_out : out).push_back(t);
    }
  };
  const int nt = std::max(1, std::min<int>(threads, static_cast<int>(n / 256)));
  if (nt == 1) {
    work(0, n, pairs, margin_pairs);
    return;
  }
  const std::size_t nparts = static_cast<std::size_t>(nt);
  std::vector<std::vector<PairTerm>> parts(nparts), margin_parts(nparts);
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < nparts; ++k) {
    const Eigen::Index b = n * static_cast<Eigen::Index>(k) / nt,
                       e = n * static_cast<Eigen::Index>(k + 1) / nt;
    pool.emplace_back(work, b, e, std::ref(parts[k]),
                      margin_pairs != nullptr ? &margin_parts[k] : nullptr);
  }
  for (std::thread& t : pool) t.join();
  pairs.clear();
  for (const auto& part : parts) pairs.insert(pairs.end(), part.begin(), part.end());
  if (margin_pairs != nullptr) {
    margin_pairs->clear();
    for (const auto& part : margin_parts)
      margin_pairs->insert(margin_pairs->end(), part.begin(), part.end());
  }
}

double median_of(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

void RegistrationOptions::check() const {
  const auto need = [](bool ok, const char* what) {
    if (!ok) throw InputError(what);
  };
  need(mode == "default" || mode == "paper", "mode must be default or paper");
  need(normals == "point" || normals == "face" || normals == "blended",
       "normals must be point, face or blended");
  need(solver == "point_to_plane" || solver == "dual_quaternion",
       "solver must be point_to_plane or dual_quaternion");
  need(coarse_solver == "point_to_plane" || coarse_solver == "dual_quaternion" ||
           coarse_solver == "hybrid",
       "coarse_solver must be point_to_plane, dual_quaternion or hybrid");
  (void)parse_robust_kernel(robust);
  need(gate_m > 0.0 && std::isfinite(gate_m), "gate_m must be > 0 and finite");
  need(max_iterations >= 1, "max_iterations must be >= 1");
  need(stop_rotation_deg >= 0.0 && std::isfinite(stop_rotation_deg), "stop_rotation_deg must be >= 0");
  need(stop_translation_m >= 0.0 && std::isfinite(stop_translation_m), "stop_translation_m must be >= 0");
  need(initial_error_m >= 0.0 && std::isfinite(initial_error_m), "initial_error_m must be >= 0");
  need(initial_error_deg >= 0.0 && initial_error_deg <= 180.0, "initial_error_deg must be in [0, 180]");
  need(max_levels >= 0 && max_levels <= 16, "max_levels must be in [0, 16]");
  need(first_coarse_factor >= 1.5 && first_coarse_factor <= 16.0,
       "first_coarse_factor must be in [1.5, 16]");
  need(gate_factor > 0.0 && std::isfinite(gate_factor), "gate_factor must be > 0");
  need(stop_factor > 0.0 && stop_factor < 1.0, "stop_factor must be in (0, 1)");
  need(voxel_m >= 0.0 && std::isfinite(voxel_m), "voxel_m must be >= 0");
  need(min_range_m >= 0.0 && std::isfinite(min_range_m), "min_range_m must be >= 0");
  need(max_range_m >= 0.0 && std::isfinite(max_range_m), "max_range_m must be >= 0");
  need(noise_m >= 0.0 && std::isfinite(noise_m), "noise_m must be >= 0");
  need(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0, "min_inlier_fraction must be in [0, 1]");
  need(min_inliers >= 6, "min_inliers must be >= 6");
  need(normal_neighbours >= 6 && normal_neighbours <= 64, "normal_neighbours must be in [6, 64]");
  need(weak_step_ratio >= 0.0 && weak_step_ratio < 1.0, "weak_step_ratio must be in [0, 1)");
  need(degeneracy_scale_m >= 0.0 && std::isfinite(degeneracy_scale_m), "degeneracy_scale_m must be >= 0");
  need(threads >= 0 && threads <= 256, "threads must be in [0, 256]");
  covariance.check();
}

RegistrationResult register_maps(const RangeMap& fixed, const RangeMap& moving,
                                 const Eigen::Isometry3d& T_init, const RegistrationOptions& options) {
  options.check();
  if (options.mode == "paper") return register_paper(fixed, moving, T_init, options);
  const auto start = Clock::now();
  // Prepared for this call only: the maps are borrowed (aliasing pointers that own nothing).
  // What preparing a map finds wrong with it (a voxel too small for its extent) is that map's.
  const auto prepare = [&](const RangeMap& map, MapInputError::Map which) {
    try {
      return PreparedMap(std::shared_ptr<const RangeMap>(std::shared_ptr<const RangeMap>(), &map),
                         options);
    } catch (const MapInputError&) {
      throw;
    } catch (const InputError& e) {
      if (!e.file().empty()) throw;
      throw MapInputError(which, e.message());
    }
  };
  const PreparedMap f = prepare(fixed, MapInputError::Map::kFixed);
  const PreparedMap m = prepare(moving, MapInputError::Map::kMoving);
  RegistrationResult result = register_maps(f, m, T_init, options);
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

RegistrationResult register_maps(const PreparedMap& fixed_map, const PreparedMap& moving_map,
                                 const Eigen::Isometry3d& T_init,
                                 const RegistrationOptions& options) {
  options.check();
  const PreparedMap::Impl& F = fixed_map.impl();
  const PreparedMap::Impl& M = moving_map.impl();
  for (const PreparedMap::Impl* p : {&F, &M}) {
    if (p->min_range_m != options.min_range_m || p->max_range_m != options.max_range_m ||
        p->voxel_m != options.voxel_m || p->normal_neighbours != options.normal_neighbours) {
      throw InputError(
          "a map was prepared with other min_range_m, max_range_m, voxel_m or "
          "normal_neighbours than the registration's options");
    }
  }
  if (options.mode == "paper")
    return register_paper(fixed_map.map(), moving_map.map(), T_init, options);
  const auto start = Clock::now();
  if (!T_init.matrix().allFinite()) throw InputError("non-finite initial transform");
  const RobustKernel kernel = parse_robust_kernel(options.robust);
  const int threads = worker_count(options.threads);

  // 1. Usable points (2.3 item 4, the minimum-range filter), in doubles, Morton order
  //    (PreparedMap).
  const SigmaCloud& fixed_all = *F.all;
  const SigmaCloud& moving_all = *M.all;
  need_points(fixed_all, MapInputError::Map::kFixed, "", F.duplicate_points);
  need_points(moving_all, MapInputError::Map::kMoving, "", M.duplicate_points);
  RegistrationResult result;
  result.fixed_points = static_cast<std::size_t>(fixed_all.size());
  result.moving_points = static_cast<std::size_t>(moving_all.size());
  result.fixed_far_points = F.far_points;
  result.moving_far_points = M.far_points;
  result.fixed_duplicate_points = F.duplicate_points;
  result.moving_duplicate_points = M.duplicate_points;
  // Both maps carry sigma: the pairs are weighted along each map's viewing rays (match_all).
  const bool sigma = !fixed_all.sigma.empty() && !moving_all.sigma.empty();

  // Work about the fixed centroid (pcl#2403): T_c = Tr(-centroid) * T.
  const Eigen::Vector3d centroid = F.centroid;
  const double r_rms = F.r_rms;

  // 2. The levels, finest first: level 0 the input (or voxel_m), level l >= 1 voxel
  //    v_0 first_coarse_factor 2^(l-1), until the gate covers the initial error or the level
  //    gets too sparse. A level is named by its chain of coarse voxels (empty: the finest);
  //    each map builds a level's cloud, and the fixed map its fans, once (PreparedMap).
  const auto make_level = [&](const std::vector<double>& chain, double voxel_m) {
    Level level;
    level.moving = M.cloud(chain);
    level.sigma = sigma;
    if (sigma) {
      level.fixed = F.cloud(chain);
      level.fixed_rays =
          (level.fixed->points.colwise() - level.fixed->sensor_origin).colwise().normalized();
    }
    level.fans = F.fans(chain, threads);
    if (options.normals == "blended") level.moving_fans = M.fans(chain, threads);
    level.voxel_m = voxel_m;
    return level;
  };
  std::vector<Level> levels;
  const bool raw0 = options.voxel_m == 0.0;
  if (!raw0) {
    need_points(*F.finest, MapInputError::Map::kFixed, " after the voxel filter");
    need_points(*M.finest, MapInputError::Map::kMoving, " after the voxel filter");
  }
  levels.push_back(make_level({}, raw0 ? 0.0 : options.voxel_m));
  const double spacing0 = levels[0].fans->median_spacing_m();
  if (!(spacing0 > 0.0)) {
    throw MapInputError(MapInputError::Map::kFixed,
                        "the fixed map's points coincide in pairs or more: no point spacing");
  }
  const double v0 = raw0 ? spacing0 : std::max(options.voxel_m, spacing0);
  levels[0].voxel_m = v0;
  levels[0].gate_m = options.gate_factor * v0;
  const double reach_m = options.initial_error_m + deg_to_rad(options.initial_error_deg) * r_rms;
  // Each coarser level from the one below (centroids of centroids: the cost falls by about 4
  // per level, instead of sorting every input point again). Once a coarser voxel would leave
  // too few points, the levels above keep the sparsest clouds and only double the gate, so that
  // the gate still shrinks by halves from the initial error down (bunny from 10 deg + 10 cm).
  std::vector<double> chain;  // the coarse voxels of the levels made so far
  bool sparse = false;
  const auto too_sparse = [&](const std::vector<double>& c) {
    return static_cast<std::size_t>(F.cloud(c)->size()) < kMinLevelPoints ||
           static_cast<std::size_t>(M.cloud(c)->size()) < kMinLevelPoints;
  };
  const auto with = [&](double v) {
    std::vector<double> c = chain;
    c.push_back(v);
    return c;
  };
  for (int l = 1; l <= options.max_levels && levels.back().gate_m < reach_m; ++l) {
    if (!sparse) {
      double v = l == 1 ? v0 * options.first_coarse_factor : 2.0 * levels.back().voxel_m;
      if (l == 1 && too_sparse(with(v)) && options.first_coarse_factor > 2.0) {
        // Clouds too small for a first level at first_coarse_factor still get one at 2 v_0
        // (the bunny at --voxel 0.003: its 12 mm level would keep under kMinLevelPoints, and the
        // whole descent from the start would run on the finest level: 70 against 39 ms).
        v = 2.0 * v0;
      }
      sparse = too_sparse(with(v));
      if (!sparse) {
        chain.push_back(v);
        levels.push_back(make_level(chain, v));
        levels.back().gate_m = options.gate_factor * v;
        continue;
      }
    }
    Level wider = levels.back();  // the same clouds and fans, twice the gate
    wider.hint.clear();
    wider.gate_m *= 2.0;
    wider.widened = true;
    levels.push_back(std::move(wider));
  }
  for (Level& level : levels) level.sampling_var_m2 = v0 * v0 / 12.0;
  // The top level's gate reaches the whole initial error even where sparsity stopped the pyramid.
  if (levels.back().gate_m < reach_m) {
    levels.back().gate_m = reach_m;
    levels.back().widened = true;
  }
  result.levels = static_cast<int>(levels.size());

  // Noise floor of the robust scale.
  double noise_floor = options.noise_m;

  // 3. Coarse to fine.
  Eigen::Isometry3d T_c = Eigen::Translation3d(-centroid) * T_init;
  std::vector<PairTerm> pairs;
  std::vector<double> residuals, rho, w;
  // Robust weights of a pair set (2.3 item 2): rho and its slope on each pair, and the step's
  // weights w = rho / sigma^2 (rho where the maps carry no sigma).
  const auto weigh = [&](std::vector<PairTerm>& set) {
    residuals.resize(set.size());
    for (std::size_t i = 0; i < set.size(); ++i) residuals[i] = set[i].n.dot(set[i].p - set[i].c);
    const double scale = robust_scale(residuals, noise_floor);
    robust_weights(kernel, residuals, scale, rho);
    w.resize(set.size());
    for (std::size_t i = 0; i < set.size(); ++i) {
      set[i].rho = rho[i];
      set[i].rho_slope = robust_weight_slope(kernel, residuals[i], scale);
      w[i] = std::isfinite(set[i].sigma2) ? rho[i] / set[i].sigma2 : rho[i];
    }
  };
  bool started = false;
  // The finest level's pairs that boundary_margin drops, kept for the degeneracy test.
  const bool margin = options.reject_boundary && options.boundary_margin;
  std::vector<PairTerm> margin_pairs;
  for (int l = static_cast<int>(levels.size()) - 1; l >= 0; --l) {
    Level& level = levels[static_cast<std::size_t>(l)];
    bool warm = false;  // the last step moved every point by well under the spacing
    std::vector<double> recent;  // the last steps' largest point motion [m]
    std::vector<Eigen::Isometry3d> history;  // T_c after each of those steps
    const double f = l == 0 ? options.stop_factor : kCoarseStopMultiple * options.stop_factor;
    const double stop_m = f * level.voxel_m;
    const Eigen::Isometry3d T_level_start = T_c;
    const auto level_start = std::chrono::steady_clock::now();
    bool level_done = false;
    // coarse_solver "hybrid": Walker's steps until the level settles, then point-to-plane steps
    // from there until it settles again; the widened copies at the top keep Walker's alone.
    const bool hybrid_level = l > 0 && options.coarse_solver == "hybrid" && !level.widened;
    bool plane_phase = false;
    int plane_steps = 0;
    int it = 0;
    for (; it < options.max_iterations; ++it) {
      match_all(level, T_c, threads, options.reject_boundary,
                options.boundary_margin && !level.widened, options.normals == "face", warm, pairs,
                l == 0 && margin ? &margin_pairs : nullptr);
      if (!started) {
        // min_inliers, or a tenth of the top level's points where that level is sparse.
        const std::size_t need = std::max<std::size_t>(
            6, std::min<std::size_t>(static_cast<std::size_t>(options.min_inliers),
                                     static_cast<std::size_t>(level.moving->size()) / 10));
        if (pairs.size() < need) {
          throw OverlapError(detail::concat(
              "too few points in overlap: ", pairs.size(), " of the ", level.moving->size(),
              " moving points of the coarsest level (", level.voxel_m, " m voxels) lie within ",
              level.gate_m, " m of the fixed surface at the initial guess (at least ", need,
              " needed)"));
        }
        started = true;
      }
      if (pairs.size() < 6) break;
      if (noise_floor == 0.0) {
        if (sigma) {
          std::vector<double> s(pairs.size());
          for (std::size_t i = 0; i < pairs.size(); ++i) s[i] = std::sqrt(pairs[i].sigma2);
          noise_floor = median_of(s);
        } else {
          noise_floor = 0.05 * spacing0;
        }
      }
      weigh(pairs);
      Eigen::Isometry3d dT = Eigen::Isometry3d::Identity();
      const bool plane_step = l == 0 ? options.solver == "point_to_plane"
                                     : options.coarse_solver == "point_to_plane" || plane_phase;
      if (plane_step) {
        const TargetSpread spread = target_spread(pairs);
        const PlaneStep step =
            point_to_plane_step(pairs, w, spread.centre, spread.rms_m, options.weak_step_ratio);
        if (!step.ok) break;
        dT = step.T;
      } else {
        Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(pairs.size())), y = x;
        Eigen::VectorXd wv(static_cast<Eigen::Index>(pairs.size()));
        Eigen::Index k = 0;
        for (std::size_t i = 0; i < pairs.size(); ++i) {
          if (!(w[i] > 0.0)) continue;
          x.col(k) = pairs[i].p;
          y.col(k) = pairs[i].c;
          wv[k++] = w[i];
        }
        const RigidSolution step = walker_dual_quaternion(x.leftCols(k), y.leftCols(k), wv.head(k));
        if (!step.ok) break;
        dT = step.T;
      }
      if (plane_step) ++plane_steps;
      T_c = dT * T_c;
      for (PairTerm& q : pairs) q.p = dT * q.p;  // the last pairs at the new estimate
      for (PairTerm& q : margin_pairs) q.p = dT * q.p;
      ++result.total_iterations;
      const double dtheta = rotation_angle(dT.linear());
      warm = dT.translation().norm() + 2.0 * dtheta * r_rms < 0.5 * level.voxel_m;
      bool settled = dT.translation().norm() < stop_m && dtheta * r_rms < stop_m;
      if (!settled) {
        // Noisy maps (stereo) end in a limit cycle: the pairs flip and the estimate wanders by
        // a fraction of the spacing without settling. Settled when the last kStallWindow steps
        // all stayed under kStallFactor x the stop threshold and went nowhere: their net motion
        // is under half their path (a slow but steady approach is not a stall).
        recent.push_back(std::max(dT.translation().norm(), dtheta * r_rms));
        history.push_back(T_c);
        if (recent.size() > kStallWindow) {
          recent.erase(recent.begin());
          history.erase(history.begin());
        }
        if (recent.size() == kStallWindow &&
            *std::max_element(recent.begin(), recent.end()) < kStallFactor * stop_m) {
          // Net motion of the points over the window: T_c(now) T_c(window start)^-1, about the
          // centred origin (the fixed centroid).
          const Eigen::Isometry3d net = T_c * history.front().inverse();
          double path = 0.0;
          for (std::size_t k = 1; k < recent.size(); ++k) path += recent[k];
          const double moved =
              std::max(net.translation().norm(), rotation_angle(net.linear()) * r_rms);
          settled = moved < 0.5 * path;
        }
      }
      if (settled) {
        if (hybrid_level && !plane_phase) {
          // Walker's steps have found the basin: point-to-plane steps slide along the surface
          // from there, where Walker's on closest points creeps (a fresh stall window).
          plane_phase = true;
          recent.clear();
          history.clear();
          continue;
        }
        level_done = true;
        ++it;
        break;
      }
    }
    {
      LevelReport report;
      report.voxel_m = level.voxel_m;
      report.gate_m = level.gate_m;
      report.widened = level.widened;
      report.fixed_points = level.fans->size();
      report.moving_points = static_cast<std::size_t>(level.moving->size());
      report.pairs = pairs.size();
      report.steps = it;
      report.plane_steps = plane_steps;
      report.settled = level_done;
      const Eigen::Isometry3d net = T_c * T_level_start.inverse();
      report.moved_m = net.translation().norm() + rotation_angle(net.linear()) * r_rms;
      report.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - level_start).count();
      result.level_reports.push_back(report);
    }
    if (l == 0) {
      result.iterations = it;
      result.converged = level_done;
      if (!level_done) {
        result.failure = pairs.size() < 6 ? "fewer than 6 pairs"
                                          : "no convergence in " + std::to_string(options.max_iterations) +
                                                " iterations at the finest level";
      }
    }
  }

  // 4. Diagnostics at the final estimate from the last pairs.
  result.T_fixed_moving = Eigen::Translation3d(centroid) * T_c;
  result.inliers = pairs.size();
  double e2 = 0.0;
  for (const PairTerm& q : pairs) e2 += std::pow(q.n.dot(q.p - q.c), 2);
  result.rmse_m = pairs.empty() ? std::numeric_limits<double>::quiet_NaN()
                                : std::sqrt(e2 / static_cast<double>(pairs.size()));
  // An estimate far outside the initial error the pyramid was built for is a wrong basin, not a
  // correction: more than 1.5x initial_error_deg of rotation, or the fixed centroid moved more
  // than 1.5x the reach, away from T_init (lsr-6m: a 15 deg turn on soft soil ended 37 deg).
  if (result.converged) {
    const Eigen::Isometry3d away = result.T_fixed_moving * T_init.inverse();
    const double away_deg = rad_to_deg(rotation_angle(away.linear()));
    const double away_m = (away * centroid - centroid).norm();
    if (away_deg > kBeyondInitialError * options.initial_error_deg || away_m > kBeyondInitialError * reach_m) {
      result.converged = false;
      std::ostringstream why;
      why << "the estimate moved " << away_deg << " deg and " << away_m
          << " m from the initial guess, beyond 1.5x initial_error_deg / the reach (" << reach_m << " m)";
      result.failure = why.str();
    }
  }
  const double floor_inliers =
      std::max(static_cast<double>(options.min_inliers),
               options.min_inlier_fraction * static_cast<double>(levels[0].moving->size()));
  // The overlap the floor asks for counts the boundary margin's pairs too: they lie under the
  // gate on the fixed surface, and are only set aside for accuracy (the 1k-point synthetic terrain
  // of bench_registration, its sparse fans near an edge nearly everywhere: 94-106 pairs in the
  // estimate of 705-753 in overlap, against a floor of 100).
  const std::size_t overlapping = result.inliers + margin_pairs.size();
  if (result.converged && static_cast<double>(overlapping) < floor_inliers) {
    result.converged = false;
    std::ostringstream why;
    why << "only " << overlapping << " pairs in overlap (" << result.inliers
        << " in the estimate; at least " << static_cast<long long>(std::ceil(floor_inliers))
        << " needed)";
    result.failure = why.str();
  }
  if (pairs.size() >= 7) {
    // Back into the fixed frame for the covariance: p, c + centroid.
    std::vector<PairTerm> fixed_frame = pairs;
    for (PairTerm& q : fixed_frame) {
      q.p += centroid;
      q.c += centroid;
    }
    result.covariance = registration_covariance(fixed_frame, result.T_fixed_moving, options.covariance);
    // The degeneracy test asks what the terrain constrains, so it keeps the pairs that
    // boundary_margin drops from the estimate (next to occlusion edges: much of a stereo map's
    // relief; without them 247 of 350 paper-35 pairs passed for degenerate): the last finest
    // match's pairs with those of the margin, at the final estimate like the estimate's own.
    if (margin || options.degeneracy_scale_m > 0.0) {
      std::vector<PairTerm> test_pairs;
      if (margin) {
        test_pairs = pairs;
        test_pairs.insert(test_pairs.end(), margin_pairs.begin(), margin_pairs.end());
        weigh(test_pairs);
        for (PairTerm& q : test_pairs) {
          q.p += centroid;
          q.c += centroid;
        }
      } else {
        test_pairs = fixed_frame;
      }
      if (options.degeneracy_scale_m > 0.0) {
        // The test on the surface at degeneracy_scale_m: each pair's normal from the level whose
        // voxel is nearest that scale. Noisy maps' fine normals make stereo noise look like
        // relief (simulated flat patch at 1 cm normals: eigen ratio up to 3.0e-3, against
        // paper-35's 3.1e-3; at 8 cm: flat 1.8e-4..3.3e-4, paper-35 >= 8.0e-4, lsr-6m >= 1.3e-3;
        // docs/decisions.md).
        std::size_t L = 0;
        for (std::size_t k = 1; k < levels.size(); ++k)
          if (!levels[k].widened &&
              std::abs(std::log(levels[k].voxel_m / options.degeneracy_scale_m)) <
                  std::abs(std::log(levels[L].voxel_m / options.degeneracy_scale_m)))
            L = k;
        for (PairTerm& q : test_pairs) {
          const SurfaceMatch m = levels[L].fans->closest(q.c - centroid, false);
          q.n = levels[L].fans->normals().col(static_cast<Eigen::Index>(m.nearest));
        }
      }
      const RegistrationCovariance test =
          registration_covariance(test_pairs, result.T_fixed_moving, options.covariance);
      if (test.degenerate) {
        result.covariance = test;  // its covariance is large along the weak directions
      } else {
        result.covariance.eigenvalues = test.eigenvalues;
        result.covariance.eigenvectors = test.eigenvectors;
        result.covariance.eigen_ratio = test.eigen_ratio;
        result.covariance.weak_directions = test.weak_directions;
        result.covariance.degenerate = false;
      }
    }
    result.has_covariance = true;
    result.degenerate = result.covariance.degenerate;
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

RegistrationResult register_best_of(
    const RangeMap& fixed, const RangeMap& moving,
    const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>& guesses,
    const RegistrationOptions& options, std::size_t* chosen) {
  options.check();
  const PreparedMap f(std::shared_ptr<const RangeMap>(std::shared_ptr<const RangeMap>(), &fixed),
                      options);
  const PreparedMap m(std::shared_ptr<const RangeMap>(std::shared_ptr<const RangeMap>(), &moving),
                      options);
  return register_best_of(f, m, guesses, options, chosen);
}

RegistrationResult register_best_of(
    const PreparedMap& fixed, const PreparedMap& moving,
    const std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>& guesses,
    const RegistrationOptions& options, std::size_t* chosen) {
  ROVERKIT_ASSERT(!guesses.empty(), "register_best_of needs a guess");
  // A guess that leaves too few points in overlap is skipped while another has some; when none
  // has, the first guess's OverlapError.
  std::vector<std::optional<RegistrationResult>> results;
  std::optional<OverlapError> first_overlap;
  std::size_t most_inliers = 0;
  for (const Eigen::Isometry3d& guess : guesses) {
    try {
      results.emplace_back(register_maps(fixed, moving, guess, options));
    } catch (const OverlapError& e) {
      if (!first_overlap) first_overlap = e;
      results.emplace_back();
      continue;
    }
    if (results.back()->converged) most_inliers = std::max(most_inliers, results.back()->inliers);
  }
  std::size_t best = results.size();
  bool found = false;
  for (std::size_t k = 0; k < results.size(); ++k) {
    if (!results[k]) continue;
    if (best == results.size()) best = k;  // the first result, when none converged
    const RegistrationResult& r = *results[k];
    if (!r.converged || static_cast<double>(r.inliers) < 0.8 * static_cast<double>(most_inliers)) continue;
    if (!found || r.rmse_m < results[best]->rmse_m) best = k;
    found = true;
  }
  if (best == results.size()) throw *first_overlap;
  if (chosen != nullptr) *chosen = best;
  return *results[best];
}

RegistrationResult register_paper(const RangeMap& fixed, const RangeMap& moving,
                                  const Eigen::Isometry3d& T_init, const RegistrationOptions& options) {
  const auto start = Clock::now();
  options.check();
  if (!T_init.matrix().allFinite()) throw InputError("non-finite initial transform");

  // 1. Usable points, doubles, about the fixed centroid.
  std::size_t fixed_far = 0, moving_far = 0;
  SigmaCloud fixed_pts = usable_points(fixed, options.min_range_m, options.max_range_m, &fixed_far);
  const SigmaCloud moving_pts =
      usable_points(moving, options.min_range_m, options.max_range_m, &moving_far);
  need_points(fixed_pts, MapInputError::Map::kFixed);
  need_points(moving_pts, MapInputError::Map::kMoving);
  const Eigen::Vector3d centroid = fixed_pts.points.rowwise().mean();
  fixed_pts.points.colwise() -= centroid;
  const double r_rms = rms_radius(fixed_pts.points);

  // 2. The fixed surface, once.
  const SurfaceFans fans(fixed_pts.points);
  const double spacing = fans.median_spacing_m();
  if (!(spacing > 0.0)) {
    throw MapInputError(MapInputError::Map::kFixed,
                        "the fixed map's points coincide in pairs or more: no point spacing");
  }
  const double eps_rot_rad = deg_to_rad(options.stop_rotation_deg);

  Eigen::Isometry3d T_c = Eigen::Translation3d(-centroid) * T_init;
  RegistrationResult result;
  result.fixed_points = static_cast<std::size_t>(fixed_pts.size());
  result.moving_points = static_cast<std::size_t>(moving_pts.size());
  result.fixed_far_points = fixed_far;
  result.moving_far_points = moving_far;
  const Eigen::Index nm = moving_pts.size();
  Eigen::Matrix3Xd x(3, nm), y(3, nm);
  for (int it = 0; it < options.max_iterations; ++it) {
    // 3. Pairs: each transformed moving point with its closest point on the fans, gated.
    Eigen::Index np = 0;
    for (Eigen::Index i = 0; i < nm; ++i) {
      const Eigen::Vector3d p1 = T_c * moving_pts.points.col(i);
      const SurfaceMatch c = fans.closest(p1, false);
      if (!(c.distance_m < options.gate_m)) continue;
      x.col(np) = p1;
      y.col(np) = c.point;
      ++np;
    }
    result.inliers = static_cast<std::size_t>(np);
    if (np < 3) {
      result.failure = "fewer than 3 pairs under the gate";
      break;
    }

    // 4. Walker's step on the pairs; accumulate.
    const RigidSolution step = walker_dual_quaternion(x.leftCols(np), y.leftCols(np));
    if (!step.ok) {
      result.failure = "degenerate dual-quaternion step (eigen-gap)";
      break;
    }
    T_c = step.T * T_c;
    result.iterations = it + 1;
    result.rmse_m = std::sqrt(std::max(0.0, step.residual) / static_cast<double>(np));

    // 5. The stop rule on the increment.
    const double dtheta = rotation_angle(step.T.linear());
    const double dt = step.T.translation().norm();
    const bool small = options.relative_stop
                           ? (dt < 0.01 * spacing && dtheta * r_rms < 0.01 * spacing)
                           : (dtheta < eps_rot_rad && dt < options.stop_translation_m);
    if (small) {
      result.converged = true;
      break;
    }
  }
  if (!result.converged && result.failure.empty())
    result.failure = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
  result.total_iterations = result.iterations;
  result.T_fixed_moving = Eigen::Translation3d(centroid) * T_c;
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace roverkit::registration
