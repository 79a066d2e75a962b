// SlidingWindowGraph as the one source of truth: measurement handles,
// FactorsBetween, removal notifications, TransformCost's checks, applying a
// marginalization transaction and the first estimates it fixes.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "factors/uwb_range_factor.h"
#include "factors/vio_motion_factor.h"
#include "graph/sliding_window_graph.h"
#include "marginalization/fej_cost_function.h"
#include "marginalization/marginalize.h"

namespace swarmfuse {
namespace {

using marginalization::FejCostFunction;
using marginalization::MarginalizationStrategy;
using marginalization::MarginalizationTransaction;

std::unique_ptr<ceres::CostFunction> Motion(const Pose4& delta) {
  return MakeVioMotionCost(VioMotionObservation{delta, Matrix4::Identity() * 100});
}

std::unique_ptr<ceres::CostFunction> Range(double r) {
  RangeObservation m;
  m.range_m = r;
  return MakeUwbRangeCost(m);
}

const VariableKey kA{0, 0}, kB{0, 1}, kC{1, 1}, kD{0, 2};

// kA (constant) → kB → kD, and a range kB–kC.
void Chain(SlidingWindowGraph* g) {
  g->AddVariable(kA, Pose4(), true);
  g->AddVariable(kB, Pose4(1, 0, 0, 0));
  g->AddVariable(kC, Pose4(1, 2, 0, 0));
  g->AddVariable(kD, Pose4(2, 0, 0, 0));
  g->AddFactor(FactorKind::kVioMotion, Motion(Pose4(1, 0, 0, 0)), nullptr, {kA, kB});
  g->AddFactor(FactorKind::kVioMotion, Motion(Pose4(1, 0, 0, 0)), nullptr, {kB, kD});
  g->AddFactor(FactorKind::kUwb, Range(2.0), nullptr, {kB, kC}, {11});
}

TEST(GraphTruthTest, WhichMeasurementsAreInIsAskedOfTheGraph) {
  SlidingWindowGraph g;
  Chain(&g);
  const FactorId f = g.AddFactor(FactorKind::kMeasurementStack, Range(2.0), nullptr, {kC, kD}, {7});
  EXPECT_EQ(g.FactorOf(7), f);
  EXPECT_FALSE(g.FactorOf(8));
  EXPECT_THROW(g.AddFactor(FactorKind::kUwb, Range(2.0), nullptr, {kC, kD}, {7}),
               std::invalid_argument)
      << "one factor per measurement";
  EXPECT_EQ(g.NumFactors(), 4u);
  g.ReplaceCost(f, Range(2.1), {7, 8});
  EXPECT_EQ(g.FactorOf(8), f);
  EXPECT_EQ(*g.Factor(f).measurements, (std::vector<MeasurementId>{7, 8}));
  EXPECT_THROW(g.ReplaceCost(f, Range(2.1), {7, 11}), std::invalid_argument) << "11 is elsewhere";
  g.RemoveVariable(kC);
  EXPECT_FALSE(g.FactorOf(7));
  EXPECT_FALSE(g.FactorOf(11));
}

TEST(GraphTruthTest, FactorsBetweenTwoVariablesInEitherOrder) {
  SlidingWindowGraph g;
  Chain(&g);
  const FactorId again = g.AddFactor(FactorKind::kUwb, Range(2.0), nullptr, {kC, kB});
  const std::vector<FactorId> bc = g.FactorsBetween(kB, kC);
  ASSERT_EQ(bc.size(), 2u);
  EXPECT_EQ(bc[1], again);
  EXPECT_EQ(g.FactorsBetween(kC, kB), bc);
  EXPECT_EQ(g.FactorsBetween(kA, kB).size(), 1u);
  EXPECT_TRUE(g.FactorsBetween(kA, kD).empty());
  EXPECT_TRUE(g.FactorsBetween(kA, {9, 9}).empty());
}

TEST(GraphTruthTest, RemovalsAreNotified) {
  SlidingWindowGraph g;
  Chain(&g);
  std::vector<FactorId> removed;
  std::vector<MeasurementId> measurements;
  g.OnFactorRemoved([&](FactorId id, const FactorInfo& info) {
    removed.push_back(id);
    measurements.insert(measurements.end(), info.measurements->begin(), info.measurements->end());
  });
  g.RemoveFactor(1);
  g.RemoveVariable(kC);
  EXPECT_EQ(removed, (std::vector<FactorId>{1, 3}));
  EXPECT_EQ(measurements, std::vector<MeasurementId>{11});
  g.Apply(marginalization::Removal({kB}));
  EXPECT_EQ(removed, (std::vector<FactorId>{1, 3, 2}));
}

TEST(GraphTruthTest, TransformCostChecksBeforeItRemovesAnything) {
  SlidingWindowGraph g;
  Chain(&g);
  const ceres::CostFunction* before = g.Factor(3).cost;
  EXPECT_THROW(g.TransformCost(3, [](const ceres::CostFunction&) { return Motion(Pose4()); }),
               std::logic_error);
  EXPECT_EQ(g.Factor(3).cost, before);
  EXPECT_TRUE(g.Solve(SolverOptions{}).usable) << "the factor is still in the problem";
  EXPECT_EQ(g.Solve(SolverOptions{}).residual_blocks, 3);
  g.TransformCost(3, [](const ceres::CostFunction& c) {
    return std::make_unique<FejCostFunction>(&c, std::vector<std::optional<Vector4>>(2));
  });
  EXPECT_NE(g.Factor(3).cost, before);
  EXPECT_EQ(g.Factor(3).base, before);
}

TEST(GraphTruthTest, ApplyRemovesTheKeyframeAndAddsItsPrior) {
  SlidingWindowGraph g;
  Chain(&g);
  ASSERT_TRUE(g.Solve(SolverOptions{}).usable);
  const MarginalizationTransaction tx =
      marginalization::Marginalize(g.ViewsOfFactorsTouching({kB}), {kB});
  ASSERT_TRUE(tx.prior);
  g.Apply(tx);
  EXPECT_FALSE(g.HasVariable(kB));
  EXPECT_EQ(g.NumFactors(FactorKind::kMarginalPrior), 1u);
  EXPECT_EQ(g.NumFactors(FactorKind::kVioMotion), 0u);
  EXPECT_FALSE(g.FirstEstimate(kD)) << "schur fixes no first estimates";
}

TEST(GraphTruthTest, SchurFejFixesFirstEstimatesAndTheGraphWrapsEveryFactorOnThem) {
  SlidingWindowGraph g;
  Chain(&g);
  const VariableKey kE{2, 5};
  g.AddVariable(kE, Pose4(0, 3, 0, 0));
  const FactorId far = g.AddFactor(FactorKind::kUwb, Range(3.0), nullptr, {kA, kE});
  const FactorId on_d = g.AddFactor(FactorKind::kUwb, Range(3.6), nullptr, {kD, kE});
  ASSERT_TRUE(g.Solve(SolverOptions{}).usable);
  marginalization::MarginalizationOptions mo;
  mo.strategy = MarginalizationStrategy::kSchurFej;
  const MarginalizationTransaction tx =
      marginalization::Marginalize(g.ViewsOfFactorsTouching({kB}), {kB}, mo);
  ASSERT_TRUE(tx.prior && tx.fixes_first_estimates);
  const Pose4 d_before = g.Value(kD);
  g.Apply(tx);
  ASSERT_NE(g.FirstEstimate(kD), nullptr);
  EXPECT_EQ(*g.FirstEstimate(kD), d_before.ToVector());
  ASSERT_EQ(g.FactorsOf(kD).size(), 2u) << "the prior and on_d";
  for (FactorId f : g.FactorsOf(kD)) {
    const FactorInfo info = g.Factor(f);
    const bool wrapped = dynamic_cast<const FejCostFunction*>(info.cost) != nullptr;
    EXPECT_EQ(wrapped, f == on_d) << ToString(info.kind) << ": the prior is affine";
  }
  const FactorId later = g.AddFactor(FactorKind::kUwb, Range(1.0), nullptr, {kC, kD});
  EXPECT_NE(dynamic_cast<const FejCostFunction*>(g.Factor(later).cost), nullptr);
  EXPECT_EQ(dynamic_cast<const FejCostFunction*>(g.Factor(far).cost), nullptr);
  // Views hand Marginalize the first estimates.
  const auto views = g.ViewsOfFactorsTouching({kD});
  ASSERT_FALSE(views.empty());
  for (const auto& v : views) {
    for (size_t i = 0; i < v.keys.size(); ++i) {
      EXPECT_EQ(v.linearization_points[i].has_value(), g.FirstEstimate(v.keys[i]) != nullptr);
      if (v.keys[i] == kD) {
        EXPECT_EQ(v.linearization_points[i], d_before.ToVector());
      }
    }
  }
}

TEST(GraphTruthTest, AFirstEstimateThatComesBackChangedIsALogicError) {
  SlidingWindowGraph g;
  Chain(&g);
  MarginalizationTransaction tx;
  tx.prior.emplace();
  tx.prior->keys = {kD};
  tx.prior->x_bar = {Vector4(2, 0, 0, 0)};
  tx.prior->J0 = Eigen::MatrixXd::Identity(4, 4);
  tx.prior->r0 = Eigen::VectorXd::Zero(4);
  tx.fixes_first_estimates = true;
  g.Apply(tx);
  g.Apply(tx);  // the same x̄ again is fine
  tx.prior->x_bar[0][0] += 1e-9;
  EXPECT_THROW(g.Apply(tx), std::logic_error);
  g.RemoveVariable(kD);
  g.AddVariable(kD, Pose4());
  EXPECT_EQ(g.FirstEstimate(kD), nullptr) << "a first estimate goes with its variable";
}

}  // namespace
}  // namespace swarmfuse
