// A label swap where two alike drones cross in drone 0's image (issue #13).
//
// sim/scenarios/crossing_pair.yaml flies drones 1 and 2 past each other in
// front of drone 0, one 1.5 m behind the other. At the first crossing after
// drone 0 has placed both, its two frontend tracks are made to jump to each
// other's drone from then on, as a tracker may when one box passes over the
// other: each track keeps the label of the drone it left. The ID matching
// must take the labels back within kCorrectionS. With labels kept whatever
// the disparity, the swap stays: that run shows the check can fail.
//
// Rendering 40 s of three cameras takes about 12 s: label `long`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <utility>

#include "apps/frontend_detections.h"
#include "apps/run_config.h"
#include "eval/labels.h"
#include "sim/scenario.h"

namespace swarmfuse::apps {
namespace {

constexpr double kCorrectionS = 0.5;  // the stated time
constexpr double kAfterS = 3.0;       // scored after the swap
constexpr double kCrossingDeg = 6.0;  // bearings this close: one box over the other
constexpr uint64_t kSeed = 33;        // no training or tuning seed

struct Crossing {
  Time t = 0.0;
  int track_of_1 = -1, track_of_2 = -1;  // drone 0's tracks on each, then
};

// The first time after t0 when drone 0 detects drones 1 and 2 on bearings
// within kCrossingDeg, with the tracks on each.
std::optional<Crossing> FirstCrossing(const SwarmLog& log, Time t0) {
  std::map<Time, std::map<DroneId, std::pair<int, double>>> seen;  // t → drone → (track, bearing)
  for (size_t i = 0; i < log.detections.size(); ++i) {
    const Detection& d = log.detections[i];
    const DroneId drawn = log.detection_truth[i].drone;
    if (d.observer != 0 || d.t < t0 || (drawn != 1 && drawn != 2)) continue;
    seen[d.t][drawn] = {d.track_id, std::atan2(d.p.y(), d.p.x())};
  }
  for (const auto& [t, by] : seen) {
    if (by.size() != 2) continue;
    const auto& [track1, b1] = by.at(1);
    const auto& [track2, b2] = by.at(2);
    if (track1 != track2 && std::abs(b1 - b2) * 180 / M_PI < kCrossingDeg) {
      return Crossing{t, track1, track2};
    }
  }
  return std::nullopt;
}

// From c.t on, drone 0's two tracks see each other's drone (the truth rows
// follow the detections: the same drone drawn, under the other track id).
void SwapTracks(SwarmLog* log, const Crossing& c) {
  auto swap_id = [&](DroneId observer, Time t, int* track) {
    if (observer != 0 || t < c.t) return;
    if (*track == c.track_of_1) {
      *track = c.track_of_2;
    } else if (*track == c.track_of_2) {
      *track = c.track_of_1;
    }
  };
  for (Detection& d : log->detections) swap_id(d.observer, d.t, &d.track_id);
  for (DetectionTruth& tr : log->detection_truth) swap_id(tr.observer, tr.t, &tr.track_id);
}

struct SwapScore {
  size_t labelled = 0, wrong_late = 0;  // after c.t + kCorrectionS
  double last_wrong_s = -1;             // after c.t; -1: none wrong
};

// Estimator 0's labels of drone 0's swapped tracks in [c.t, c.t + kAfterS).
SwapScore ScoreSwap(const eval::ReplayResult& r, const SwarmLog& log, const Crossing& c) {
  const eval::DetectionTruthIndex truth(log.detection_truth);
  SwapScore s;
  for (const DetectionLabel& l : r.detection_labels) {
    if (l.estimator != 0 || l.observer != 0 || l.t < c.t || l.t >= c.t + kAfterS) continue;
    if (l.track_id != c.track_of_1 && l.track_id != c.track_of_2) continue;
    const std::optional<DroneId> drawn = truth.Drawn(l.t, l.observer, l.track_id);
    if (!drawn || *drawn == kAnonymousDrone || l.label == kAnonymousDrone) continue;
    const bool late = l.t >= c.t + kCorrectionS;
    s.labelled += late;
    if (l.label == *drawn) continue;
    s.wrong_late += late;
    s.last_wrong_s = l.t - c.t;
  }
  return s;
}

TEST(FrontendCrossingTest, ASwapAtACrossingIsCorrectedWithinHalfASecond) {
  sim::Scenario scenario = sim::LoadScenarioFile(SWARMFUSE_SCENARIO_DIR "/crossing_pair.yaml");
  scenario.sensors.detection.source = sim::DetectionSource::kFrontend;
  SwarmLog log = SimulateScenarioLog(scenario, kSeed, {}, {});
  ASSERT_EQ(log.detection_truth.size(), log.detections.size());

  RunConfig config = PresetConfig("proposed");
  const eval::ReplayResult before = RunMethod(log, config);
  Time placed = 0;  // when drone 0 has placed both
  for (const InitEvent& e : before.init_events) {
    if (e.observer == 0) placed = std::max(placed, e.t);
  }
  ASSERT_GT(placed, 0.0) << "drone 0 placed neither drone";
  const std::optional<Crossing> c = FirstCrossing(log, placed + 1.0);
  ASSERT_TRUE(c) << "no crossing in drone 0's image after " << placed << " s";
  SwapTracks(&log, *c);

  const SwapScore fixed = ScoreSwap(RunMethod(log, config), log, *c);
  std::printf(
      "swap at %.2f s (tracks %d, %d): last wrong label %.2f s after; %zu of %zu wrong "
      "later\n",
      c->t, c->track_of_1, c->track_of_2, fixed.last_wrong_s, fixed.wrong_late, fixed.labelled);
  EXPECT_GT(fixed.labelled, 20u);
  EXPECT_LT(fixed.last_wrong_s, kCorrectionS);
  EXPECT_EQ(fixed.wrong_late, 0u);

  // Labels kept whatever the disparity: the swap is never undone.
  config.estimator.association.match_gate_m = 100.0;
  config.estimator.association.relabel_margin_m = 1e9;
  const SwapScore kept = ScoreSwap(RunMethod(log, config), log, *c);
  EXPECT_GT(kept.wrong_late, kept.labelled / 2);
}

}  // namespace
}  // namespace swarmfuse::apps
