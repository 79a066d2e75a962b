// SlidingWindowGraph: variables and factors by stable key, incremental edits
// of the persistent Ceres problem, and solves on tiny problems with a known
// answer.
#include "graph/sliding_window_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "factors/loss.h"
#include "factors/pose_prior_factor.h"
#include "factors/uwb_range_factor.h"
#include "factors/vio_motion_factor.h"

namespace swarmfuse {
namespace {

std::unique_ptr<ceres::CostFunction> Motion(const Pose4& delta, double sigma = 0.01) {
  return MakeVioMotionCost(VioMotionObservation{delta, Matrix4::Identity() / sigma});
}

std::unique_ptr<ceres::CostFunction> Range(double r, double sigma = 0.1) {
  RangeObservation m;
  m.range_m = r;
  m.sigma_m = sigma;
  return MakeUwbRangeCost(m);
}

std::unique_ptr<ceres::CostFunction> Prior(const Pose4& mean, double sigma = 0.01) {
  return MakePosePriorCost(PosePriorMeasurement(mean, Matrix4::Identity() / sigma));
}

SolverOptions Tight() {
  SolverOptions o;
  o.max_iterations = 100;
  o.max_time_s = 10.0;
  o.function_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.early_stop_decrease = 0;  // converge fully
  o.num_threads = 1;
  return o;
}

void ExpectPoseNear(const Pose4& a, const Pose4& b, double tol) {
  EXPECT_NEAR((a.p() - b.p()).norm(), 0.0, tol)
      << a.ToVector().transpose() << " vs " << b.ToVector().transpose();
  EXPECT_NEAR(WrapAngle(a.yaw() - b.yaw()), 0.0, tol) << a.yaw() << " vs " << b.yaw();
}

const VariableKey kA{0, 0}, kB{0, 1}, kC{1, 1}, kD{1, 2};

TEST(SlidingWindowGraphTest, VariablesAddReadRemove) {
  SlidingWindowGraph g;
  EXPECT_FALSE(g.HasVariable(kA));
  g.AddVariable(kA, Pose4(1, 2, 3, 0.5));
  g.AddVariable(kB, Pose4(4, 5, 6, -0.5), /*constant=*/true);
  EXPECT_TRUE(g.HasVariable(kA));
  EXPECT_FALSE(g.IsConstant(kA));
  EXPECT_TRUE(g.IsConstant(kB));
  EXPECT_TRUE(g.Value(kA).IsApprox(Pose4(1, 2, 3, 0.5)));
  EXPECT_THROW(g.AddVariable(kA, Pose4()), std::invalid_argument);
  EXPECT_THROW(g.Value(kC), std::out_of_range);
  EXPECT_THROW(g.RemoveVariable(kC), std::out_of_range);
  g.SetValue(kA, Pose4(0, 0, 1, 3.0));
  EXPECT_TRUE(g.Value(kA).IsApprox(Pose4(0, 0, 1, 3.0)));
  const double* data = g.ValueData(kA);
  EXPECT_DOUBLE_EQ(data[2], 1.0);
  EXPECT_DOUBLE_EQ(data[3], 3.0);
  g.RemoveVariable(kB);
  EXPECT_FALSE(g.HasVariable(kB));
  EXPECT_EQ(g.NumVariables(), 1u);
}

TEST(SlidingWindowGraphTest, KeysAndStorageAreStable) {
  SlidingWindowGraph g;
  g.AddVariable(kD, Pose4(1, 0, 0, 0));
  g.AddVariable(kA, Pose4(2, 0, 0, 0));
  const double* d_data = g.ValueData(kD);
  // Adding and removing many others moves nothing.
  for (int k = 10; k < 200; ++k) g.AddVariable({2, k}, Pose4(k, 0, 0, 0));
  for (int k = 10; k < 200; k += 2) g.RemoveVariable({2, k});
  EXPECT_EQ(g.ValueData(kD), d_data);
  EXPECT_DOUBLE_EQ(g.Value(kD).p().x(), 1.0);
  // Ordered by keyframe, then drone: oldest first.
  const auto vars = g.Variables();
  ASSERT_EQ(vars.size(), 2u + 95u);
  EXPECT_EQ(vars[0], kA);
  EXPECT_EQ(vars[1], kD);
  for (size_t i = 1; i < vars.size(); ++i) EXPECT_TRUE(vars[i - 1] < vars[i]);
}

TEST(SlidingWindowGraphTest, FactorIdsAreMonotonicAndNeverReused) {
  SlidingWindowGraph g;
  g.AddVariable(kA, Pose4(), true);
  g.AddVariable(kB, Pose4(1, 0, 0, 0));
  g.AddVariable(kC, Pose4(0, 1, 0, 0));
  const FactorId f1 =
      g.AddFactor(FactorKind::kVioMotion, Motion(Pose4(1, 0, 0, 0)), nullptr, {kA, kB});
  const FactorId f2 = g.AddFactor(FactorKind::kUwb, Range(1.0), nullptr, {kA, kC});
  EXPECT_LT(f1, f2);
  EXPECT_EQ(g.NumFactors(), 2u);
  EXPECT_EQ(g.NumFactors(FactorKind::kVioMotion), 1u);
  EXPECT_EQ(g.NumFactors(FactorKind::kUwb), 1u);
  EXPECT_EQ(g.NumResiduals(), 5u);
  EXPECT_EQ(g.FactorsOf(kA).size(), 2u);
  g.RemoveFactor(f1);
  EXPECT_FALSE(g.HasFactor(f1));
  EXPECT_THROW(g.RemoveFactor(f1), std::out_of_range);
  EXPECT_THROW(g.Factor(f1), std::out_of_range);
  const FactorId f3 =
      g.AddFactor(FactorKind::kVioMotion, Motion(Pose4(1, 0, 0, 0)), nullptr, {kA, kB});
  EXPECT_GT(f3, f2);
  EXPECT_EQ(g.NumFactors(FactorKind::kVioMotion), 1u);
  const FactorInfo info = g.Factor(f2);
  EXPECT_EQ(info.kind, FactorKind::kUwb);
  ASSERT_EQ(info.keys->size(), 2u);
  EXPECT_EQ((*info.keys)[0], kA);
  EXPECT_EQ((*info.keys)[1], kC);
  EXPECT_EQ(info.loss, nullptr);
  const auto ids = g.Factors();
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids[0], f2);
  EXPECT_EQ(ids[1], f3);
}

TEST(SlidingWindowGraphTest, AddFactorRejectsBadKeys) {
  SlidingWindowGraph g;
  g.AddVariable(kA, Pose4());
  g.AddVariable(kB, Pose4(1, 0, 0, 0));
  EXPECT_THROW(g.AddFactor(FactorKind::kUwb, Range(1.0), nullptr, {kA, kC}), std::out_of_range);
  EXPECT_THROW(g.AddFactor(FactorKind::kUwb, Range(1.0), nullptr, {kA}), std::invalid_argument);
  EXPECT_THROW(g.AddFactor(FactorKind::kUwb, Range(1.0), nullptr, {kA, kA}), std::invalid_argument);
  EXPECT_THROW(g.AddFactor(FactorKind::kUwb, nullptr, nullptr, {kA, kB}), std::invalid_argument);
  EXPECT_EQ(g.NumFactors(), 0u);
  EXPECT_TRUE(g.FactorsOf(kA).empty());
}

TEST(SlidingWindowGraphTest, RemovingAVariableRemovesItsFactors) {
  SlidingWindowGraph g;
  g.AddVariable(kA, Pose4(), true);
  g.AddVariable(kB, Pose4(1, 0, 0, 0));
  g.AddVariable(kC, Pose4(2, 0, 0, 0));
  const FactorId ab =
      g.AddFactor(FactorKind::kVioMotion, Motion(Pose4(1, 0, 0, 0)), nullptr, {kA, kB});
  const FactorId bc =
      g.AddFactor(FactorKind::kVioMotion, Motion(Pose4(1, 0, 0, 0)), nullptr, {kB, kC});
  const FactorId ac = g.AddFactor(FactorKind::kUwb, Range(2.0), nullptr, {kA, kC});
  g.RemoveVariable(kB);
  EXPECT_FALSE(g.HasFactor(ab));
  EXPECT_FALSE(g.HasFactor(bc));
  EXPECT_TRUE(g.HasFactor(ac));
  EXPECT_EQ(g.FactorsOf(kA).size(), 1u);
  EXPECT_EQ(g.FactorsOf(kC).size(), 1u);
  EXPECT_EQ(g.NumFactors(FactorKind::kVioMotion), 0u);
  // The rest still solves.
  EXPECT_TRUE(g.Solve(Tight()).usable);
  EXPECT_NEAR(g.Value(kC).p().norm(), 2.0, 1e-6);
}

// A constant anchor and a chain of two VIO motions: the free poses land on
// the composed motions.
void BuildChain(SlidingWindowGraph* g, const Pose4& anchor, const Pose4& d1, const Pose4& d2) {
  g->AddVariable(kA, anchor, /*constant=*/true);
  g->AddVariable(kB, Pose4(0.5, -0.3, 0.2, 0.4));
  g->AddVariable(kC, Pose4(-1, 1, 0, -2.0));
  g->AddFactor(FactorKind::kVioMotion, Motion(d1), nullptr, {kA, kB});
  g->AddFactor(FactorKind::kVioMotion, Motion(d2), nullptr, {kB, kC});
}

TEST(SlidingWindowGraphTest, SolvesATinyChainExactly) {
  SlidingWindowGraph g;
  const Pose4 anchor(1, -1, 0.5, 2.5), d1(1, 2, 0.5, 0.9), d2(1, 0, -0.2, -0.4);
  BuildChain(&g, anchor, d1, d2);
  EXPECT_EQ(g.NumFreeVariables(), 2u);
  const double before = g.TotalCost();
  const SolveReport r = g.Solve(Tight());
  EXPECT_TRUE(r.usable) << r.message;
  EXPECT_EQ(r.residual_blocks, 2);
  EXPECT_EQ(r.residuals, 8);
  EXPECT_EQ(r.variables, 2);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_NEAR(r.initial_cost, before, 1e-9 * before);
  ExpectPoseNear(g.Value(kB), anchor * d1, 1e-7);
  ExpectPoseNear(g.Value(kC), anchor * d1 * d2, 1e-7);
  EXPECT_TRUE(g.Value(kA).IsApprox(anchor, 0.0));  // bit for bit
  EXPECT_LT(g.TotalCost(), 1e-10);
  for (FactorId f : g.Factors()) EXPECT_LT(g.FactorResidual(f).norm(), 1e-5);
}

TEST(SlidingWindowGraphTest, YawsAreWrappedAfterASolve) {
  SlidingWindowGraph g;
  // The answer's yaw is 3.0 + 0.9 = 3.9 → 3.9 − 2π.
  BuildChain(&g, Pose4(0, 0, 0, 3.0), Pose4(1, 0, 0, 0.9), Pose4(1, 0, 0, 0.9));
  g.Solve(Tight());
  for (const auto& k : g.Variables()) {
    EXPECT_GT(g.ValueData(k)[3], -M_PI);
    EXPECT_LE(g.ValueData(k)[3], M_PI);
  }
  EXPECT_NEAR(g.Value(kB).yaw(), WrapAngle(3.9), 1e-7);
  EXPECT_NEAR(g.Value(kC).yaw(), WrapAngle(4.8), 1e-7);
}

// Inconsistent factors, so the answer is a compromise that depends on every
// factor and its weight.
void BuildConflicted(SlidingWindowGraph* g) {
  BuildChain(g, Pose4(0, 0, 1, 0.3), Pose4(2, 0, 0, 0.5), Pose4(2, 1, 0, -0.2));
  g->AddVariable(kD, Pose4(5, 5, 1, 0.0), /*constant=*/true);
  g->AddFactor(FactorKind::kUwb, Range(2.0, 0.05), nullptr, {kB, kD});
  g->AddFactor(FactorKind::kUwb, Range(3.5, 0.05), MakeLoss({LossKind::kCauchy, 2.0}), {kC, kD});
  g->AddFactor(FactorKind::kPosePrior, Prior(Pose4(1.5, 1.0, 1.2, 0.7), 0.2), nullptr, {kB});
}

// The early stop keeps the step that meets it (Ceres' function tolerance
// would reject it) and ends the solve there.
TEST(SlidingWindowGraphTest, EarlyStopKeepsTheStepThatEndsTheSolve) {
  SlidingWindowGraph full, early;
  BuildConflicted(&full);
  BuildConflicted(&early);
  SolverOptions a = Tight(), b = Tight();
  b.early_stop_decrease = 0.99;  // any successful step is the last
  const SolveReport ra = full.Solve(a), rb = early.Solve(b);
  ASSERT_TRUE(ra.usable);
  ASSERT_TRUE(rb.usable);
  EXPECT_GT(ra.iterations, 1);
  EXPECT_EQ(rb.iterations, 1);
  EXPECT_LT(rb.final_cost, rb.initial_cost);
  EXPECT_GE(rb.final_cost, ra.final_cost);
  // The graph holds the kept step: its cost is the solve's final cost.
  EXPECT_NEAR(early.TotalCost(), rb.final_cost, 1e-9 * (1 + rb.final_cost));
}

TEST(SlidingWindowGraphTest, ReuseProblemAndRebuildGiveTheSameAnswer) {
  SlidingWindowGraph reuse, rebuild;
  BuildConflicted(&reuse);
  BuildConflicted(&rebuild);
  SolverOptions a = Tight(), b = Tight();
  a.reuse_problem = true;
  b.reuse_problem = false;
  const SolveReport ra = reuse.Solve(a), rb = rebuild.Solve(b);
  ASSERT_TRUE(ra.usable);
  ASSERT_TRUE(rb.usable);
  EXPECT_EQ(ra.residual_blocks, rb.residual_blocks);
  EXPECT_EQ(ra.residuals, rb.residuals);
  EXPECT_NEAR(ra.final_cost, rb.final_cost, 1e-9 * (1 + ra.final_cost));
  EXPECT_GT(ra.final_cost, 1.0);  // really conflicted
  for (const auto& k : reuse.Variables()) ExpectPoseNear(reuse.Value(k), rebuild.Value(k), 1e-7);

  // Same after incremental edits: drop the prior, add a new range, re-solve.
  for (auto* g : {&reuse, &rebuild}) {
    for (FactorId f : g->Factors()) {
      if (g->Factor(f).kind == FactorKind::kPosePrior) g->RemoveFactor(f);
    }
    g->AddFactor(FactorKind::kUwb, Range(4.0, 0.05), nullptr, {kA, kC});
  }
  const Pose4 c_before = reuse.Value(kC);
  reuse.Solve(a);
  rebuild.Solve(b);
  for (const auto& k : reuse.Variables()) ExpectPoseNear(reuse.Value(k), rebuild.Value(k), 1e-7);
  EXPECT_FALSE(reuse.Value(kC).IsApprox(c_before, 1e-4));  // the edits mattered
  // The rebuild leaves the persistent problem usable for later reuse.
  rebuild.Solve(a);
  for (const auto& k : reuse.Variables()) ExpectPoseNear(reuse.Value(k), rebuild.Value(k), 1e-6);
}

TEST(SlidingWindowGraphTest, IncrementalEditsReachTheSolver) {
  SlidingWindowGraph g;
  BuildChain(&g, Pose4(), Pose4(1, 0, 0, 0), Pose4(1, 0, 0, 0));
  g.Solve(Tight());
  ExpectPoseNear(g.Value(kC), Pose4(2, 0, 0, 0), 1e-7);
  // Replace the B→C motion: C must follow.
  for (FactorId f : std::vector<FactorId>(g.FactorsOf(kC).begin(), g.FactorsOf(kC).end())) {
    g.RemoveFactor(f);
  }
  g.AddFactor(FactorKind::kVioMotion, Motion(Pose4(0, 3, 0, 1.0)), nullptr, {kB, kC});
  g.Solve(Tight());
  ExpectPoseNear(g.Value(kC), Pose4(1, 3, 0, 1.0), 1e-7);
}

TEST(SlidingWindowGraphTest, ConstantVariablesStayPut) {
  SlidingWindowGraph g;
  BuildConflicted(&g);
  const Pose4 a0 = g.Value(kA), d0 = g.Value(kD);
  // B made constant after its factors exist, at a value no factor likes.
  const Pose4 b0(3, -2, 0, 1.0);
  g.SetValue(kB, b0);
  g.SetConstant(kB, true);
  EXPECT_TRUE(g.IsConstant(kB));
  EXPECT_EQ(g.NumFreeVariables(), 1u);
  const Pose4 c0 = g.Value(kC);
  const SolveReport r = g.Solve(Tight());
  EXPECT_TRUE(r.usable);
  EXPECT_EQ(r.variables, 1);
  EXPECT_TRUE(g.Value(kA).IsApprox(a0, 0.0));
  EXPECT_TRUE(g.Value(kB).IsApprox(b0, 0.0));
  EXPECT_TRUE(g.Value(kD).IsApprox(d0, 0.0));
  EXPECT_FALSE(g.Value(kC).IsApprox(c0, 1e-3));  // the free one did move
  // Freed again, it moves.
  g.SetConstant(kB, false);
  g.Solve(Tight());
  EXPECT_FALSE(g.Value(kB).IsApprox(b0, 1e-3));
  // Constant through a rebuilt problem too.
  g.SetConstant(kC, true);
  const Pose4 c1 = g.Value(kC);
  SolverOptions o = Tight();
  o.reuse_problem = false;
  g.Solve(o);
  EXPECT_TRUE(g.Value(kC).IsApprox(c1, 0.0));
  EXPECT_TRUE(g.Value(kA).IsApprox(a0, 0.0));
}

// A free variable tied to a constant one by a motion of σ1 and held by a
// prior of σ2: each axis has information 1/σ1² + 1/σ2².
TEST(SlidingWindowGraphTest, MarginalCovarianceIsTheInverseInformation) {
  SlidingWindowGraph g;
  g.AddVariable(kA, Pose4(0, 0, 0, 0), /*constant=*/true);
  g.AddVariable(kC, Pose4(1, 0, 0, 0));
  g.AddFactor(FactorKind::kVioMotion, Motion(Pose4(1, 0, 0, 0), 0.01), nullptr, {kA, kC});
  g.AddFactor(FactorKind::kPosePrior, Prior(Pose4(1, 0, 0, 0), 0.02), nullptr, {kC});
  const std::map<VariableKey, Matrix4> cov = g.MarginalCovariances({kC, kA});
  ASSERT_EQ(cov.size(), 2u);
  const double var = 1.0 / (1.0 / (0.01 * 0.01) + 1.0 / (0.02 * 0.02));
  EXPECT_TRUE(cov.at(kC).isApprox(var * Matrix4::Identity(), 1e-9)) << cov.at(kC);
  EXPECT_TRUE(cov.at(kA).isZero(0.0));  // constant: no uncertainty
  // Only a range to a constant variable: three directions unobservable.
  SlidingWindowGraph h;
  h.AddVariable(kA, Pose4(0, 0, 0, 0), /*constant=*/true);
  h.AddVariable(kC, Pose4(1, 0, 0, 0));
  h.AddFactor(FactorKind::kUwb, Range(1.0), nullptr, {kA, kC});
  EXPECT_TRUE(h.MarginalCovariances({kC}).empty());
  EXPECT_TRUE(g.MarginalCovariances({kD}).empty());  // not a variable
}

TEST(SlidingWindowGraphTest, OrphansAndEmptyGraphsAreHarmless) {
  SlidingWindowGraph g;
  SolveReport r = g.Solve(Tight());
  EXPECT_TRUE(r.usable);
  EXPECT_EQ(r.residual_blocks, 0);
  g.AddVariable(kA, Pose4(), true);
  g.AddVariable(kB, Pose4(1, 1, 1, 1));
  const FactorId f = g.AddFactor(FactorKind::kUwb, Range(1.0), nullptr, {kA, kB});
  g.RemoveFactor(f);
  // B has no factor left: not free, untouched by a solve.
  EXPECT_EQ(g.NumFreeVariables(), 0u);
  r = g.Solve(Tight());
  EXPECT_TRUE(r.usable);
  EXPECT_TRUE(g.Value(kB).IsApprox(Pose4(1, 1, 1, 1), 0.0));
  // And it can take factors again.
  g.AddFactor(FactorKind::kVioMotion, Motion(Pose4(0, 0, 2, 0)), nullptr, {kA, kB});
  g.Solve(Tight());
  ExpectPoseNear(g.Value(kB), Pose4(0, 0, 2, 0), 1e-7);
}

TEST(SlidingWindowGraphTest, FactorCostUsesTheLossOnlyWhenAsked) {
  SlidingWindowGraph g;
  g.AddVariable(kA, Pose4(), true);
  g.AddVariable(kB, Pose4(3, 0, 0, 0), true);
  const FactorId f =
      g.AddFactor(FactorKind::kUwb, Range(1.0, 0.1), MakeLoss({LossKind::kCauchy, 2.0}), {kA, kB});
  // r = (3 − 1)/0.1 = 20: ½r² = 200; Cauchy(c=2): ½·c²·log(1 + r²/c²).
  EXPECT_NEAR(g.FactorCost(f), 200.0, 1e-9);
  EXPECT_NEAR(g.FactorResidual(f)[0], 20.0, 1e-9);
  EXPECT_LT(g.FactorCost(f, true), 20.0);
  EXPECT_NEAR(g.TotalCost(), g.FactorCost(f, true), 1e-12);
  ASSERT_NE(g.Factor(f).loss, nullptr);
}

TEST(SlidingWindowGraphTest, ParsesTrustRegionNames) {
  EXPECT_EQ(ParseTrustRegion("lm"), SolverOptions::TrustRegion::kLevenbergMarquardt);
  EXPECT_EQ(ParseTrustRegion("levenberg_marquardt"),
            SolverOptions::TrustRegion::kLevenbergMarquardt);
  EXPECT_EQ(ParseTrustRegion("dogleg"), SolverOptions::TrustRegion::kDogleg);
  EXPECT_THROW(ParseTrustRegion("gauss"), std::invalid_argument);
  EXPECT_EQ(ParseSparseLibrary("Eigen_Sparse"), SolverOptions::SparseLibrary::kEigenSparse);
  EXPECT_EQ(SparseLibraryName(SolverOptions::SparseLibrary::kSuiteSparse), "suite_sparse");
  EXPECT_THROW(ParseSparseLibrary("mkl"), std::invalid_argument);
  EXPECT_EQ(ToString(FactorKind::kUwb), "uwb");
  EXPECT_EQ(ToString(FactorKind::kMarginalPrior), "marginal_prior");
}

TEST(SlidingWindowGraphTest, DoglegReachesTheSameAnswer) {
  SlidingWindowGraph lm, dl;
  BuildConflicted(&lm);
  BuildConflicted(&dl);
  SolverOptions o = Tight();
  lm.Solve(o);
  o.trust_region = SolverOptions::TrustRegion::kDogleg;
  dl.Solve(o);
  for (const auto& k : lm.Variables()) ExpectPoseNear(lm.Value(k), dl.Value(k), 1e-5);
}

// Every sparse Cholesky behind SPARSE_NORMAL_CHOLESKY solves the same system.
TEST(SlidingWindowGraphTest, EverySparseLibraryReachesTheSameAnswer) {
  SlidingWindowGraph suite;
  BuildConflicted(&suite);
  suite.Solve(Tight());
  for (auto lib :
       {SolverOptions::SparseLibrary::kEigenSparse, SolverOptions::SparseLibrary::kCxSparse}) {
    SlidingWindowGraph g;
    BuildConflicted(&g);
    SolverOptions o = Tight();
    o.sparse_library = lib;
    ASSERT_TRUE(g.Solve(o).usable) << SparseLibraryName(lib);
    for (const auto& k : suite.Variables()) ExpectPoseNear(suite.Value(k), g.Value(k), 1e-6);
  }
}

}  // namespace
}  // namespace swarmfuse
