// Writing and reading a 1M-point binary PLY (x y z nx ny nz, a float and an int attribute): the
// io module's budget is 0.3 s for either on a 2-core machine.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <random>

#include "scanfit/io/read.h"
#include "scanfit/io/write.h"

namespace {

constexpr std::size_t k_points = 1'000'000;

scanfit::Shape random_cloud() {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> coordinate(-100.0f, 100.0f);
  std::normal_distribution<float> direction(0.0f, 1.0f);
  scanfit::Shape shape;
  shape.positions.resize(k_points);
  shape.normals.resize(k_points);
  auto intensity = shape.attributes.add("intensity", scanfit::ScalarType::Float32, k_points).values<float>();
  auto region = shape.attributes.add("region", scanfit::ScalarType::Int32, k_points).values<std::int32_t>();
  for (std::size_t i = 0; i < k_points; ++i) {
    shape.positions[i] = {coordinate(rng), coordinate(rng), coordinate(rng)};
    shape.normals[i] = Eigen::Vector3f(direction(rng), direction(rng), direction(rng)).normalized();
    intensity[i] = coordinate(rng);
    region[i] = static_cast<std::int32_t>(rng() % 100) - 1;
  }
  return shape;
}

std::filesystem::path bench_path() {
  return std::filesystem::temp_directory_path() / ("scanfit_io_bench_" + std::to_string(::getpid()) + ".ply");
}

void write_binary_ply(benchmark::State& state) {
  const scanfit::Shape shape = random_cloud();
  const auto path = bench_path();
  for (auto _ : state) scanfit::write_shape(shape, path);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * k_points));
  std::filesystem::remove(path);
}
BENCHMARK(write_binary_ply)->Unit(benchmark::kMillisecond);

void read_binary_ply(benchmark::State& state) {
  const auto path = bench_path();
  scanfit::write_shape(random_cloud(), path);
  for (auto _ : state) {
    scanfit::ReadResult result = scanfit::read_shape(path);
    benchmark::DoNotOptimize(result.shape.positions.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * k_points));
  std::filesystem::remove(path);
}
BENCHMARK(read_binary_ply)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
