// Simulated logs whose detections come from the visual frontend
// (`sensors.detection.source: frontend`, `swarmfuse simulate --detections
// frontend`): every drone's camera is rendered along the flight at the
// detection rate, one frontend per drone turns its images into anonymous
// detections with track ids, and the renderer's truth of which drone each
// box holds goes to SwarmLog::detection_truth (ground truth, for the
// wrong-label rate and the "true labels" oracle row only).
#ifndef SWARMFUSE_APPS_FRONTEND_DETECTIONS_H_
#define SWARMFUSE_APPS_FRONTEND_DETECTIONS_H_

#include <cstdint>
#include <string>

#include "core/swarm_log.h"
#include "frontend/options.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace swarmfuse::apps {

struct FrontendSimOptions {
  std::string model = SWARMFUSE_DEFAULT_DETECTOR_MODEL;
  // Keeps every rendered image, with the frontend's boxes and track ids
  // drawn, as DIR/drone_<id>/NNNNNN.png (empty: none).
  std::string save_images_dir;
  // A box holds the drone whose true box it overlaps this much (IoU).
  double truth_iou = 0.3;
};

struct FrontendSimStats {
  size_t images = 0, detections = 0;
  size_t clutter = 0;            // detections of no drone (truth)
  size_t outliers_rejected = 0;  // by the box-size test
  size_t no_depth = 0;
  double render_s = 0.0, frontend_s = 0.0;  // wall time
};

// The frontend's camera and options for a scenario's detection settings and
// the rendered camera (what frontend-eval and the simulation both run).
frontend::StereoCamera FrontendCamera(const sim::DetectionOptions& det, const CameraModel& cam);
frontend::FrontendOptions FrontendOptionsFor(const sim::DetectionOptions& det,
                                             const std::string& model);

// Replaces log->detections by the frontend's on the scenario's flight
// (seed = the log's) and fills log->detection_truth; the log's camera
// becomes the rendered one (its pixels are the boxes'). Images stop at the
// last VIO sample, like the model's detections.
FrontendSimStats DetectWithFrontend(const sim::Scenario& scenario, uint64_t seed,
                                    const FrontendSimOptions& options, SwarmLog* log,
                                    const sim::ProgressCallback& progress = {});

// sim::Simulate, then the frontend's detections when the scenario's
// detection source is the frontend. `stats` (optional) gets its figures.
SwarmLog SimulateScenarioLog(const sim::Scenario& scenario, uint64_t seed,
                             const FrontendSimOptions& options = {},
                             const sim::ProgressCallback& progress = {},
                             FrontendSimStats* stats = nullptr);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_FRONTEND_DETECTIONS_H_
