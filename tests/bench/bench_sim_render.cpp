// Stereo rendering of the simulated world (issue 3 budget: at least 2 pairs/s on one core of the
// 2-core dev machine). Renders the default hazcam pair on the default pit from the start pose and
// from a pose that looks at the target rover, with and without shadow rays; the counter
// `pairs_per_s` is the figure to quote. No external anchor renders this world, so the budget is
// the reference.

#include <benchmark/benchmark.h>

#include "roverkit/camera/stereo_rig.hpp"
#include "roverkit/sim/stereo_renderer.hpp"
#include "roverkit/sim/world.hpp"

namespace {

using namespace roverkit;

const std::string kData = ROVERKIT_DATA_DIR;

const sim::World& pit() {
  static const sim::World world = sim::World::from_file(kData + "/worlds/pit.yaml");
  return world;
}

void BM_RenderStereoPair(benchmark::State& s) {
  sim::RenderOptions o;
  o.shadows = s.range(0) != 0;
  const sim::StereoRenderer renderer(pit(), camera::read_stereo_rig(kData + "/rigs/hazcam.yaml"), o);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (s.range(1) != 0) {  // facing the science rover from 2 m (its mesh fills part of the view)
    T.translation() = Eigen::Vector3d(3.0, -3.2, 0.0);
    T.linear() = Eigen::AngleAxisd(1.5707963267948966, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  std::uint64_t seed = 0;
  for (auto _ : s) benchmark::DoNotOptimize(renderer.render(T, ++seed));
  s.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(s.iterations()), benchmark::Counter::kIsRate);
}

void BM_BuildWorld(benchmark::State& s) {
  const sim::WorldConfig c = sim::read_world_config(kData + "/worlds/pit.yaml");
  for (auto _ : s) benchmark::DoNotOptimize(sim::World(c));
}

BENCHMARK(BM_RenderStereoPair)->Args({1, 0})->Args({0, 0})->Args({1, 1})->ArgNames({"shadows", "target"})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildWorld)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
