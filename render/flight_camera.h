// Every drone's camera along a simulated flight: plans the scenario, builds
// a room around its flight volume (seeded by the run's seed) and renders the
// view of any drone at any image time. Image k of every drone is at
// t = k / rate_hz (the scenario's detection rate, 20 Hz by default).
#ifndef SWARMFUSE_RENDER_FLIGHT_CAMERA_H_
#define SWARMFUSE_RENDER_FLIGHT_CAMERA_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "core/types.h"
#include "render/renderer.h"
#include "sim/flight.h"
#include "sim/scenario.h"

namespace swarmfuse::render {

struct FlightCameraOptions {
  RenderOptions render;
  RoomOptions room;
};

class FlightCamera {
 public:
  // Throws sim::ScenarioError (planning) or std::runtime_error (OSMesa).
  FlightCamera(const sim::Scenario& scenario, uint64_t seed, const FlightCameraOptions& opts);

  // The rendered camera (scaled from the scenario's full-size camera).
  const CameraModel& camera() const { return renderer_->camera(); }
  const sim::Flight& flight() const { return flight_; }
  const std::vector<DroneId>& ids() const { return flight_.ids(); }
  double rate_hz() const { return rate_hz_; }
  // Images per drone over `max_duration_s` (<= 0: the whole flight).
  size_t Frames(double max_duration_s = 0.0) const;
  double Time(size_t frame) const { return static_cast<double>(frame) / rate_hz_; }
  // Every drone's true pose at image `frame`.
  std::vector<DronePose> Poses(size_t frame) const;
  // Random poses in the flight volume (seeded by the run's seed and frame):
  // drones at least 0.6 m apart, any heading, roll and pitch up to 15°, and
  // drone `observer` turned towards another one (±40°). Training views
  // beyond the scenario's own flight.
  std::vector<DronePose> RandomPoses(size_t frame, size_t observer) const;
  // Drone index `observer`'s image `frame`.
  void Render(size_t frame, size_t observer, const std::vector<DronePose>& poses,
              RenderedImage* out);

 private:
  sim::Flight flight_;
  double rate_hz_;
  uint64_t seed_;
  Eigen::Vector3d lo_, hi_;  // the flight volume
  std::unique_ptr<Renderer> renderer_;
};

}  // namespace swarmfuse::render

#endif  // SWARMFUSE_RENDER_FLIGHT_CAMERA_H_
