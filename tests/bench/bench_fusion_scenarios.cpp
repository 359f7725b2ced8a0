// Monte-Carlo harness for the EKF (issue 6, methods.md §3.7): S1 (straight-ish) and S2 (meander),
// 100 m, slip U[0, 25 %], true track factor 1.45, registration noise 1 cm / 0.2 deg every 1 m or
// 5 m; 50 runs per scenario. Prints the median and 95th-percentile final position error as % of
// the distance driven, and the ANEES (mean NEES over images and runs, ideal 3, 95 % band for 50
// runs about [2.36, 3.72]) for dead reckoning and each measurement mode, beside the targets.
// A plain program (a table), not a Google Benchmark; never asserts.
//
//   bench_fusion_scenarios [runs] [key=value ...]   (keys: q_long q_lat q_phi q_turn gate_chi2
//                                                    q_slip q_track update_iterations
//                                                    slip_bias_sigma,
//                                                    overriding EkfOptions)
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "roverkit/core/pose.hpp"
#include "roverkit/fusion/ekf.hpp"
#include "roverkit/fusion/registration_track.hpp"
#include "roverkit/sim/odometry_scenario.hpp"
#include "roverkit/sim/seeded_random.hpp"

namespace {

using roverkit::fusion::EkfOptions;
using roverkit::fusion::EkfResult;
using roverkit::fusion::MeasurementMode;
using roverkit::sim::ScenarioPath;

struct Scenario {
  const char* name;
  ScenarioPath path;
  double every_m;
  double filter_track_factor;  // the filter's nominal chi (the truth is 1.45)
  const char* target;
};

struct Method {
  const char* name;
  bool dead_reckoning;
  bool registration_only;  // fusion::registration_track: the chained deltas, no filter
  MeasurementMode mode;
  bool slip_track;
};

struct Stats {
  std::vector<double> final_pct;
  std::vector<double> no_end_image_pct;  // the same run without the image at its last step
  double nees_sum = 0.0;
  long long nees_count = 0;
  std::vector<double> run_nees_sum;  ///< Per run: its NEES summed over its images ...
  std::vector<int> run_nees_count;   ///< ... and their number.
  long long gated = 0, used = 0;
  // Final position errors [% of distance] drawn from the filter's own final x-y covariance,
  // kPredictedDraws per run: what the filter expects of itself (with ANEES near 3 the covariance
  // is honest, and to first order no estimator on the same rows and odometry does better).
  std::vector<double> predicted_pct;
};

constexpr int kPredictedDraws = 200;
constexpr int kBlock = 50;  ///< Runs per block (the targets' sample) when more runs are asked for.

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 50;
  EkfOptions base;
  std::string overrides;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const auto eq = a.find('=');
    const std::string key = a.substr(0, eq);
    const double v = eq == std::string::npos ? 0.0 : std::atof(a.c_str() + eq + 1);
    if (key == "update_iterations") {
      base.update_iterations = std::atoi(a.c_str() + eq + 1);
      overrides += " " + a;
      continue;
    }
    double* field = key == "q_long"            ? &base.q_long
                    : key == "q_lat"           ? &base.q_lat
                    : key == "q_phi"           ? &base.q_phi
                    : key == "q_turn"          ? &base.q_turn
                    : key == "gate_chi2"       ? &base.gate_chi2
                    : key == "q_slip"          ? &base.q_slip
                    : key == "q_track"         ? &base.q_track
                    : key == "slip_bias_sigma" ? &base.slip_bias_sigma
                                               : nullptr;
    if (!field) {
      std::fprintf(stderr, "bench_fusion_scenarios: error: unknown option %s\n", a.c_str());
      return 2;
    }
    *field = v;
    overrides += " " + a;
  }
  const std::vector<Scenario> scenarios = {
      {"S1, every 5 m", ScenarioPath::kStraightish, 5.0, 1.45,
       "clone <= 0.75 % median, p95 <= 1.6 %, ANEES [2.5, 3.5]; DR 5-16 %"},
      {"S1, every 1 m", ScenarioPath::kStraightish, 1.0, 1.45, "[sim] clone 1.26 %"},
      {"S2, every 5 m", ScenarioPath::kMeander, 5.0, 1.45, "clone <= 0.5 %; +slip/track <= 0.3 %"},
      {"S2, every 1 m", ScenarioPath::kMeander, 1.0, 1.45, "[sim] clone 0.45 % (2.7)"},
      {"S2, every 5 m, filter chi 1", ScenarioPath::kMeander, 5.0, 1.0,
       "+slip/track <= 0.3 % (wrong chi harmless)"},
  };
  const std::vector<Method> methods = {
      {"dead reckoning", true, false, MeasurementMode::kClone, false},
      {"registration only", false, true, MeasurementMode::kClone, false},
      {"naive", false, false, MeasurementMode::kNaive, false},
      {"rpe", false, false, MeasurementMode::kRpe, false},
      {"clone", false, false, MeasurementMode::kClone, false},
      {"clone+slip/track", false, false, MeasurementMode::kClone, true},
  };

  std::printf("EKF Monte-Carlo, %d runs per scenario: 100 m, slip U[0, 25 %%] redrawn every 10 m, "
              "true chi 1.45,\nwheel noise 0.02 rad/sqrt(rad), registration 1 cm / 0.2 deg; "
              "filter: EkfOptions defaults%s.\n", runs, overrides.c_str());
  std::printf(
      "Cells: median / p95 final position error [%% of distance] (ANEES at the images; "
      "ideal 3), gated rows %%;\n"
      "the rover images at its last stop (OdometryScenarioOptions::image_at_end); 'no image at\n"
      "the end': the same runs without that image, so the final step is up to one registration\n"
      "interval of odometry after the last image.\n\n");
  std::printf("%-28s", "scenario");
  for (const Method& m : methods) std::printf(" | %-27s", m.name);
  std::printf(" | target\n");

  for (const Scenario& sc : scenarios) {
    std::vector<Stats> stats(methods.size());
    for (int run = 0; run < runs; ++run) {
      roverkit::sim::OdometryScenarioOptions so;
      so.path = sc.path;
      so.registration_every_m = sc.every_m;
      so.seed = 1000 + static_cast<std::uint64_t>(run);
      const roverkit::sim::OdometryScenario s = roverkit::sim::make_odometry_scenario(so);
      // The same run (same draws) ending up to one interval of odometry after its last image.
      so.image_at_end = false;
      const roverkit::sim::OdometryScenario s_open = roverkit::sim::make_odometry_scenario(so);
      const roverkit::fusion::WheelGeometry g{so.wheel_radius_m, so.track_width_m,
                                              sc.filter_track_factor};
      for (std::size_t mi = 0; mi < methods.size(); ++mi) {
        const Method& m = methods[mi];
        EkfOptions o = base;
        o.meas_mode = m.mode;
        o.estimate_slip_track = m.slip_track;
        // Final position error [% of distance] of one method on one generated run.
        auto final_error = [&](const roverkit::sim::OdometryScenario& sr, EkfResult* keep) {
          const auto& tru = sr.truth.back();
          if (m.registration_only) {
            const auto track =
                roverkit::fusion::registration_track(sr.odometry, sr.registrations, g, "sim");
            const auto fin = roverkit::planar_from_pose(track.trajectory.poses.back());
            return 100.0 * std::hypot(fin.x - tru.x_m, fin.y - tru.y_m) / sr.distance_m;
          }
          EkfResult res = roverkit::fusion::run_ekf(
              sr.odometry,
              m.dead_reckoning ? std::vector<roverkit::io::RegistrationRow>{} : sr.registrations, g,
              o);
          const auto& fin = res.steps.back().state;
          const double pct =
              100.0 * std::hypot(fin.x_m - tru.x_m, fin.y_m - tru.y_m) / sr.distance_m;
          if (keep) *keep = std::move(res);
          return pct;
        };
        EkfResult res;
        stats[mi].final_pct.push_back(final_error(s, &res));
        if (!m.registration_only && !m.dead_reckoning) {
          const Eigen::Matrix2d P = res.steps.back().covariance.topLeftCorner<2, 2>();
          const Eigen::LLT<Eigen::Matrix2d> llt(P);
          std::mt19937_64 rng(so.seed);
          for (int k = 0; k < kPredictedDraws; ++k) {
            const double z0 = roverkit::sim::standard_normal(rng),
                         z1 = roverkit::sim::standard_normal(rng);
            const Eigen::Vector2d e = llt.matrixL() * Eigen::Vector2d(z0, z1);
            stats[mi].predicted_pct.push_back(100.0 * e.norm() / s.distance_m);
          }
        }
        stats[mi].no_end_image_pct.push_back(final_error(s_open, nullptr));
        if (m.registration_only) continue;
        stats[mi].gated += static_cast<long long>(res.gated);
        stats[mi].used += static_cast<long long>(res.used);
        stats[mi].run_nees_sum.push_back(0.0);
        stats[mi].run_nees_count.push_back(0);
        for (const auto& r : s.registrations) {  // step == index in the generated rows
          const auto k = static_cast<std::size_t>(r.to);
          const auto& e = res.steps[k];
          const auto& t = s.truth[k];
          const Eigen::Vector3d err(t.x_m - e.state.x_m, t.y_m - e.state.y_m,
                                    roverkit::wrap_to_pi(t.phi_rad - e.state.phi_rad));
          const double nees = err.dot(e.covariance.ldlt().solve(err));
          stats[mi].nees_sum += nees;
          ++stats[mi].nees_count;
          stats[mi].run_nees_sum.back() += nees;
          ++stats[mi].run_nees_count.back();
        }
      }
    }
    std::printf("%-28s", sc.name);
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      const Stats& st = stats[mi];
      char cell[64];
      const double anees = st.nees_sum / static_cast<double>(std::max(1LL, st.nees_count));
      const double gated_pct =
          st.used + st.gated > 0 ? 100.0 * st.gated / static_cast<double>(st.used + st.gated) : 0.0;
      if (methods[mi].registration_only) {
        std::snprintf(cell, sizeof cell, "%.2f / %.2f", percentile(st.final_pct, 0.5),
                      percentile(st.final_pct, 0.95));
      } else if (methods[mi].dead_reckoning) {
        std::snprintf(cell, sizeof cell, "%.2f / %.2f (%.3g)", percentile(st.final_pct, 0.5),
                      percentile(st.final_pct, 0.95), anees);
      } else {
        std::snprintf(cell, sizeof cell, "%.2f / %.2f (%.3g) g%.1f%%",
                      percentile(st.final_pct, 0.5), percentile(st.final_pct, 0.95), anees,
                      gated_pct);
      }
      std::printf(" | %-27s", cell);
    }
    std::printf(" | %s\n", sc.target);
    std::printf("%-28s", "  no image at the end");
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.2f / %.2f", percentile(stats[mi].no_end_image_pct, 0.5),
                    percentile(stats[mi].no_end_image_pct, 0.95));
      std::printf(" | %-27s", cell);
    }
    std::printf(" |\n");
    std::printf("%-28s", "  its own covariance says");
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      char cell[64] = "";
      if (!stats[mi].predicted_pct.empty())
        std::snprintf(cell, sizeof cell, "%.2f / %.2f", percentile(stats[mi].predicted_pct, 0.5),
                      percentile(stats[mi].predicted_pct, 0.95));
      std::printf(" | %-27s", cell);
    }
    std::printf(" |\n");
    if (runs >= 2 * kBlock) {
      // The targets are set on 50 runs: how the 50-run median and p95 spread over the blocks
      // of 50 consecutive seeds that these runs make.
      const int blocks = runs / kBlock;
      char label[40];
      std::snprintf(label, sizeof label, "  %d blocks of %d: med, p95", blocks, kBlock);
      std::printf("%-28s", label);
      for (std::size_t mi = 0; mi < methods.size(); ++mi) {
        std::vector<double> med, p95;
        for (int b = 0; b < blocks; ++b) {
          const auto first = stats[mi].final_pct.begin() + b * kBlock;
          const std::vector<double> block(first, first + kBlock);
          med.push_back(percentile(block, 0.5));
          p95.push_back(percentile(block, 0.95));
        }
        const auto [mlo, mhi] = std::minmax_element(med.begin(), med.end());
        const auto [plo, phi] = std::minmax_element(p95.begin(), p95.end());
        char cell[64];
        std::snprintf(cell, sizeof cell, "%.2f-%.2f, %.2f-%.2f", *mlo, *mhi, *plo, *phi);
        std::printf(" | %-27s", cell);
      }
      std::printf(" | ranges over the blocks\n");
      if (sc.path == ScenarioPath::kStraightish && sc.every_m == 5.0) {
        // S1 every 5 m, clone: the blocks that meet each of the three targets.
        const std::size_t ci = 4;  // "clone"
        const Stats& st = stats[ci];
        int med_ok = 0, p95_ok = 0, anees_ok = 0, all_ok = 0;
        for (int b = 0; b < blocks; ++b) {
          const auto first = st.final_pct.begin() + b * kBlock;
          const std::vector<double> block(first, first + kBlock);
          double nees = 0.0;
          int count = 0;
          for (int r = b * kBlock; r < (b + 1) * kBlock; ++r) {
            nees += st.run_nees_sum[static_cast<std::size_t>(r)];
            count += st.run_nees_count[static_cast<std::size_t>(r)];
          }
          const double anees = nees / std::max(1, count);
          const bool m = percentile(block, 0.5) <= 0.75, p = percentile(block, 0.95) <= 1.6,
                     a = anees >= 2.5 && anees <= 3.5;
          med_ok += m;
          p95_ok += p;
          anees_ok += a;
          all_ok += m && p && a;
        }
        std::printf(
            "  clone, blocks of %d meeting median <= 0.75 %%: %d of %d; p95 <= 1.6 %%: %d; "
            "ANEES in [2.5, 3.5]: %d; all three: %d\n",
            kBlock, med_ok, blocks, p95_ok, anees_ok, all_ok);
      }
    }
  }
  std::printf(
      "\n'its own covariance says': median / p95 of errors drawn from each filter's final x-y\n"
      "covariance (%d draws a run). Where ANEES is near 3 that covariance is honest, and it is\n"
      "what the rows and odometry allow: no estimator does better on them to first order.\n",
      kPredictedDraws);
  std::printf("\nNaive mode target: ANEES > 100 (inconsistent; the reason the default is clone).\n");
  return 0;
}
