// Scenarios: what the swarm flies and with which sensors. Built-in scenarios
// are named; users write their own as YAML (see docs/simulator.md).
#ifndef SWARMFUSE_SIM_SCENARIO_H_
#define SWARMFUSE_SIM_SCENARIO_H_

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/types.h"
#include "sim/detection_model.h"
#include "sim/flight.h"
#include "sim/formation.h"
#include "sim/trajectory.h"
#include "sim/uwb_model.h"
#include "sim/vio_model.h"

namespace swarmfuse::sim {

// A point to pass through, or, with hover_s > 0, to stop at and hover.
struct Waypoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double hover_s = 0.0;
  // Minimum duration of the leg that ends at this stop (0 = as fast as the
  // limits allow).
  double min_time_s = 0.0;
};

// Waypoint mode: one drone's route. Legs run from rest to rest between stops
// (waypoints with hover_s > 0, and the last one).
struct DronePlan {
  DroneId id = 0;
  Eigen::Vector3d start = Eigen::Vector3d(0, 0, 1.5);
  double start_hover_s = 3.0;
  std::vector<Waypoint> waypoints;
  YawSpec yaw;
  std::optional<TrajectoryLimits> limits;  // overrides Scenario::limits
};

// Formation mode: one formation the swarm flies to, then hovers in.
struct FormationStep {
  FormationShape shape = FormationShape::kCircle;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // world x, y of the centroid
  double heading_deg = 0.0;                          // formation x axis
  std::optional<double> altitude_m;                  // default FormationPlan::altitude_m
  std::optional<double> spacing_m;                   // default FormationPlan::spacing_m
  std::optional<double> hover_s;                     // default FormationPlan::hover_s
  double min_time_s = 0.0;                           // of the move into this step
  std::optional<YawSpec> yaw;                        // default FormationPlan::yaw
};

struct FormationPlan {
  std::vector<DroneId> drones;       // slot i of the first step is drones[i]
  std::vector<FormationStep> steps;  // steps[0] is where the swarm starts
  double spacing_m = 2.0;            // nearest-neighbour distance
  double altitude_m = 1.5;
  // Odd slots fly this much higher, so that drones in a line or column do not
  // hide each other from the camera.
  double stagger_m = 0.3;
  double hover_s = 6.0;
  // Reassign slots at each switch to maximize the separation during the move
  // (false: drone i always takes slot i).
  bool auto_assign = true;
  // kLockstep: all drones of a switch fly at once, in legs of one duration.
  // kSequential: one at a time while the others hover (the regime where the
  // paper's hover pruning matters most); the next to fly is the one whose
  // path keeps farthest from the hovering drones.
  enum class Switching { kLockstep, kSequential };
  Switching switching = Switching::kLockstep;
  YawSpec yaw;  // kFaceCentroid
};

struct SensorOptions {
  double groundtruth_rate_hz = 100.0;
  VioDriftOptions vio;
  UwbOptions uwb;
  DetectionOptions detection;
};

struct Scenario {
  std::string name;
  uint64_t seed = 1;  // used when the caller gives none
  TrajectoryLimits limits;
  YawDynamics yaw_dynamics;
  double final_hover_s = 3.0;   // all drones hover this long after the last move
  double min_duration_s = 0.0;  // pad the end with hover up to this
  // PlanFlight fails if two drones come closer (sampled at 50 Hz); 0 = off.
  double min_separation_m = 0.5;
  std::vector<DronePlan> drones;           // waypoint mode
  std::optional<FormationPlan> formation;  // formation mode; then `drones` must be empty
  SensorOptions sensors;
};

// A scenario file or option that cannot be used. what() reads
// "file:line:column: field 'a.b.c': problem".
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const std::vector<std::string>& BuiltinScenarioNames();
// Throws ScenarioError for an unknown name.
Scenario BuiltinScenario(const std::string& name);

// Parses a YAML scenario. `filename` only labels error messages. Unknown
// fields are errors (they are usually typos).
Scenario ParseScenarioYaml(const std::string& yaml_text, const std::string& filename = "<string>");
Scenario LoadScenarioFile(const std::filesystem::path& path);
// A built-in name, else a path to a YAML file.
Scenario LoadScenario(const std::string& name_or_yaml_path);

// The longest flight PlanFlight plans: an hour. Longer (hover_s: 1e12)
// would make the simulator allocate without end.
inline constexpr double kMaxFlightDurationS = 3600.0;

// Plans all trajectories and yaw profiles. Throws ScenarioError when the plan
// is inconsistent, lasts over kMaxFlightDurationS, or two drones come within
// min_separation_m.
Flight PlanFlight(const Scenario& scenario);

// Smallest distance between any two drones, sampled every dt seconds, and
// when and between whom it happens.
struct SeparationReport {
  double min_distance_m = 0.0;
  double t = 0.0;
  DroneId a = 0, b = 0;
};
SeparationReport MinSeparation(const Flight& flight, double dt = 0.02);

}  // namespace swarmfuse::sim

#endif  // SWARMFUSE_SIM_SCENARIO_H_
