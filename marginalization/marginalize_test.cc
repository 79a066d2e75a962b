#include "marginalization/marginalize.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

#include "factors/pose_prior_factor.h"
#include "factors/uwb_range_factor.h"
#include "factors/vio_motion_factor.h"
#include "marginalization/fej_cost_function.h"
#include "marginalization/schur.h"
#include "marginalization/testing/affine_factor.h"
#include "marginalization/testing/swarm_scenario.h"
#include "marginalization/testing/window_graph.h"

namespace swarmfuse::marginalization {
namespace {

using testing::AffineFactor;
using testing::SwarmScenario;
using testing::WindowGraph;

MarginalizationOptions Options(MarginalizationStrategy s) {
  MarginalizationOptions o;
  o.strategy = s;
  return o;
}

// Number of singular values of J below `tol` relative to the largest.
int Nullity(const Eigen::MatrixXd& J, double tol = 1e-9) {
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
  int n = static_cast<int>(J.cols() - s.size());
  for (int i = 0; i < s.size(); ++i) n += s[i] <= tol * s[0];
  return n;
}

// The 4 gauge directions of a swarm at x (3 translations, yaw about the
// origin), stacked over `keys` in order.
Eigen::MatrixXd GaugeDirections(const std::vector<Vector4>& x) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(4 * x.size(), 4);
  for (size_t i = 0; i < x.size(); ++i) {
    G.block<3, 3>(4 * i, 0).setIdentity();
    G.block<4, 1>(4 * i, 3) << -x[i][1], x[i][0], 0.0, 1.0;
  }
  return G;
}

// ---------------------------------------------------------------------------
// Linear-Gaussian swarm: marginalization is exact, so the sliding window must
// reproduce the batch solution and the batch marginal information.

struct AffineSpec {
  std::vector<VariableKey> keys;
  std::vector<Eigen::MatrixXd> A;
  Eigen::VectorXd z;
  KeyframeId newest() const {
    KeyframeId k = 0;
    for (const VariableKey& key : keys) k = std::max(k, key.keyframe);
    return k;
  }
};

class LinearSwarm {
 public:
  LinearSwarm(int drones, int keyframes, unsigned seed) : drones_(drones), keyframes_(keyframes) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    auto random = [&](int rows, int cols) {
      return Eigen::MatrixXd(Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return n(rng); }));
    };
    auto sqrt_info = [&]() {
      Eigen::MatrixXd L = random(4, 4).triangularView<Eigen::Upper>();
      L.diagonal() = L.diagonal().cwiseAbs().array() + 1.0;
      return L;
    };
    for (int d = 0; d < drones; ++d) {
      specs_.push_back({{{d, 0}}, {sqrt_info()}, random(4, 1)});
      for (int k = 0; k + 1 < keyframes; ++k) {
        const Eigen::MatrixXd L = sqrt_info();
        specs_.push_back({{{d, k}, {d, k + 1}}, {-L, L}, random(4, 1)});
        // Full rank, so that the consumed information below is invertible.
        if (k + 2 < keyframes)
          specs_.push_back({{{d, k}, {d, k + 2}}, {random(4, 4), random(4, 4)}, random(4, 1)});
      }
    }
    for (int k = 0; k < keyframes; ++k) {
      for (int d = 0; d + 1 < drones; ++d) {
        specs_.push_back({{{d, k}, {d + 1, k}}, {random(2, 4), random(2, 4)}, random(2, 1)});
        if (k + 1 < keyframes)
          specs_.push_back({{{d + 1, k}, {d, k + 1}}, {random(1, 4), random(1, 4)}, random(1, 1)});
      }
    }
  }

  const std::vector<AffineSpec>& specs() const { return specs_; }
  int Index(const VariableKey& k) const { return 4 * (k.keyframe * drones_ + k.drone); }

  std::unique_ptr<ceres::CostFunction> Cost(const AffineSpec& s) const {
    return std::make_unique<AffineFactor>(s.A, s.z);
  }

  // argmin Σ‖A·x − z‖² over all variables, by dense QR.
  Eigen::VectorXd BatchSolution() const {
    int rows = 0;
    for (const AffineSpec& s : specs_) rows += static_cast<int>(s.z.size());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, 4 * drones_ * keyframes_);
    Eigen::VectorXd z(rows);
    int row = 0;
    for (const AffineSpec& s : specs_) {
      for (size_t i = 0; i < s.keys.size(); ++i) {
        J.block(row, Index(s.keys[i]), s.z.size(), 4) += s.A[i];
      }
      z.segment(row, s.z.size()) = s.z;
      row += static_cast<int>(s.z.size());
    }
    return J.householderQr().solve(z);
  }

  // Information Σ AᵀA of the factors touching any keyframe < `before`, over
  // the variables they touch (in `vars` order, returned).
  Eigen::MatrixXd ConsumedInformation(KeyframeId before, std::vector<VariableKey>* vars,
                                      Eigen::VectorXd* gradient_at_zero) const {
    std::set<VariableKey> touched;
    std::vector<const AffineSpec*> consumed;
    for (const AffineSpec& s : specs_) {
      bool c = false;
      for (const VariableKey& k : s.keys) c = c || k.keyframe < before;
      if (!c) continue;
      consumed.push_back(&s);
      touched.insert(s.keys.begin(), s.keys.end());
    }
    vars->assign(touched.begin(), touched.end());
    std::map<VariableKey, int> col;
    for (size_t i = 0; i < vars->size(); ++i) col[(*vars)[i]] = 4 * static_cast<int>(i);
    const int n = 4 * static_cast<int>(vars->size());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    *gradient_at_zero = Eigen::VectorXd::Zero(n);
    for (const AffineSpec* s : consumed) {
      for (size_t i = 0; i < s->keys.size(); ++i) {
        gradient_at_zero->segment<4>(col[s->keys[i]]) -= s->A[i].transpose() * s->z;
        for (size_t j = 0; j < s->keys.size(); ++j) {
          H.block<4, 4>(col[s->keys[i]], col[s->keys[j]]) += s->A[i].transpose() * s->A[j];
        }
      }
    }
    return H;
  }

 private:
  int drones_, keyframes_;
  std::vector<AffineSpec> specs_;
};

