#include "sim/formation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "sim/scenario.h"

namespace swarmfuse::sim {
namespace {

double MinPairDistance(const std::vector<Eigen::Vector2d>& p) {
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) d = std::min(d, (p[i] - p[j]).norm());
  }
  return d;
}

TEST(FormationSlotsTest, NearestNeighboursAreSpacingApartAndCentred) {
  for (FormationShape shape : {FormationShape::kLine, FormationShape::kColumn, FormationShape::kV,
                               FormationShape::kTriangle, FormationShape::kSquare,
                               FormationShape::kPentagon, FormationShape::kCircle}) {
    for (int n : {2, 3, 4, 5, 6, 9}) {
      std::vector<Eigen::Vector2d> slots;
      try {
        slots = FormationSlots(shape, n, 1.7);
      } catch (const std::invalid_argument&) {
        // Only shapes that cannot hold n drones may refuse.
        EXPECT_TRUE((shape == FormationShape::kSquare && n < 4) ||
                    (shape == FormationShape::kPentagon && n != 5))
            << FormationShapeName(shape) << " " << n;
        continue;
      }
      ASSERT_EQ(static_cast<int>(slots.size()), n);
      EXPECT_NEAR(MinPairDistance(slots), 1.7, 1e-9) << FormationShapeName(shape) << " " << n;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const auto& s : slots) c += s;
      EXPECT_LT(c.norm() / n, 1e-12);
    }
  }
  // Shapes are what they say.
  const auto line = FormationSlots(FormationShape::kLine, 5, 2.0);
  for (const auto& s : line) EXPECT_NEAR(s.x(), 0.0, 1e-12);
  const auto column = FormationSlots(FormationShape::kColumn, 5, 2.0);
  for (const auto& s : column) EXPECT_NEAR(s.y(), 0.0, 1e-12);
  const auto pent = FormationSlots(FormationShape::kPentagon, 5, 2.0);
  for (const auto& s : pent) EXPECT_NEAR(s.norm(), 1.0 / std::sin(M_PI / 5), 1e-9);
}

TEST(FormationSlotsTest, ParsesNames) {
  for (const std::string& n : FormationShapeNames()) {
    ASSERT_TRUE(ParseFormationShape(n).has_value());
    EXPECT_EQ(FormationShapeName(*ParseFormationShape(n)), n);
  }
  EXPECT_FALSE(ParseFormationShape("hexagon").has_value());
}

TEST(MinSeparationTest, LinearMatchesBruteForce) {
  const Eigen::Vector3d a0(0, 0, 0), a1(4, 0, 0), b0(4, 1, 0), b1(0, -1, 0.5);
  double brute = 1e9;
  for (int k = 0; k <= 100000; ++k) {
    const double s = k / 100000.0;
    brute = std::min(brute, ((a0 + s * (a1 - a0)) - (b0 + s * (b1 - b0))).norm());
  }
  EXPECT_NEAR(MinSeparationLinear(a0, a1, b0, b1), brute, 1e-6);
  EXPECT_LT(MinSeparationLinear(a0, a1, b0, b1), 0.3);  // they nearly meet midway
  // Parallel motion keeps the initial distance.
  EXPECT_NEAR(
      MinSeparationLinear(a0, a1, a0 + Eigen::Vector3d(0, 2, 0), a1 + Eigen::Vector3d(0, 2, 0)),
      2.0, 1e-12);
}

TEST(AssignSlotsTest, MaximizesMinimumSeparation) {
  // Two drones swapping sides would collide; the assignment avoids it.
  const std::vector<Eigen::Vector3d> from = {{0, 0, 1}, {2, 0, 1}, {4, 0, 1}};
  const std::vector<Eigen::Vector3d> to = {{4, 0.1, 1}, {2, 0.1, 1}, {0, 0.1, 1}};
  const std::vector<int> perm = AssignSlots(from, to);
  std::vector<Eigen::Vector3d> dest(3);
  for (int i = 0; i < 3; ++i) dest[i] = to[perm[i]];
  const double chosen = MinSeparationTransition(from, dest);
  std::vector<int> p = {0, 1, 2};
  do {
    std::vector<Eigen::Vector3d> d(3);
    for (int i = 0; i < 3; ++i) d[i] = to[p[i]];
    EXPECT_LE(MinSeparationTransition(from, d), chosen + 1e-12);
  } while (std::next_permutation(p.begin(), p.end()));
  EXPECT_GT(chosen, 1.9);
}

