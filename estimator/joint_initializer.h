// JointInitializer: places the last two unplaced drones a and b together.
//
// Anonymous sightings of two unplaced drones can only be used one drone at
// a time when something labels them (AlignmentInitializer: a range that
// singles one out). Where k's ranges to a and b stay alike, as in a swarm
// flying in step, nothing does, and the drones wait for the ranges alone.
// Here both alignments are fitted at once: the ranges and detections of a
// and b with placed drones and with each other, and every sighting between
// k, a and b as a max-mixture over the drones it could be of
// (estimator/joint_alignment_cost.h). The fits start from each drone's best
// distinct single-drone trials, paired; the lowest cost wins, under the
// single-drone tests (normalized cost, sighting inlier share, a yaw seen, no
// distinct pair of placements nearly as good).
#ifndef SWARMFUSE_ESTIMATOR_JOINT_INITIALIZER_H_
#define SWARMFUSE_ESTIMATOR_JOINT_INITIALIZER_H_

#include <array>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "estimator/alignment_initializer.h"

namespace swarmfuse {

struct JointPlacement {
  std::array<DroneId, 2> drones{};
  std::array<InitResult, 2> results;
};

class JointInitializer {
 public:
  explicit JointInitializer(const InitializationOptions& options) : options_(options) {}

  // Both alignments, or nullopt (too early after the last attempt, too few
  // sightings, or a test failed). `single` gives the starts and its tests.
  std::optional<JointPlacement> TryPair(DroneId a, DroneId b, Time t, AlignmentInitializer& single,
                                        const Window& window, const SlidingWindowGraph& graph,
                                        const DroneStates& drones,
                                        const std::vector<CandidateSighting>& sightings);

 private:
  struct Problem;
  struct Fit {
    std::array<Pose4, 2> T;
    double cost = 0.0;       // everything, robust: ranks the fits
    double base_cost = 0.0;  // without the sightings
  };

  // The sightings between k, a and b that the fits use (evenly spread).
  std::vector<size_t> Usable(DroneId self, DroneId a, DroneId b,
                             const std::vector<CandidateSighting>& sightings) const;
  // The window's ranges and detections of a or b with a placed drone or
  // with each other.
  static void AddMeasurements(Problem* p, const AlignmentInitializer& single, const Window& window,
                              const SlidingWindowGraph& graph, const DroneStates& drones);
  // One max-mixture per usable sighting, over the drones it could be of.
  static void AddSightings(Problem* p, DroneId self,
                           const std::vector<CandidateSighting>& sightings,
                           const std::vector<size_t>& usable, const DroneStates& drones);
  static Fit Solve(const Problem& p, const Pose4& Ta, const Pose4& Tb);
  // The sightings of the problem that fit explains (χ² 99%), and their cost.
  static std::pair<int, double> Inliers(const Problem& p, const Fit& fit);
  // The best fit's normalized cost if it passes the single-drone tests.
  std::optional<double> Accepted(const Problem& p, const std::vector<Fit>& fits,
                                 AlignmentInitializer& single, const Window& window) const;

  InitializationOptions options_;
  std::optional<Time> last_attempt_;
};

}  // namespace swarmfuse

#endif  // SWARMFUSE_ESTIMATOR_JOINT_INITIALIZER_H_
