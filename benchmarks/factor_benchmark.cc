// Cost of one factor Evaluate, analytic vs autodiff, with and without
// Jacobians. Each benchmark cycles through 256 factors at random poses, so
// the numbers include realistic cache and branch behaviour rather than one
// hot input.
#include <benchmark/benchmark.h>

#include <array>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "factors/factors.h"

namespace swarmfuse {
namespace {

constexpr int kSamples = 256;

struct Sample {
  std::unique_ptr<ceres::CostFunction> cost;
  std::array<Vector4, 2> x;
};

using SampleMaker = std::function<Sample(std::mt19937&, JacobianMode)>;

Pose4 RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-5, 5), a(-M_PI, M_PI);
  return Pose4(u(rng), u(rng), u(rng), a(rng));
}

Eigen::Vector3d RandomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(rng), u(rng), u(rng));
}

Sample MakeUwb(std::mt19937& rng, JacobianMode mode) {
  const Pose4 a = RandomPose(rng), b = RandomPose(rng);
  RangeObservation m;
  m.arm_i = RandomVector(rng, 0.2);
  m.arm_j = RandomVector(rng, 0.2);
  m.range_m = UwbPredictedRange(a, b, m.arm_i, m.arm_j) + 0.1;
  m.sigma_m = 0.1;
  return {MakeUwbRangeCost(m, mode), {a.ToVector(), b.ToVector()}};
}

Sample MakeDetection(std::mt19937& rng, JacobianMode mode) {
  const Pose4 a = RandomPose(rng), b = RandomPose(rng);
  const Eigen::Vector3d z = PredictDetection(a, b) + RandomVector(rng, 0.2);
  const DetectionObservation m = MakeDetectionObservation(
      z, DetectionCovariance(z, DetectionNoiseOptions()), RandomVector(rng, 0.1));
  return {MakeDetectionCost(m, mode), {a.ToVector(), b.ToVector()}};
}

Sample MakeVio(std::mt19937& rng, JacobianMode mode) {
  const Pose4 a = RandomPose(rng), b = RandomPose(rng);
  const Pose4 z = Between(a, b).Boxplus(Vector4(0.05, -0.03, 0.02, 0.01));
  const VioMotionObservation m{z, VioMotionSqrtInformation(1.0, VioNoiseOptions())};
  return {MakeVioMotionCost(m, mode), {a.ToVector(), b.ToVector()}};
}

Sample MakePrior(std::mt19937& rng, JacobianMode mode) {
  const Pose4 a = RandomPose(rng);
  const PosePriorMeasurement m(a.Boxplus(Vector4(0.1, 0.1, 0.1, 0.05)),
                               Vector4(10, 10, 10, 50).asDiagonal());
  return {MakePosePriorCost(m, mode), {a.ToVector(), a.ToVector()}};
}

void BM_Evaluate(benchmark::State& state, const SampleMaker& make, JacobianMode mode,
                 bool with_jacobians) {
  std::mt19937 rng(42);
  std::vector<Sample> samples;
  for (int k = 0; k < kSamples; ++k) samples.push_back(make(rng, mode));
  const int nr = samples[0].cost->num_residuals();
  const int nb = static_cast<int>(samples[0].cost->parameter_block_sizes().size());
  std::array<double, 4> residuals{};
  std::array<std::array<double, 16>, 2> jac{};
  double* jptrs[2] = {jac[0].data(), jac[1].data()};
  int k = 0;
  for (auto _ : state) {
    Sample& s = samples[k];
    const double* params[2] = {s.x[0].data(), s.x[1].data()};
    const bool ok = s.cost->Evaluate(params, residuals.data(), with_jacobians ? jptrs : nullptr);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(residuals.data());
    benchmark::DoNotOptimize(jac.data());
    benchmark::ClobberMemory();
    k = (k + 1) % kSamples;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["residuals"] = nr;
  state.counters["blocks"] = nb;
}

void RegisterAll() {
  const std::vector<std::pair<std::string, SampleMaker>> factors = {
      {"UwbRange", MakeUwb},
      {"Detection", MakeDetection},
      {"VioMotion", MakeVio},
      {"PosePrior", MakePrior},
  };
  for (const auto& [name, make] : factors) {
    for (bool jac : {true, false}) {
      for (JacobianMode mode : {JacobianMode::kAnalytic, JacobianMode::kAutoDiff}) {
        const std::string label =
            name + "/" + JacobianModeName(mode) + (jac ? "/jacobians" : "/residuals");
        benchmark::RegisterBenchmark(label.c_str(), BM_Evaluate, make, mode, jac);
      }
    }
  }
}

}  // namespace
}  // namespace swarmfuse

int main(int argc, char** argv) {
  swarmfuse::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
