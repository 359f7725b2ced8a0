// Trajectory evaluation on KITTI 00 (4541 poses): association, Umeyama alignment, ATE, RPE and
// the KITTI metric. evo takes seconds in Python for the same work; no C++ anchor is linked, so
// this reports absolute times for the record (and catches accidental O(N^2) association).

#include <benchmark/benchmark.h>

#include "roverkit/evaluation/trajectory_metrics.hpp"
#include "roverkit/io/trajectory_io.hpp"

namespace {

const std::string kDir = std::string(ROVERKIT_SHARED_DATA_DIR) + "/trajectories/";

void BM_ReadKitti(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(roverkit::io::read_kitti(kDir + "KITTI_00_gt.txt"));
}

void BM_Evaluate(benchmark::State& s) {
  const auto est = roverkit::io::read_kitti(kDir + "KITTI_00_ORB.txt");
  const auto ref = roverkit::io::read_kitti(kDir + "KITTI_00_gt.txt");
  roverkit::evaluation::EvaluationOptions o;
  o.kitti = s.range(0) != 0;
  o.delta = 10;
  o.delta_unit = roverkit::evaluation::DeltaUnit::kMetres;
  for (auto _ : s) benchmark::DoNotOptimize(roverkit::evaluation::evaluate_trajectory(est, ref, o));
}

BENCHMARK(BM_ReadKitti)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Evaluate)->Arg(0)->Arg(1)->ArgName("kitti")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