struct LinearCase {
  MarginalizationStrategy strategy;
  WindowGraph::FejView fej_view;
  const char* name;
};

class LinearGaussianTest : public ::testing::TestWithParam<LinearCase> {};

TEST_P(LinearGaussianTest, WindowWithPriorEqualsBatch) {
  constexpr int kDrones = 3, kKeyframes = 24, kWindow = 5;
  const LinearSwarm swarm(kDrones, kKeyframes, 11);
  WindowGraph graph(Options(GetParam().strategy), GetParam().fej_view);
  std::mt19937 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  auto add_keyframe = [&](KeyframeId k) {
    for (int d = 0; d < kDrones; ++d) {
      // Far from the solution, so the linearization points move between steps.
      graph.AddVariable({d, k}, Vector4(n(rng), n(rng), n(rng), 0.1 * n(rng)));
    }
    for (const AffineSpec& s : swarm.specs()) {
      if (s.newest() == k) graph.AddFactor(swarm.Cost(s), s.keys);
    }
  };
  for (KeyframeId k = 0; k < kWindow; ++k) add_keyframe(k);
  for (KeyframeId k = kWindow; k < kKeyframes; ++k) {
    add_keyframe(k);
    graph.Solve();
    const KeyframeId oldest = k - kWindow;
    const MarginalizationTransaction tx = graph.MarginalizeKeyframe(oldest);
    ASSERT_TRUE(tx.prior.has_value());
    EXPECT_EQ(tx.removed_variables.size(), static_cast<size_t>(kDrones));
    EXPECT_EQ(tx.summary.removed_rank, 4 * kDrones);

    // The prior is the batch marginal of everything consumed so far: invert
    // the consumed information, take the kept block, invert back.
    std::vector<VariableKey> vars;
    Eigen::VectorXd g0;
    const Eigen::MatrixXd H = swarm.ConsumedInformation(oldest + 1, &vars, &g0);
    const int num_removed = kDrones * static_cast<int>(oldest + 1);
    const std::vector<VariableKey> kept(vars.begin() + num_removed, vars.end());
    ASSERT_EQ(tx.prior->keys, kept) << "prior must touch exactly the consumed factors' kept keys";
    const int dk = 4 * static_cast<int>(kept.size());
    const Eigen::MatrixXd cov = H.inverse();
    const Eigen::MatrixXd marginal_info = cov.bottomRightCorner(dk, dk).inverse();
    const Eigen::MatrixXd prior_info = tx.prior->Information();
    EXPECT_LT((prior_info - marginal_info).norm(), 1e-9 * marginal_info.norm()) << "step " << k;
    // And its mean is the batch mean of the consumed factors on those keys.
    const Eigen::VectorXd mean = -cov * g0;
    Eigen::VectorXd x_bar(dk);
    for (size_t i = 0; i < kept.size(); ++i) x_bar.segment<4>(4 * i) = tx.prior->x_bar[i];
    const Eigen::VectorXd prior_mean =
        x_bar - prior_info.ldlt().solve(tx.prior->J0.transpose() * tx.prior->r0);
    EXPECT_LT((prior_mean - mean.tail(dk)).norm(), 1e-9 * (1 + mean.norm())) << "step " << k;
  }
  graph.Solve();
  const Eigen::VectorXd batch = swarm.BatchSolution();
  ASSERT_EQ(graph.values().size(), static_cast<size_t>(kDrones * kWindow));
  for (const auto& [key, value] : graph.values()) {
    EXPECT_LT((value - batch.segment<4>(swarm.Index(key))).cwiseAbs().maxCoeff(), 1e-9)
        << key.ToString();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Strategies, LinearGaussianTest,
    ::testing::Values(LinearCase{MarginalizationStrategy::kSchur,
                                 WindowGraph::FejView::kWrappedCost, "Schur"},
                      LinearCase{MarginalizationStrategy::kSchurFej,
                                 WindowGraph::FejView::kWrappedCost, "SchurFejWrapped"},
                      LinearCase{MarginalizationStrategy::kSchurFej,
                                 WindowGraph::FejView::kLinearizationPoints, "SchurFejPoints"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(LinearGaussianTest, DropLosesTheInformation) {
  // Control for the test above: forgetting the factors does not reproduce the
  // batch answer, so matching it is not an accident of the problem.
  constexpr int kDrones = 2, kKeyframes = 12, kWindow = 4;
  const LinearSwarm swarm(kDrones, kKeyframes, 13);
  WindowGraph graph(Options(MarginalizationStrategy::kDrop));
  for (KeyframeId k = 0; k < kKeyframes; ++k) {
    for (int d = 0; d < kDrones; ++d) graph.AddVariable({d, k}, Vector4::Zero());
    for (const AffineSpec& s : swarm.specs()) {
      if (s.newest() == k) graph.AddFactor(swarm.Cost(s), s.keys);
    }
    if (k >= kWindow) {
      const MarginalizationTransaction tx = graph.MarginalizeKeyframe(k - kWindow);
      EXPECT_FALSE(tx.prior.has_value());
      EXPECT_FALSE(tx.removed_factors.empty());
    }
  }
  graph.Solve();
  const Eigen::VectorXd batch = swarm.BatchSolution();
  double worst = 0;
  for (const auto& [key, value] : graph.values()) {
    worst = std::max(worst, (value - batch.segment<4>(swarm.Index(key))).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(worst, 1e-3);
}

// ---------------------------------------------------------------------------
// Nonlinear swarm (VIO + UWB from factors/): gauge and FEJ.

void AddSwarmKeyframe(SwarmScenario& sc, WindowGraph& graph, int k, bool skip = false) {
  for (int d = 0; d < sc.drones(); ++d) {
    graph.AddVariable({d, k}, sc.Perturbed(d, k, 0.3, 0.1));
    if (k > 0) graph.AddFactor(sc.Vio(d, k - 1, k), {{d, k - 1}, {d, k}});
    if (skip && k > 1) graph.AddFactor(sc.Vio(d, k - 2, k), {{d, k - 2}, {d, k}});
  }
  for (int i = 0; i < sc.drones(); ++i) {
    for (int j = i + 1; j < sc.drones(); ++j) graph.AddFactor(sc.Range(i, j, k), {{i, k}, {j, k}});
  }
}

ceres::Solver::Options QuickOptions(int iterations = 10) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  o.max_num_iterations = iterations;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  return o;
}

TEST(GaugeTest, SchurPreservesTheFourDimensionalNullspace) {
  SwarmScenario sc(3, 10, 21);
  WindowGraph graph(Options(MarginalizationStrategy::kSchur));
  for (int k = 0; k < 5; ++k) AddSwarmKeyframe(sc, graph, k);
  graph.Solve(QuickOptions());
  ASSERT_EQ(Nullity(graph.CeresJacobian()), 4) << "no anchor: x, y, z and yaw are free";

  const MarginalizationTransaction tx = graph.MarginalizeKeyframe(0);
  ASSERT_TRUE(tx.prior.has_value());
  // Kf 0 is pinned to kf 1 by VIO; only its 3 ranges survive, moved onto kf 1.
  EXPECT_EQ(tx.prior->keys.size(), 3u);
  EXPECT_EQ(tx.prior->rank(), 3);
  // The prior is blind to the gauge at its linearization point...
  const Eigen::MatrixXd G = GaugeDirections(tx.prior->x_bar);
  EXPECT_LT((tx.prior->J0 * G).norm(), 1e-9 * tx.prior->J0.norm() * G.norm());
  // ...and the window, linearized where the prior was made, keeps all four.
  EXPECT_EQ(Nullity(graph.CeresJacobian()), 4);
}

class FejGaugeTest : public ::testing::TestWithParam<MarginalizationStrategy> {};

TEST_P(FejGaugeTest, NullspaceAfterTheEstimateMoves) {
  const bool fej = GetParam() == MarginalizationStrategy::kSchurFej;
  SwarmScenario sc(3, 12, 22);
  WindowGraph graph(Options(GetParam()));
  for (int k = 0; k < 5; ++k) AddSwarmKeyframe(sc, graph, k);
  graph.Solve(QuickOptions());
  for (int k = 5; k < 10; ++k) {
    graph.MarginalizeKeyframe(k - 5);
    AddSwarmKeyframe(sc, graph, k);
    graph.Solve(QuickOptions());  // moves the prior's variables off x̄
    const Eigen::MatrixXd J = graph.CeresJacobian();
    // FEJ keeps the four unobservable directions unobservable; plain Schur
    // combines Jacobians taken at two estimates and "observes" the yaw.
    EXPECT_EQ(Nullity(J), fej ? 4 : 3) << "after marginalizing keyframe " << k - 5;
  }
}

INSTANTIATE_TEST_SUITE_P(Strategies, FejGaugeTest,
                         ::testing::Values(MarginalizationStrategy::kSchur,
                                           MarginalizationStrategy::kSchurFej),
                         [](const auto& info) { return ToString(info.param); });

TEST(FejTest, FirstEstimatesStayPutAndBothViewsAgree) {
  SwarmScenario sc_a(3, 12, 23), sc_b(3, 12, 23);
  WindowGraph wrapped(Options(MarginalizationStrategy::kSchurFej),
                      WindowGraph::FejView::kWrappedCost);
  WindowGraph points(Options(MarginalizationStrategy::kSchurFej),
                     WindowGraph::FejView::kLinearizationPoints);
  for (int k = 0; k < 5; ++k) {
    AddSwarmKeyframe(sc_a, wrapped, k, /*skip=*/true);
    AddSwarmKeyframe(sc_b, points, k, /*skip=*/true);
  }
  std::map<VariableKey, Vector4> first;
  for (int k = 5; k < 11; ++k) {
    wrapped.Solve(QuickOptions());
    points.Solve(QuickOptions());
    const MarginalizationTransaction a = wrapped.MarginalizeKeyframe(k - 5);
    const MarginalizationTransaction b = points.MarginalizeKeyframe(k - 5);
    ASSERT_TRUE(a.prior && b.prior);
    ASSERT_EQ(a.prior->keys, b.prior->keys);
    EXPECT_LT((a.prior->J0 - b.prior->J0).norm(), 1e-9 * a.prior->J0.norm());
    EXPECT_LT((a.prior->r0 - b.prior->r0).norm(), 1e-9 * (1 + a.prior->r0.norm()));
    for (size_t i = 0; i < a.prior->keys.size(); ++i) {
      const VariableKey& key = a.prior->keys[i];
      auto [it, inserted] = first.emplace(key, a.prior->x_bar[i]);
      // A key's x̄ is its value when it first entered a prior, never updated.
      EXPECT_EQ(a.prior->x_bar[i], it->second) << key.ToString();
      EXPECT_EQ(b.prior->x_bar[i], it->second) << key.ToString();
      if (!inserted) {
        EXPECT_GT((wrapped.values().at(key) - it->second).norm(), 1e-6)
            << "estimate did not move: the test would not see a wrong x̄";
      }
    }
    AddSwarmKeyframe(sc_a, wrapped, k, true);
    AddSwarmKeyframe(sc_b, points, k, true);
  }
}

TEST(FejTest, PriorGradientAtTheCurrentEstimateIsTheSchurGradient) {
  // Under FEJ the prior is written around x̄ ≠ x; its gradient at x must still
  // be b* of the system linearized at x (with FEJ Jacobians).
  SwarmScenario sc(2, 8, 24);
  WindowGraph graph(Options(MarginalizationStrategy::kSchurFej));
  for (int k = 0; k < 4; ++k) AddSwarmKeyframe(sc, graph, k, true);
  graph.AddFactor(sc.Anchor(0, 0), {{0, 0}});
  graph.Solve(QuickOptions());
  graph.MarginalizeKeyframe(0);
  AddSwarmKeyframe(sc, graph, 4, true);
  graph.Solve(QuickOptions());

  const std::vector<VariableKey> removed = {{0, 1}, {1, 1}};
  const std::vector<FactorView> views = graph.ViewsTouching(removed);
  const MarginalizationTransaction tx =
      Marginalize(views, removed, Options(MarginalizationStrategy::kSchurFej));
  ASSERT_TRUE(tx.prior);
  std::vector<VariableKey> ordering = removed;
  ordering.insert(ordering.end(), tx.prior->keys.begin(), tx.prior->keys.end());
  const NormalEquations ne = BuildNormalEquations(views, ordering, graph.first_estimates());
  const SchurComplementResult schur = SchurComplement(ne.H, ne.b, 8, 1e-8);
  Eigen::VectorXd x(tx.prior->dim());
  bool moved = false;
  for (size_t i = 0; i < tx.prior->keys.size(); ++i) {
    x.segment<4>(4 * i) = graph.values().at(tx.prior->keys[i]);
    moved = moved || (x.segment<4>(4 * i) - tx.prior->x_bar[i]).norm() > 1e-6;
  }
  ASSERT_TRUE(moved) << "x̄ = x: the re-centering would not be exercised";
  const Eigen::VectorXd gradient = tx.prior->J0.transpose() * tx.prior->Residual(x);
  EXPECT_LT((gradient - schur.b).norm(), 1e-7 * schur.b.norm());
  EXPECT_LT((tx.prior->Information() - schur.H).norm(), 1e-9 * schur.H.norm());
}

// ---------------------------------------------------------------------------
// Long run: the prior stays bounded.

class LongRunTest : public ::testing::TestWithParam<MarginalizationStrategy> {};

TEST_P(LongRunTest, PriorStaysBoundedOver500Steps) {
  constexpr int kDrones = 3, kWindow = 10, kSteps = 500;
  SwarmScenario sc(kDrones, kSteps + kWindow + 1, 31);
  WindowGraph graph(Options(GetParam()));
  for (int k = 0; k < kWindow; ++k) AddSwarmKeyframe(sc, graph, k, /*skip=*/true);
  graph.AddFactor(sc.Anchor(0, 0), {{0, 0}});
  graph.Solve(QuickOptions());
  size_t steady_factors = 0;
  int steady_rank = -1;
  size_t max_keys = 0;
  for (int step = 0; step < kSteps; ++step) {
    const int oldest = step;
    const MarginalizationTransaction tx = graph.MarginalizeKeyframe(oldest);
    ASSERT_TRUE(tx.prior.has_value()) << "step " << step;
    const MarginalPrior& p = *tx.prior;
    // VIO reaches two keyframes ahead: the prior can only touch those.
    ASSERT_LE(p.keys.size(), static_cast<size_t>(2 * kDrones)) << "step " << step;
    for (const VariableKey& key : p.keys) {
      ASSERT_TRUE(key.keyframe == oldest + 1 || key.keyframe == oldest + 2) << key.ToString();
    }
    ASSERT_EQ(p.dim(), 4 * static_cast<int>(p.keys.size()));
    ASSERT_LE(p.rank(), p.dim());
    ASSERT_TRUE(p.J0.allFinite() && p.r0.allFinite());
    for (const Vector4& xb : p.x_bar) ASSERT_TRUE(xb.allFinite());
    ASSERT_EQ(tx.summary.removed_rank, 4 * kDrones);
    max_keys = std::max(max_keys, p.keys.size());
    if (step >= 2) {
      EXPECT_EQ(p.keys.size(), static_cast<size_t>(2 * kDrones)) << "step " << step;
      if (steady_rank < 0) steady_rank = p.rank();
      EXPECT_EQ(p.rank(), steady_rank) << "step " << step;
    }

    AddSwarmKeyframe(sc, graph, oldest + kWindow, true);
    if (step >= 2) {
      if (steady_factors == 0) steady_factors = graph.num_factors();
      EXPECT_EQ(graph.num_factors(), steady_factors) << "step " << step;
    }
    graph.Solve(QuickOptions(5));
  }
  EXPECT_EQ(max_keys, static_cast<size_t>(2 * kDrones));
  // The window still makes sense: each drone's estimated motion matches truth.
  const int last = kSteps + kWindow - 1;
  for (int d = 0; d < kDrones; ++d) {
    for (int k = kSteps; k < last; ++k) {
      const Pose4 est = Between(Pose4::FromVector(graph.values().at({d, k})),
                                Pose4::FromVector(graph.values().at({d, k + 1})));
      const Pose4 truth = Between(sc.truth(d, k), sc.truth(d, k + 1));
      EXPECT_LT((est.p() - truth.p()).norm(), 0.1) << d << "@" << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Strategies, LongRunTest,
                         ::testing::Values(MarginalizationStrategy::kSchur,
                                           MarginalizationStrategy::kSchurFej),
                         [](const auto& info) { return ToString(info.param); });

// ---------------------------------------------------------------------------
// Degenerate and bookkeeping cases.

struct PointFixture {
  // A removed pose observed by ranges only: its yaw is never observed, and
  // with fewer than 3 ranges not even its position.
  std::vector<Vector4> anchors;
  Vector4 point{0.5, 0.4, 0.3, 0.2};
  std::vector<std::unique_ptr<UwbRangeFactor>> ranges;
  std::vector<FactorView> views;

  explicit PointFixture(int num_ranges) {
    for (int i = 0; i < num_ranges; ++i) {
      anchors.push_back(Vector4(3.0 * std::cos(i * 1.9), 3.0 * std::sin(i * 1.9), i % 2, 0.1 * i));
    }
    for (int i = 0; i < num_ranges; ++i) {
      RangeObservation m;
      m.range_m = (anchors[i].head<3>() - point.head<3>()).norm() + 0.05 * (i - 1);
      m.sigma_m = 0.1;
      ranges.push_back(std::make_unique<UwbRangeFactor>(m));
      FactorView v;
      v.id = i;
      v.cost = ranges.back().get();
      v.keys = {VariableKey{9, 0}, VariableKey{i, 1}};
      v.values = {point.data(), anchors[i].data()};
      views.push_back(v);
    }
  }
};

TEST(DegenerateTest, TwoRangesToAnUnknownPointCarryNoInformation) {
  const PointFixture fx(2);
  const MarginalizationTransaction tx =
      Marginalize(fx.views, {VariableKey{9, 0}}, Options(MarginalizationStrategy::kSchur));
  EXPECT_EQ(tx.summary.removed_rank, 2);
  // The point can always sit on the circle that fits both ranges.
  EXPECT_FALSE(tx.prior.has_value());
  EXPECT_EQ(tx.removed_factors, std::vector<FactorId>({0, 1}));
  EXPECT_EQ(tx.removed_variables, std::vector<VariableKey>({VariableKey{9, 0}}));
}

TEST(DegenerateTest, RankDeficientRemovedBlockGivesAFiniteExactPrior) {
  const PointFixture fx(5);
  const std::vector<VariableKey> removed = {VariableKey{9, 0}};
  const MarginalizationTransaction tx =
      Marginalize(fx.views, removed, Options(MarginalizationStrategy::kSchur));
  // Yaw unobserved: H_mm has rank 3 of 4. Five ranges, three spent on the
  // point's position, two left for the anchors.
  EXPECT_EQ(tx.summary.removed_rank, 3);
  ASSERT_TRUE(tx.prior.has_value());
  EXPECT_EQ(tx.prior->rank(), 2);
  EXPECT_TRUE(tx.prior->J0.allFinite() && tx.prior->r0.allFinite());
  // Same as eliminating only the observed position (yaw has no Jacobian).
  std::vector<VariableKey> ordering = removed;
  ordering.insert(ordering.end(), tx.prior->keys.begin(), tx.prior->keys.end());
  NormalEquations ne = BuildNormalEquations(fx.views, ordering);
  ASSERT_LT(ne.H.row(3).norm(), 1e-12) << "the point's yaw should be unobserved";
  Eigen::MatrixXd H = ne.H;
  H(3, 3) = 1.0;  // any value: nothing couples to it
  const int dk = static_cast<int>(H.rows()) - 4;
  const Eigen::MatrixXd Hs = H.bottomRightCorner(dk, dk) - H.bottomLeftCorner(dk, 4) *
                                                               H.topLeftCorner(4, 4).inverse() *
                                                               H.topRightCorner(4, dk);
  EXPECT_LT((tx.prior->Information() - Hs).norm(), 1e-9 * Hs.norm());
}

TEST(BookkeepingTest, DropRemovesEverythingAndAddsNothing) {
  const PointFixture fx(4);
  const MarginalizationTransaction tx = Marginalize(
      fx.views, {VariableKey{9, 0}, VariableKey{9, 0}}, Options(MarginalizationStrategy::kDrop));
  EXPECT_FALSE(tx.prior.has_value());
  EXPECT_EQ(tx.removed_variables.size(), 1u);
  EXPECT_EQ(tx.removed_factors.size(), 4u);
}

TEST(BookkeepingTest, ConstantVariablesAreNotStates) {
  PointFixture fx(4);
  for (FactorView& v : fx.views) v.constant = {false, v.keys[1].drone == 0};
  const MarginalizationTransaction tx =
      Marginalize(fx.views, {VariableKey{9, 0}}, Options(MarginalizationStrategy::kSchur));
  ASSERT_TRUE(tx.prior.has_value());
  for (const VariableKey& k : tx.prior->keys) EXPECT_NE(k.drone, 0);
  EXPECT_EQ(tx.summary.kept_dim, 12);
  // The fixed anchor still helps: 4 ranges, 3 spent on the point, 1 left.
  EXPECT_EQ(tx.prior->rank(), 1);
}

TEST(BookkeepingTest, RejectsInconsistentViews) {
  PointFixture fx(3);
  const std::vector<VariableKey> removed = {VariableKey{9, 0}};
  const MarginalizationOptions schur = Options(MarginalizationStrategy::kSchur);
  {
    std::vector<FactorView> views = fx.views;
    Vector4 other = fx.point + Vector4::Constant(1e-3);
    views[1].values[0] = other.data();
    EXPECT_THROW(Marginalize(views, removed, schur), std::invalid_argument);
  }
  {
    std::vector<FactorView> views = fx.views;
    views[2].constant = {true, false};
    EXPECT_THROW(Marginalize(views, removed, schur), std::invalid_argument);
  }
  {
    std::vector<FactorView> views = fx.views;
    views[0].linearization_points = {fx.point, std::nullopt};
    views[1].linearization_points = {fx.point + Vector4::Constant(0.1), std::nullopt};
    EXPECT_NO_THROW(Marginalize(views, removed, schur)) << "kSchur ignores first estimates";
    EXPECT_THROW(Marginalize(views, removed, Options(MarginalizationStrategy::kSchurFej)),
                 std::invalid_argument);
  }
  {
    MarginalizationOptions bad = schur;
    bad.eigenvalue_threshold = 1.5;
    EXPECT_THROW(Marginalize(fx.views, removed, bad), std::invalid_argument);
  }
}

TEST(BookkeepingTest, SchurPriorIsWrittenAroundTheCurrentEstimate) {
  const PointFixture fx(5);
  const MarginalizationTransaction tx =
      Marginalize(fx.views, {VariableKey{9, 0}}, Options(MarginalizationStrategy::kSchur));
  ASSERT_TRUE(tx.prior.has_value());
  for (size_t i = 0; i < tx.prior->keys.size(); ++i) {
    EXPECT_EQ(tx.prior->x_bar[i], fx.anchors[tx.prior->keys[i].drone]);
  }
}

}  // namespace
}  // namespace swarmfuse::marginalization
