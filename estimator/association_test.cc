#include "estimator/association.h"

#include <gtest/gtest.h>

namespace swarmfuse {
namespace {

VioSample At(DroneId d, const Eigen::Vector3d& p) {
  VioSample s;
  s.drone = d;
  s.p = p;
  return s;
}

Detection Anonymous(DroneId observer, const Eigen::Vector3d& p) {
  Detection d;
  d.observer = observer;
  d.target = kAnonymousDrone;
  d.p = p;
  return d;
}

// Drone 0 at the origin; 1 and 2 initialized with identity alignments at
// x = 3 and y = 3; drone 3 seen but not initialized.
struct Swarm {
  Swarm() : drones(0) {
    for (DroneId d : {1, 2}) {
      drones[d].initialized = true;
      drones[d].alignment = Pose4();
    }
    drones[3].initialized = false;
    vio = {{0, At(0, {0, 0, 0})},
           {1, At(1, {3, 0, 0})},
           {2, At(2, {0, 3, 0})},
           {3, At(3, {-3, 0, 0})}};
  }
  DroneStates drones;
  std::map<DroneId, VioSample> vio;
};

TEST(AssociationTest, MatchesEachAnonymousDetectionToTheNearestPrediction) {
  const Swarm s;
  Association a(AssociationOptions{});
  Detection known = Anonymous(0, {1, 1, 1});
  known.target = 2;
  const auto out =
      a.Resolve({Anonymous(0, {0.1, 2.9, 0}), Anonymous(0, {3.2, 0, 0.1}), known}, s.vio, s.drones);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].target, 2) << "identified detections pass through first";
  EXPECT_EQ(out[1].target, 2) << "least disparity (0.14 m) first";
  EXPECT_EQ(out[2].target, 1);
  EXPECT_DOUBLE_EQ(out[2].p.x(), 3.2);
}

TEST(AssociationTest, OneToOneUnderTheGateAndUninitializedDronesAreNoCandidates) {
  const Swarm s;
  Association a(AssociationOptions{0.6});
  const auto out = a.Resolve({Anonymous(0, {3.1, 0, 0}), Anonymous(0, {2.8, 0, 0}),
                              Anonymous(0, {-3, 0, 0}), Anonymous(0, {5, 5, 5})},
                             s.vio, s.drones);
  ASSERT_EQ(out.size(), 1u) << "one detection per drone; drone 3 and outliers unmatched";
  EXPECT_EQ(out[0].target, 1);
  EXPECT_DOUBLE_EQ(out[0].p.x(), 3.1);
}

TEST(AssociationTest, AnUninitializedObserverCannotPlaceItsDetections) {
  const Swarm s;
  Association a(AssociationOptions{});
  EXPECT_TRUE(a.Resolve({Anonymous(3, {6, 0, 0})}, s.vio, s.drones).empty());
}

Detection Tracked(DroneId observer, const Eigen::Vector3d& p, int track, Time t) {
  Detection d = Anonymous(observer, p);
  d.track_id = track;
  d.t = t;
  return d;
}

TEST(AssociationTest, ATrackKeepsItsLabelWhileItsDroneStaysNearest) {
  Swarm s;
  s.vio[2] = At(2, {3, 0.4, 0});  // drones 1 and 2 0.4 m apart
  Association a(AssociationOptions{});
  auto out = a.Resolve({Tracked(0, {3.0, 0.05, 0}, 7, 0.0)}, s.vio, s.drones);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].target, 1);
  // Now nearer drone 2, but by less than relabel_margin_m: the label holds.
  out = a.Resolve({Tracked(0, {3.0, 0.25, 0}, 7, 0.05)}, s.vio, s.drones);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].target, 1);
  EXPECT_EQ(a.counters().kept, 1u);
  // A new track at the same place is matched by least disparity.
  out = a.Resolve({Tracked(0, {3.0, 0.25, 0}, 8, 0.1)}, s.vio, s.drones);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].target, 2);
}

TEST(AssociationTest, ASwappedTrackIsRelabelledAndRecorded) {
  Swarm s;
  Association a(AssociationOptions{});
  a.Resolve({Tracked(0, {3.0, 0, 0}, 4, 0.0)}, s.vio, s.drones);
  // The tracker jumped onto drone 2 (0.05 m from it, 4.2 m from drone 1).
  const auto out = a.Resolve({Tracked(0, {0.05, 3.0, 0}, 4, 0.05)}, s.vio, s.drones);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].target, 2);
  EXPECT_EQ(a.counters().relabelled, 1u);
  const std::vector<DetectionLabel> labels = a.TakeLabels();
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels[0].label, 1);
  EXPECT_EQ(labels[1].label, 2);
  EXPECT_EQ(labels[1].track_id, 4);
  EXPECT_FALSE(labels[1].kept);
  EXPECT_TRUE(a.TakeLabels().empty());
}

TEST(AssociationTest, RefusedAndUnplacedDetectionsAreCountedAndHandedBack) {
  const Swarm s;
  Association a(AssociationOptions{});
  std::vector<Detection> unresolved;
  const auto out =
      a.Resolve({Anonymous(0, {5, 5, 5}), Anonymous(3, {6, 0, 0})}, s.vio, s.drones, &unresolved);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(a.counters().refused, 1u) << "no drone within the gate";
  EXPECT_EQ(a.counters().unplaced, 1u) << "observer 3 is not initialized";
  EXPECT_EQ(unresolved.size(), 2u);
}

}  // namespace
}  // namespace swarmfuse
