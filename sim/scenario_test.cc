#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>

namespace swarmfuse::sim {
namespace {

std::filesystem::path SourceDir() {
  const char* dir = std::getenv("SWARMFUSE_SOURCE_DIR");
  return dir ? std::filesystem::path(dir) : std::filesystem::current_path();
}

TEST(BuiltinScenarioTest, MatchThePapersFlights) {
  {
    const Flight f = PlanFlight(BuiltinScenario("two_drone_aggressive"));
    EXPECT_EQ(f.size(), 2u);
    EXPECT_NEAR(f.duration(), 60.0, 8.0);
    const double longest = std::max(f.PathLength(0), f.PathLength(1));
    EXPECT_NEAR(longest, 35.0, 4.0);
    EXPECT_GT(f.position(f.IndexOf(1)).PeakSpeed(), 1.8);  // aggressive
  }
  {
    const Flight f = PlanFlight(BuiltinScenario("three_drone"));
    EXPECT_EQ(f.size(), 3u);
    for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(f.PathLength(i), 16.0, 2.0);
  }
  {
    const Flight f = PlanFlight(BuiltinScenario("five_drone_formation"));
    EXPECT_EQ(f.size(), 5u);
    EXPECT_GE(f.duration(), 120.0);
    EXPECT_LE(f.duration(), 180.0);
  }
  for (const std::string& name : BuiltinScenarioNames()) {
    const Scenario s = BuiltinScenario(name);
    EXPECT_EQ(s.name, name);
    const Flight f = PlanFlight(s);
    EXPECT_GE(MinSeparation(f, 0.01).min_distance_m, 1.2) << name;
    for (size_t i = 0; i < f.size(); ++i) {
      EXPECT_LE(f.position(i).PeakSpeed(), s.limits.max_velocity * 1.0001) << name;
      EXPECT_LE(f.position(i).PeakAcceleration(), s.limits.max_acceleration * 1.0001) << name;
    }
  }
  EXPECT_THROW(BuiltinScenario("nope"), ScenarioError);
}

TEST(ScenarioYamlTest, ExampleFilesLoadAndPlan) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SourceDir() / "sim/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const Scenario s = LoadScenario(entry.path().string());
    EXPECT_EQ(s.name, entry.path().stem().string());
    const Flight f = PlanFlight(s);
    EXPECT_GT(f.duration(), 10.0);
  }
  EXPECT_GE(files, 2);
}

TEST(ScenarioYamlTest, ParsesEveryPart) {
  const Scenario s = ParseScenarioYaml(R"(
name: custom
seed: 123456789012
limits: {max_velocity: 0.9, max_acceleration: 1.1}
final_hover_s: 2
drones:
  - id: 4
    start: [0, 0, 1]
    start_hover_s: 1
    yaw: {mode: face_drone, drone: 5}
    waypoints:
      - [1, 0, 1]
      - {p: [2, 1, 1], hover_s: 2, min_time_s: 9}
  - id: 5
    start: [0, 3, 1]
    yaw: {mode: constant, heading_deg: -90}
sensors:
  groundtruth_rate_hz: 200
  vio: {rate_hz: 50, random_yaw: false, yaw_drift_deg_per_sqrt_min: 1.5}
  uwb: {rate_hz: 20, noise_std_m: 0.05, antennas_per_drone: {4: [[0, 0, 0.1], [0, 0, -0.1]]}}
  detection: {anonymous: true, output_frame: yaw_aligned, camera_position_body: [0.2, 0, 0.05]}
)");
  EXPECT_EQ(s.name, "custom");
  EXPECT_EQ(s.seed, 123456789012ULL);
  EXPECT_EQ(s.limits.max_velocity, 0.9);
  ASSERT_EQ(s.drones.size(), 2u);
  EXPECT_EQ(s.drones[0].id, 4);
  EXPECT_EQ(s.drones[0].yaw.mode, YawMode::kFaceDrone);
  EXPECT_EQ(s.drones[0].yaw.drone, 5);
  ASSERT_EQ(s.drones[0].waypoints.size(), 2u);
  EXPECT_EQ(s.drones[0].waypoints[1].hover_s, 2.0);
  EXPECT_EQ(s.drones[0].waypoints[1].min_time_s, 9.0);
  EXPECT_EQ(s.drones[1].yaw.heading_deg, -90.0);
  EXPECT_EQ(s.sensors.groundtruth_rate_hz, 200.0);
  EXPECT_EQ(s.sensors.vio.rate_hz, 50.0);
  EXPECT_FALSE(s.sensors.vio.random_yaw);
  EXPECT_EQ(s.sensors.uwb.antennas_per_drone.at(4).size(), 2u);
  EXPECT_TRUE(s.sensors.detection.anonymous);
  EXPECT_EQ(s.sensors.detection.output_frame, DetectionFrame::kYawAlignedBody);
  EXPECT_EQ(s.sensors.detection.camera_position_body, Eigen::Vector3d(0.2, 0, 0.05));
  const Flight f = PlanFlight(s);
  // Hover 1 s, then a leg of at least 9 s, hover 2, final hover 2.
  EXPECT_GE(f.duration(), 14.0);
}

