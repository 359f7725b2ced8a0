// Range-map I/O: roverkit's readers and writers (strict header check, field extraction into the
// Eigen-backed RangeMap, atomic write) beside PCL's own io on the same files, same run.
// Anchor: pcl::io::loadPLYFile / loadPCDFile into pcl::PointCloud<pcl::PointXYZ>, savePCDFileBinary.

#include <benchmark/benchmark.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <filesystem>

#include "roverkit/io/range_map_io.hpp"

namespace {

const std::string kBunny = std::string(ROVERKIT_SHARED_DATA_DIR) + "/bunny/bun000.ply";

std::string scratch(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("roverkit-bench-" + name)).string();
}

void BM_ReadPly_roverkit(benchmark::State& s) {
  for (auto _ : s) benchmark::DoNotOptimize(roverkit::io::read_range_map(kBunny));
}
void BM_ReadPly_pcl(benchmark::State& s) {
  for (auto _ : s) {
    pcl::PointCloud<pcl::PointXYZ> c;
    if (pcl::io::loadPLYFile(kBunny, c) < 0) s.SkipWithError("PCL could not read");
    benchmark::DoNotOptimize(c);
  }
}

// A binary PCD of the bunny, written once, read repeatedly.
const std::string& bunny_pcd() {
  static const std::string path = [] {
    const std::string p = scratch("bun000.pcd");
    roverkit::io::write_range_map(roverkit::io::read_range_map(kBunny), p);
    return p;
  }();
  return path;
}

void BM_ReadPcd_roverkit(benchmark::State& s) {
  const std::string& p = bunny_pcd();
  for (auto _ : s) benchmark::DoNotOptimize(roverkit::io::read_range_map(p));
}
void BM_ReadPcd_pcl(benchmark::State& s) {
  const std::string& p = bunny_pcd();
  for (auto _ : s) {
    pcl::PointCloud<pcl::PointXYZ> c;
    if (pcl::io::loadPCDFile(p, c) < 0) s.SkipWithError("PCL could not read");
    benchmark::DoNotOptimize(c);
  }
}

void BM_WritePcd_roverkit(benchmark::State& s) {
  const roverkit::RangeMap m = roverkit::io::read_range_map(kBunny);
  const std::string p = scratch("w-roverkit.pcd");
  for (auto _ : s) roverkit::io::write_range_map(m, p);
}
void BM_WritePcd_pcl(benchmark::State& s) {
  pcl::PointCloud<pcl::PointXYZ> c;
  pcl::io::loadPLYFile(kBunny, c);
  const std::string p = scratch("w-pcl.pcd");
  for (auto _ : s) pcl::io::savePCDFileBinary(p, c);
}

BENCHMARK(BM_ReadPly_roverkit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPly_pcl)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPcd_roverkit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPcd_pcl)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePcd_roverkit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePcd_pcl)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
