// swarmfuse frontend-eval --scenario S --seed N --json F [--max-duration S]:
// renders every drone's camera along the scenario's flight, runs one
// frontend per drone and scores it against the renderer's truth
// (docs/frontend.md). Seeds used for training must not be used here.
#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/frontend_detections.h"
#include "apps/frontend_scoring.h"
#include "apps/progress_bar.h"
#include "core/pose4.h"
#include "eval/statistics.h"
#include "frontend/frontend.h"
#include "io/atomic_file.h"
#include "render/flight_camera.h"
#include "sim/detection_model.h"
#include "sim/scenario.h"

namespace swarmfuse::apps {
namespace {

struct EvalArgs {
  std::string scenario, json, model = SWARMFUSE_DEFAULT_DETECTOR_MODEL;
  std::optional<uint64_t> seed;
  double max_duration_s = 0.0;
  int detect_every = 0;
  double score_threshold = 0.0, start_score = 0.0, max_size_ratio = 0.0, reseed_score = -1.0;
  int redetect_on_lost = -1, confirm_runs = -1;
  double contained = 0.0;
  bool ego_rotation = false;
  int grow_narrow = -1;
  bool quiet = false;
  std::string boxes_csv;  // per scored box: found or not, and why (diagnosis)
};

struct Timings {
  std::vector<double> render, detector, tracker;
  std::vector<std::vector<double>> frontend;  // per drone, per image
  int detect_every = 1;
  size_t tracker_updates = 0, tracker_no_peak = 0;
};

// The frontend's cost per image with the detector amortized at its rate:
// the mean over each second (20 consecutive images) of one drone; the
// median of those. The detector runs on every N-th image and, with
// tracker.redetect_on_lost_after, also in between.
double AmortizedMedian(const Timings& t) {
  constexpr size_t kBlock = 20;
  std::vector<double> blocks;
  for (const std::vector<double>& f : t.frontend) {
    for (size_t k = 0; k + kBlock <= f.size(); k += kBlock) {
      double sum = 0.0;
      for (size_t i = k; i < k + kBlock; ++i) sum += f[i];
      blocks.push_back(sum / kBlock);
    }
  }
  return blocks.empty() ? 0.0 : eval::Median(blocks);
}

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The position errors of matches within [lo, hi) m: median and p90.
nlohmann::json ErrorStats(const std::vector<MatchedDetection>& m, double lo, double hi) {
  std::vector<double> e;
  for (const MatchedDetection& x : m)
    if (x.distance_m >= lo && x.distance_m < hi) e.push_back(x.error_m);
  if (e.empty()) return {{"count", 0}, {"median_m", nullptr}, {"p90_m", nullptr}};
  return {{"count", e.size()}, {"median_m", eval::Median(e)}, {"p90_m", eval::Quantile(e, 0.9)}};
}

nlohmann::json Report(const EvalArgs& a, uint64_t seed, size_t frames, const FrontendScore& s,
                      size_t outliers, const Timings& t) {
  const double tp = s.true_positives;
  nlohmann::json j;
  j["scenario"] = a.scenario;
  j["seed"] = seed;
  j["images_per_drone"] = frames;
  j["true_positives"] = s.true_positives;
  j["false_positives"] = s.false_positives;
  j["false_negatives"] = s.false_negatives;
  j["precision"] = tp + s.false_positives > 0 ? tp / (tp + s.false_positives) : 0.0;
  j["recall"] = tp + s.false_negatives > 0 ? tp / (tp + s.false_negatives) : 0.0;
  const nlohmann::json near = ErrorStats(s.matches, 0.0, 3.0),
                       far = ErrorStats(s.matches, 3.0, 5.0);
  j["position_error_median_m"] = near["median_m"];
  j["position_error_p90_m"] = near["p90_m"];
  j["position_error_3_5m_median_m"] = far["median_m"];
  j["position_error_3_5m_p90_m"] = far["p90_m"];
  std::vector<double> dz;
  for (const MatchedDetection& m : s.matches)
    if (m.distance_m <= 5.0) dz.push_back(m.depth_error_m);
  double bias = 0.0;
  for (double x : dz) bias += x / dz.size();
  j["depth_bias_m"] = dz.empty() ? nlohmann::json(nullptr) : nlohmann::json(bias);
  j["outliers_rejected"] = outliers;
  auto med = [](const std::vector<double>& v) {
    return v.empty() ? nlohmann::json(nullptr) : nlohmann::json(eval::Median(v));
  };
  j["detector_ms_median"] = med(t.detector);
  j["tracker_ms_median"] = med(t.tracker);
  j["frontend_ms_per_image_median"] = AmortizedMedian(t);
  j["detect_every_n"] = t.detect_every;
  j["detector_rate"] = t.tracker.empty() ? 0.0 : double(t.detector.size()) / t.tracker.size();
  j["tracker_updates"] = t.tracker_updates;
  j["tracker_updates_without_peak"] = t.tracker_no_peak;
  j["render_ms_per_image_median"] = med(t.render);
  nlohmann::json bins = nlohmann::json::array();
  for (int k = 0; k < 6; ++k) {
    const nlohmann::json e = ErrorStats(s.matches, k, k + 1);
    bins.push_back({{"range_m", {k, k + 1}},
                    {"scored_boxes", s.bin_total[k]},
                    {"recall", s.bin_total[k] ? double(s.bin_found[k]) / s.bin_total[k] : 0.0},
                    {"matched", e["count"]},
                    {"error_median_m", e["median_m"]},
                    {"error_p90_m", e["p90_m"]}});
  }
  j["by_range"] = bins;
  return j;
}

// --boxes-csv: one row per scored box, with what a miss needs explained:
// the best IoU of the frontend's boxes and its source, whether the detector
// ran, and the raw detector's best score on the drone (a second detector at a
// low threshold, run on every image).
class BoxDiagnosis {
 public:
  BoxDiagnosis(const std::string& path, const frontend::DetectorOptions& det) : out_(path) {
    if (!out_) throw std::runtime_error("cannot write " + path);
    frontend::DetectorOptions low = det;
    low.score_threshold = 0.02;
    raw_ = std::make_unique<frontend::DroneDetector>(low);
    out_ << "frame,observer,drone,distance_m,x,y,w,h,visible,inside,found,best_iou,best_source,"
            "detector_ran,raw_score,raw_iou,rot_deg,box_motion_px,track_iou,track_verdict,raw_x,"
            "raw_y,raw_w,raw_h\n";
  }
  void Add(size_t k, size_t i, const render::RenderedImage& img, const frontend::Frontend& fe,
           const std::vector<frontend::FrontendDetection>& dets, bool detector_ran,
           const Eigen::Quaterniond& q) {
    const std::vector<frontend::TrackedBox> tracks = fe.track_boxes();
    const std::vector<frontend::ScoredBox> raw = raw_->Detect(img.color);
    std::vector<bool> found(img.boxes.size(), false);
    for (const auto& [b, d] : MatchTrueBoxes(img.boxes, dets, 0.5)) found[b] = true;
    const double rot = prev_q_.count(i) ? prev_q_[i].angularDistance(q) * 180.0 / M_PI : 0.0;
    prev_q_[i] = q;
    const FrontendScoreOptions so;
    for (size_t b = 0; b < img.boxes.size(); ++b) {
      const render::TrueBox& t = img.boxes[b];
      const cv::Point2d c(t.box.x + 0.5 * t.box.width, t.box.y + 0.5 * t.box.height);
      const auto key = std::make_pair(i, t.drone);
      const double motion =
          prev_c_.count(key) ? std::hypot(c.x - prev_c_[key].x, c.y - prev_c_[key].y) : -1.0;
      prev_c_[key] = c;
      const bool scored = t.distance_m >= so.min_range_m && t.distance_m <= so.max_range_m &&
                          t.box.width >= so.min_box_px && t.visible_fraction >= so.min_visible &&
                          t.box.area() >= so.min_inside_share * t.unclipped_area_px;
      if (!scored) continue;
      double best = 0.0, raw_score = 0.0, raw_iou = 0.0;
      cv::Rect2d raw_box;
      const char* src = "none";
      for (const auto& d : dets) {
        const double iou = frontend::Iou(t.box, d.box);
        if (iou > best)
          best = iou, src = d.source == frontend::BoxSource::kDetector ? "det" : "trk";
      }
      // The best track box before the depth and size tests, and their verdict.
      double track_iou = 0.0;
      const char* verdict = "-";
      for (const auto& tb : tracks) {
        const double iou = frontend::Iou(t.box, tb.box);
        if (iou <= track_iou) continue;
        track_iou = iou;
        const frontend::BoxDepth bd =
            frontend::ReadBoxDepth(img.depth, tb.box, fe.camera(), fe.options().depth, &scratch_);
        verdict =
            !bd.valid ? "no_depth"
            : !frontend::BoxSizePlausible(tb.box, bd.z_m, fe.camera().camera, fe.options().outlier)
                ? "outlier"
                : "ok";
      }
      for (const auto& r : raw) {
        const double iou = frontend::Iou(t.box, r.rect);
        if (iou >= 0.3 && r.score > raw_score) raw_score = r.score, raw_iou = iou, raw_box = r.rect;
      }
      out_ << fmt::format(
          "{},{},{},{:.3f},{:.1f},{:.1f},{:.1f},{:.1f},{:.3f},{:.3f},{},{:.3f},{},"
          "{},{:.3f},{:.3f},{:.2f},{:.1f},{:.3f},{},{:.1f},{:.1f},{:.1f},{:.1f}\n",
          k, i, t.drone, t.distance_m, t.box.x, t.box.y, t.box.width, t.box.height,
          t.visible_fraction, t.box.area() / t.unclipped_area_px, int(found[b]), best, src,
          int(detector_ran), raw_score, raw_iou, rot, motion, track_iou, verdict, raw_box.x,
          raw_box.y, raw_box.width, raw_box.height);
    }
  }