// The built-in formation flight keeps drones apart, hovers for real between
// switches, and goes through every kind of formation the paper flies.
TEST(FiveDroneFormationTest, SeparationHoversAndShapes) {
  const Scenario s = BuiltinScenario("five_drone_formation");
  ASSERT_TRUE(s.formation.has_value());
  const Flight flight = PlanFlight(s);
  EXPECT_EQ(flight.size(), 5u);
  EXPECT_GE(flight.duration(), 120.0);
  EXPECT_LE(flight.duration(), 180.0);
  const SeparationReport r = MinSeparation(flight, 0.01);
  EXPECT_GE(r.min_distance_m, 1.2) << "drones " << r.a << "," << r.b << " at t=" << r.t;

  // Hover phases: all drones exactly still for ≥ 5 s, several times.
  int hovers = 0;
  double still_since = 0.0;
  bool still = true;
  for (double t = 0.0; t <= flight.duration() + 1e-9; t += 0.01) {
    bool now_still = true;
    for (size_t i = 0; i < flight.size(); ++i) {
      now_still = now_still && flight.State(i, t).v.norm() == 0.0;
    }
    if (now_still && !still) still_since = t;
    if (!now_still && still && t - still_since >= 5.0) ++hovers;
    still = now_still;
  }
  if (still && flight.duration() - still_since >= 5.0) ++hovers;
  EXPECT_GE(hovers, 8);

  std::vector<FormationShape> shapes;
  for (const FormationStep& st : s.formation->steps) shapes.push_back(st.shape);
  for (FormationShape want : {FormationShape::kLine, FormationShape::kColumn, FormationShape::kV,
                              FormationShape::kSquare, FormationShape::kPentagon}) {
    EXPECT_NE(std::find(shapes.begin(), shapes.end(), want), shapes.end())
        << FormationShapeName(want);
  }
}

TEST(FiveDroneSequentialTest, OneDroneMovesAtATimeThroughTheSameFormations) {
  const Scenario lock = BuiltinScenario("five_drone_formation");
  const Scenario seq = BuiltinScenario("five_drone_sequential");
  ASSERT_EQ(seq.formation->switching, FormationPlan::Switching::kSequential);
  const Flight fl = PlanFlight(lock), fs = PlanFlight(seq);
  ASSERT_EQ(fs.size(), 5u);
  EXPECT_GT(fs.duration(), fl.duration() + 30.0);  // the switches take turns
  EXPECT_GE(MinSeparation(fs, 0.01).min_distance_m, 1.2);
  int max_moving = 0, moving_steps = 0;
  for (double t = 0.0; t <= fs.duration(); t += 0.01) {
    int moving = 0;
    for (size_t i = 0; i < fs.size(); ++i) moving += fs.State(i, t).v.norm() > 0.0;
    max_moving = std::max(max_moving, moving);
    moving_steps += moving > 0;
  }
  EXPECT_EQ(max_moving, 1);
  EXPECT_GT(moving_steps, 1000);  // it does fly
  // Every drone ends where it ends in the lockstep flight: same slots.
  for (size_t i = 0; i < fs.size(); ++i) {
    const Eigen::Vector3d a = fl.State(fl.IndexOf(fs.ids()[i]), fl.duration()).p;
    const Eigen::Vector3d b = fs.State(i, fs.duration()).p;
    EXPECT_LT((a - b).norm(), 1e-6) << "drone " << fs.ids()[i];
  }
}

// A line of `drones` that flips end to end (heading +180°), with fixed slots:
// the end drones swap through each other.
Scenario MirroredLine(const std::string& name, std::vector<DroneId> drones,
                      FormationPlan::Switching switching) {
  Scenario s;
  s.name = name;
  FormationPlan f;
  f.drones = std::move(drones);
  f.auto_assign = false;
  f.stagger_m = 0.0;
  f.switching = switching;
  FormationStep a, b;
  a.shape = b.shape = FormationShape::kLine;
  b.heading_deg = 180.0;
  f.steps = {a, b};
  s.formation = f;
  return s;
}

TEST(FormationPlanTest, SequentialSwitchWithNoSafeOrderIsRejected) {
  // Two drones swap: whoever goes first flies into the other.
  const Scenario s = MirroredLine("swap", {0, 1}, FormationPlan::Switching::kSequential);
  try {
    PlanFlight(s);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("no drone can fly next"), std::string::npos) << e.what();
  }
}

TEST(FormationPlanTest, TooTightSwitchIsRejectedWithClearError) {
  Scenario s = MirroredLine("tight", {0, 1, 2}, FormationPlan::Switching::kLockstep);
  try {
    PlanFlight(s);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("formation step 1"), std::string::npos) << e.what();
  }
  // With automatic assignment the same switch is flown safely.
  s.formation->auto_assign = true;
  EXPECT_GE(MinSeparation(PlanFlight(s)).min_distance_m, 1.9);
}

}  // namespace
}  // namespace swarmfuse::sim