// Bad files fail with file:line:column, the field's path, and the problem.
void ExpectError(const std::string& yaml, const std::string& where, const std::string& what) {
  try {
    ParseScenarioYaml(yaml, "bad.yaml");
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(ScenarioYamlTest, ReadsFormationSwitching) {
  for (const auto& [word, want] :
       {std::pair{"lockstep", FormationPlan::Switching::kLockstep},
        std::pair{"sequential", FormationPlan::Switching::kSequential}}) {
    const std::string yaml = std::string("formation:\n  count: 3\n  switching: ") + word +
                             "\n  steps: [{shape: line}]\n";
    EXPECT_EQ(ParseScenarioYaml(yaml, "s.yaml").formation->switching, want) << word;
  }
  EXPECT_EQ(ParseScenarioYaml("formation:\n  count: 3\n  steps: [{shape: line}]\n", "s.yaml")
                .formation->switching,
            FormationPlan::Switching::kLockstep);
}

TEST(ScenarioYamlTest, ErrorsNameFileLineAndField) {
  ExpectError("drones:\n  - id: 0\n    start: [0, 0]\n", "bad.yaml:3:12: field 'drones[0].start'",
              "list of 3 numbers");
  ExpectError("drones:\n  - id: 0\n    start: [0, 0, 1]\n    yaw: sideways\n",
              "bad.yaml:4:10: field 'drones[0].yaw'", "unknown yaw mode 'sideways'");
  ExpectError("sensors:\n  uwb:\n    noise_std: 0.1\n",
              "bad.yaml:3:5: field 'sensors.uwb.noise_std'", "unknown field");
  ExpectError("base: three_drone\nsensors:\n  uwb: {noise_std_m: -1}\n",
              "bad.yaml:3:22: field 'sensors.uwb.noise_std_m'", "must be >= 0");
  ExpectError("base: three_drone\nsensors:\n  detection:\n    miss_rate: abc\n",
              "bad.yaml:4:16: field 'sensors.detection.miss_rate'",
              "expected a finite number, got 'abc'");
  ExpectError("base: three_drone\nsensors:\n  detection: {miss_rate: 1.5}\n",
              "field 'sensors.detection.miss_rate'", "[0, 1]");
  ExpectError("formation:\n  count: 5\n  steps:\n    - {shape: hexagon}\n",
              "bad.yaml:4:15: field 'formation.steps[0].shape'", "unknown shape 'hexagon'");
  ExpectError("formation:\n  count: 5\n", "field 'formation'", "missing 'steps'");
  ExpectError("formation:\n  count: 5\n  switching: staggered\n  steps: [{shape: line}]\n",
              "bad.yaml:3:14: field 'formation.switching'", "expected 'lockstep' or 'sequential'");
  ExpectError("drones:\n  - {id: 0, start: [0, 0, 1]}\n  - {id: 0, start: [3, 0, 1]}\n",
              "bad.yaml:3:10: field 'drones[1].id'", "duplicate drone id");
  ExpectError("drones:\n  - id: 0\n    start: [0, 0, 1]\n    yaw: {mode: face_drone, drone: 3}\n",
              "field 'drones[0].yaw'", "not another drone");
  ExpectError("drones:\n  - id: 0\n    start: [0, 0, 1]\n    waypoints:\n      - [0, 0, 1]\n",
              "bad.yaml:5:9: field 'drones[0].waypoints[0]'", "repeats the previous point");
  ExpectError("seed: -4\nbase: three_drone\n", "bad.yaml:1:7: field 'seed'",
              "non-negative integer");
  ExpectError("drones: [\n", "bad.yaml:", "invalid YAML");
  ExpectError("base: four_drone\n", "field 'base'", "unknown built-in scenario");
  ExpectError("name: x\n", "bad.yaml", "missing 'drones' or 'formation'");
  ExpectError("- 1\n- 2\n", "bad.yaml:1:1", "mapping");
}

TEST(ScenarioYamlTest, BaseOverridesOnlyWhatIsGiven) {
  const Scenario s = ParseScenarioYaml(
      "base: five_drone_formation\nname: quiet\n"
      "sensors: {uwb: {enabled: false}}\n");
  const Scenario b = BuiltinScenario("five_drone_formation");
  EXPECT_EQ(s.name, "quiet");
  EXPECT_FALSE(s.sensors.uwb.enabled);
  ASSERT_TRUE(s.formation.has_value());
  EXPECT_EQ(s.formation->steps.size(), b.formation->steps.size());
  EXPECT_EQ(s.sensors.detection.rate_hz, b.sensors.detection.rate_hz);
}

TEST(ScenarioTest, PlanErrorsAreClear) {
  Scenario s;
  s.name = "crash";
  DronePlan a, b;
  a.id = 0;
  a.start = {0, 0, 1.5};
  a.waypoints = {{Eigen::Vector3d(4, 0, 1.5), 0, 0}};
  b.id = 1;
  b.start = {4, 0.1, 1.5};
  b.waypoints = {{Eigen::Vector3d(0, 0.1, 1.5), 0, 0}};
  s.drones = {a, b};
  try {
    PlanFlight(s);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("drones 0 and 1 come within"), std::string::npos)
        << e.what();
  }
  s.min_separation_m = 0.0;  // checks off: plans
  EXPECT_NO_THROW(PlanFlight(s));
  EXPECT_THROW(LoadScenario("/no/such/file.yaml"), ScenarioError);
}

// Found by fuzz_scenario_yaml: a list or mapping as a key escaped as
// yaml-cpp's "bad conversion", with no file or field.
TEST(ScenarioYamlTest, ANonScalarKeyIsAnUnknownFieldWithFileAndLine) {
  try {
    ParseScenarioYaml("name: x\n? [a]\n: 1\n", "s.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("s.yaml:2:3: field '<a list>': unknown field", 0), 0u)
        << e.what();
  }
}

// A flight of a thousand hours would make the simulator allocate without end.
TEST(ScenarioTest, AFlightLongerThanAnHourIsRefused) {
  Scenario s = BuiltinScenario("three_drone");
  s.min_duration_s = 1e12;
  try {
    PlanFlight(s);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("the simulator flies at most 3600 s"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace swarmfuse::sim