 private:
  std::ofstream out_;
  std::unique_ptr<frontend::DroneDetector> raw_;
  std::map<size_t, Eigen::Quaterniond> prev_q_;
  std::map<std::pair<size_t, size_t>, cv::Point2d> prev_c_;
  std::vector<float> scratch_;
};

int RunEval(const EvalArgs& a) {
  const sim::Scenario scenario = sim::LoadScenario(a.scenario);
  const uint64_t seed = a.seed.value_or(scenario.seed);
  render::FlightCamera cam(scenario, seed, {});
  const sim::DetectionOptions& det = scenario.sensors.detection;
  const frontend::StereoCamera sc = FrontendCamera(det, cam.camera());
  frontend::FrontendOptions opts = FrontendOptionsFor(det, a.model);
  if (a.detect_every > 0) opts.tracker.detect_every_n = a.detect_every;
  if (a.score_threshold > 0.0) opts.detector.score_threshold = a.score_threshold;
  if (a.start_score > 0.0) opts.tracker.start_score = a.start_score;
  if (a.reseed_score >= 0.0) opts.tracker.reseed_score = a.reseed_score;
  if (a.confirm_runs >= 0) opts.tracker.confirm_runs = a.confirm_runs;
  if (a.max_size_ratio > 0.0) opts.outlier.max_size_ratio = a.max_size_ratio;
  if (a.redetect_on_lost >= 0) opts.tracker.redetect_on_lost_after = a.redetect_on_lost;
  if (a.contained > 0.0)
    opts.detector.nms_contained = opts.tracker.duplicate_contained = a.contained;
  if (a.ego_rotation) opts.tracker.predict_ego_rotation = true;
  if (a.grow_narrow >= 0) opts.outlier.grow_narrow_boxes = a.grow_narrow > 0;
  std::vector<std::unique_ptr<frontend::Frontend>> fes;
  for (size_t i = 0; i < cam.ids().size(); ++i)
    fes.push_back(std::make_unique<frontend::Frontend>(opts, sc));
  const size_t frames = cam.Frames(a.max_duration_s);
  FrontendScore score;
  Timings t;
  t.frontend.resize(fes.size());
  t.detect_every = opts.tracker.detect_every_n;
  render::RenderedImage img;
  std::unique_ptr<BoxDiagnosis> diag;
  if (!a.boxes_csv.empty()) diag = std::make_unique<BoxDiagnosis>(a.boxes_csv, opts.detector);
  ProgressBar bar("frontend-eval", !a.quiet);
  for (size_t k = 0; k < frames; ++k) {
    const std::vector<render::DronePose> poses = cam.Poses(k);
    for (size_t i = 0; i < fes.size(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      cam.Render(k, i, poses, &img);
      t.render.push_back(MsSince(t0));
      const auto dets = fes[i]->Process(img.color, img.depth, poses[i].q);
      const frontend::FrontendTiming& ft = fes[i]->last_timing();
      if (ft.detector_ms > 0.0) t.detector.push_back(ft.detector_ms);
      t.tracker.push_back(ft.tracker_ms);
      t.frontend[i].push_back(ft.total_ms);
      std::vector<Eigen::Vector3d> truth;
      const double yaw = YawFromQuaternion(poses[i].q);
      for (const render::TrueBox& b : img.boxes) {
        truth.push_back(Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) *
                        (poses[b.drone].p - poses[i].p));
      }
      ScoreImage(img.boxes, truth, dets, FrontendScoreOptions{}, &score);
      if (diag) diag->Add(k, i, img, *fes[i], dets, ft.detector_ms > 0.0, poses[i].q);
    }
    bar.Update(static_cast<double>(k + 1) / frames);
  }
  bar.Finish();
  size_t outliers = 0;
  for (const auto& fe : fes) {
    outliers += fe->counters().outliers_rejected;
    t.tracker_updates += fe->track_counters().updates;
    t.tracker_no_peak += fe->track_counters().lost;
  }
  const nlohmann::json j = Report(a, seed, frames, score, outliers, t);
  io::WriteFileAtomic(a.json, j.dump(1) + "\n");
  if (!a.quiet) fmt::print("{}\n", j.dump(1));
  return 0;
}

}  // namespace

void AddFrontendEvalCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd =
      app.add_subcommand("frontend-eval", "Render a scenario, run the visual frontend, score it");
  cmd->add_option("--scenario", args->scenario, "Built-in scenario or a scenario YAML file")
      ->required();
  cmd->add_option("--seed", args->seed, "Random seed (not one used for training)");
  cmd->add_option("--json", args->json, "Results JSON to write")->required();
  cmd->add_option("--max-duration", args->max_duration_s, "Stop after this many seconds");
  cmd->add_option("--model", args->model, "Detector ONNX model (default: the shipped one)");
  cmd->add_option("--detect-every", args->detect_every, "Run the detector on every N-th image");
  cmd->add_option("--score-threshold", args->score_threshold,
                  "Detector objectness threshold (default: the frontend's)");
  cmd->add_option("--start-score", args->start_score,
                  "Detector score a box needs to start a track (default: the frontend's)");
  cmd->add_option("--reseed-score", args->reseed_score,
                  "A detector box must score this much to re-seed a track; weaker ones only keep "
                  "it alive (0: every box re-seeds; default: the frontend's)");
  cmd->add_option("--confirm-runs", args->confirm_runs,
                  "A weak box also starts a track after this many detector runs in a row at its "
                  "place (0: off; default: the frontend's)");
  cmd->add_option("--max-size-ratio", args->max_size_ratio,
                  "Outlier test: box width at its depth off by more than this factor (default: "
                  "the frontend's)");
  cmd->add_option("--redetect-on-lost", args->redetect_on_lost,
                  "Also run the detector when a track lost MOSSE's peak, this many images after "
                  "the last run (0: never)");
  cmd->add_option("--contained", args->contained,
                  "A box (or track) this much inside a better one is a duplicate (1: off)");
  cmd->add_flag("--ego-rotation", args->ego_rotation,
                "Predict the boxes' motion from the observer's rotation too");
  cmd->add_option("--grow-narrow-boxes", args->grow_narrow,
                  "1: grow boxes narrower than a side-on drone at their depth to its width, 0: "
                  "do not (default: the frontend's)");
  cmd->add_flag("--quiet", args->quiet, "No progress bar and no printout");
  cmd->add_option(
      "--boxes-csv", args->boxes_csv,
      "Write every scored box (found or not, best IoU, raw detector score) to this CSV");
  // An exception reaches main(), which prints it and exits 1.
  cmd->callback([args, &exit_code]() { exit_code = RunEval(*args); });
}

}  // namespace swarmfuse::apps
