// `swarmfuse demo`: the paper's simulated experiments end to end. Simulates
// the three built-in scenarios, runs the decentralized estimators in three
// configurations, prints Tables I and II, the NEES of the proposed run's
// covariances and a consistency summary, and
// writes logs, results, metrics, per-sample errors and plots under --out.
#include <fmt/core.h>
#include <fmt/os.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>

#include "apps/commands.h"
#include "apps/frontend_detections.h"
#include "apps/options_table.h"
#include "apps/progress_bar.h"
#include "apps/provenance.h"
#include "apps/run_config.h"
#include "eval/error_detail.h"
#include "eval/labels.h"
#include "eval/metrics.h"
#include "eval/results_io.h"
#include "eval/samples.h"
#include "io/atomic_file.h"
#include "io/log_writer.h"
#include "sim/simulator.h"

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

struct Column {
  std::string id, preset, title;
  bool true_labels = false;  // the oracle.detection_labels row
  bool model_log = false;    // on the geometric model's log (identified)
};
// With the frontend, two more rows: its detections with the renderer's true
// labels, which separates the cost of perception from that of labelling,
// and the geometric detection model (identified, the factor's own noise),
// the ablation that separates the frontend's cost.
std::vector<Column> Columns(bool frontend) {
  std::vector<Column> c = {{"proposed", "proposed", "Proposed"},
                           {"no_uwb", "no_uwb", "Without UWB"},
                           {"no_detection", "no_detection", "Without Detection"}};
  if (frontend) {
    c.push_back({"true_labels", "proposed", "True labels (oracle)", true});
    c.push_back({"model", "proposed", "Geometric model", false, true});
  }
  return c;
}

// Each drone k's estimate of drone 0, inverted, against drone 0's own
// estimate of k and against the truth.
void PrintConsistency(const SwarmLog& log, const eval::ReplayResult& r) {
  const eval::GroundTruth gt(log);
  std::map<std::pair<DroneId, DroneId>, std::map<int64_t, Pose4>> by_pair;
  for (const auto& e : r.estimates) {
    if (e.kind != RelativeEstimate::Kind::kPrediction) continue;
    by_pair[{e.observer, e.target}][std::llround(e.t * 100)] = e.pose;
  }
  fmt::print(
      "\nConsistency (five_drone_formation): drone k's estimate of drone 0, inverted,\n"
      "vs drone 0's own estimate of k, and vs the truth (RMSE of position, yaw):\n");
  fmt::print("{:>6} | {:>12} {:>10} | {:>12} {:>10} | {:>8}\n", "k", "vs 0's [m]", "[deg]",
             "vs truth [m]", "[deg]", "samples");
  for (DroneId k : log.meta.drones) {
    if (k == 0) continue;
    const auto& mine = by_pair[{k, 0}];
    const auto& theirs = by_pair[{0, k}];
    eval::ErrorAccumulator vs_other, vs_truth;
    for (const auto& [tick, pose] : mine) {
      const Pose4 inv = pose.Inverse();
      auto it = theirs.find(tick);
      if (it != theirs.end()) vs_other.Add(inv, it->second);
      if (auto t = gt.Relative(0, k, tick / 100.0)) vs_truth.Add(inv, *t);
    }
    const auto a = vs_other.Finish(), b = vs_truth.Finish();
    fmt::print("{:>6} | {:12.3f} {:10.2f} | {:12.3f} {:10.2f} | {:>8}\n", k, a.rmse_pos_m,
               a.rmse_yaw_deg, b.rmse_pos_m, b.rmse_yaw_deg, b.n);
  }
}

// One configuration's results, errors.csv (for the error-over-time plots)
// and metrics.json (with the distributions, and the ID matching's score
// when there is one) in `res_dir`.
eval::EvalReport WriteScored(const SwarmLog& log, const eval::ReplayResult& r,
                             const std::string& method, const fs::path& res_dir,
                             const eval::LabelScore* labels, nlohmann::json* metrics) {
  eval::WriteResults(r, method, res_dir);
  const eval::EvalReport rep = eval::Evaluate(log, r);
  const auto samples = eval::ScoredSamples(log, r);
  eval::WriteErrorsCsv(samples, res_dir / "errors.csv");
  *metrics = eval::ToJson(rep);
  eval::AddDetailToJson(eval::EvaluateDetail(samples, log.meta.drones, 1.0), *metrics);
  if (labels) (*metrics)["labels"] = eval::ToJson(*labels);
  (*metrics)["provenance"] = (res_dir / kProvenanceFile).string();
  io::WriteFileAtomic(res_dir / "metrics.json", metrics->dump(2) + "\n");
  return rep;
}

using Reports = std::map<std::pair<std::string, std::string>, eval::EvalReport>;

SwarmLog SimulateForDemo(const std::string& scenario, uint64_t seed, bool frontend) {
  sim::Scenario s = sim::LoadScenario(scenario);
  if (frontend) s.sensors.detection.source = sim::DetectionSource::kFrontend;
  ProgressBar bar(std::string(frontend ? "render + frontend " : "simulate ") + scenario);
  SwarmLog log = SimulateScenarioLog(s, seed, {}, [&](double f) { bar.Update(f); });
  bar.Finish();
  return log;
}

// One column on one scenario: replays, scores, and writes its results
// under scenario_dir/<column id>; prints the ID matching's score.
eval::ReplayResult RunColumn(const SwarmLog& log, const Column& col, uint64_t seed,
                             const fs::path& log_dir, const fs::path& scenario_dir,
                             eval::EvalReport* report, nlohmann::json* metrics) {
  RunConfig config = PresetConfig(col.preset);
  config.comm_seed = seed;
  config.estimator.output_covariance = col.id == "proposed";
  config.oracle.detection_labels = col.true_labels;
  ProgressBar bar(fmt::format("{} / {}", log.meta.provenance.scenario, col.id));
  eval::ReplayResult r = RunMethod(log, config, [&](double f) { bar.Update(f); });
  bar.Finish();
  const fs::path res_dir = scenario_dir / col.id;
  WriteProvenance(res_dir,
                  {"demo", log_dir, &log.meta, config.method, col.preset, "", OptionsYaml(config)});
  std::optional<eval::LabelScore> labels;
  if (!log.detection_truth.empty() && !r.detection_labels.empty()) {
    labels = eval::ScoreLabels(r.detection_labels, log.detection_truth);
  }
  *report = WriteScored(log, r, config.method, res_dir, labels ? &*labels : nullptr, metrics);
  if (labels && col.id == "proposed") {
    fmt::print("{}: {}", col.title, eval::FormatLabelScore(*labels));
  }
  return r;
}

void PrintTables(const std::vector<std::string>& scenarios, const Reports& reports, uint64_t seed,
                 bool frontend) {
  fmt::print("\nTABLE I: trajectory length [m] (simulated, seed {})\n", seed);
  for (const auto& sc : scenarios) {
    const auto& rep = reports.at({sc, "proposed"});
    std::string row = fmt::format("{:<22}", sc);
    for (const auto& [d, len] : rep.traj_length_m)
      row += fmt::format("  drone {}: {:5.1f}", d, len);
    fmt::print("{}   total {:.1f}\n", row, rep.total_traj_length_m);
  }
  fmt::print("\nTABLE II: RMSE of the real-time relative estimates ^{{b_k}}P_i, all pairs ({})\n",
             frontend ? "frontend detections, anonymous, ID matching; the last row: the "
                        "geometric detection model, identified"
                      : "geometric detection model, identified");
  fmt::print("{:<22} {:<21} {:>8} {:>8} {:>8} {:>9} {:>9} {:>10} {:>8} {:>7} {:>7}\n", "scenario",
             "config", "x [m]", "y [m]", "z [m]", "yaw [°]", "pos [m]", "solve ms", "init s",
             "never", "scored");
  for (const auto& sc : scenarios) {
    for (const auto& col : Columns(frontend)) {
      const auto& r = reports.at({sc, col.id});
      fmt::print(
          "{:<22} {:<21} {:8.3f} {:8.3f} {:8.3f} {:9.2f} {:9.3f} {:10.2f} {:8.1f} {:7} {:6.0f}%\n",
          sc, col.title, r.realtime.rmse_x_m, r.realtime.rmse_y_m, r.realtime.rmse_z_m,
          r.realtime.rmse_yaw_deg, r.realtime.rmse_pos_m, r.solve_ms_median, r.init_time_s,
          r.uninitialized_pairs, 100.0 * r.scored_fraction);
    }
  }
  fmt::print(
      "init s: the last pair's first initialization; never: pairs never initialized; scored: "
      "share of the flight with an estimate, mean over pairs (the RMSE is over that share).\n"
      "Paper (real flights): 2 drones 0.029/0.058/0.022 m, 2.1°; 3 drones "
      "0.046/0.052/0.013 m, 1.0°.\n");
}

// The proposed runs carry covariances (estimator.output_covariance): their
// NEES against the truth (docs/eval.md "Consistency").
void PrintNees(const std::vector<std::string>& scenarios, const Reports& reports) {
  fmt::print("\nNEES of the proposed solve outputs (4 dof; 4 and 95% inside when consistent):\n");
  fmt::print("{:<22} {:>8} {:>10} {:>12}\n", "scenario", "samples", "NEES mean", "inside 95%");
  for (const auto& sc : scenarios) {
    const eval::NeesStats& n = reports.at({sc, "proposed"}).nees;
    fmt::print("{:<22} {:>8} {:10.2f} {:11.1f}%\n", sc, n.n, n.mean, 100 * n.inside_95);
  }
}

}  // namespace

void AddDemoCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "demo", "Simulate the paper's three experiments, estimate, and print Tables I and II");
  auto out = std::make_shared<std::string>("out/demo");
  auto seed = std::make_shared<uint64_t>(2026);
  auto plots = std::make_shared<bool>(true);
  auto detections = std::make_shared<std::string>("frontend");
  cmd->add_option("--out", *out, "Output directory")->capture_default_str();
  cmd->add_option("--seed", *seed, "Simulation seed (not one the defaults were tuned on)")
      ->capture_default_str();
  cmd->add_flag("!--no-plots", *plots, "Skip the PNG plots");
  cmd->add_option("--detections", *detections,
                  "Detections from the geometric model (identified) or the visual frontend on "
                  "rendered images (anonymous, labelled by the estimators' ID matching)")
      ->check(CLI::IsMember({"model", "frontend"}))
      ->capture_default_str();
  cmd->callback([=, &exit_code]() {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<std::string> scenarios = {"two_drone_aggressive", "three_drone",
                                                "five_drone_formation"};
    std::map<std::string, SwarmLog> logs;
    Reports reports;
    eval::ReplayResult five_proposed;
    nlohmann::json all = nlohmann::json::object();
    const bool frontend = *detections == "frontend";
    for (const auto& sc : scenarios) {
      SwarmLog log = SimulateForDemo(sc, *seed, frontend);
      const fs::path log_dir = fs::path(*out) / sc / "log";
      io::WriteLog(log, log_dir);
      // The model row's log: the same flight and seed, detections from the model.
      SwarmLog model_log = frontend ? SimulateForDemo(sc, *seed, false) : SwarmLog{};
      const fs::path model_dir = fs::path(*out) / sc / "model_log";
      if (frontend) io::WriteLog(model_log, model_dir);
      for (const auto& col : Columns(frontend)) {
        eval::ReplayResult r = RunColumn(col.model_log ? model_log : log, col, *seed,
                                         col.model_log ? model_dir : log_dir, *out / fs::path(sc),
                                         &reports[{sc, col.id}], &all[sc][col.id]);
        if (sc == "five_drone_formation" && col.id == "proposed") five_proposed = std::move(r);
      }
      logs[sc] = std::move(log);
    }

    PrintTables(scenarios, reports, *seed, frontend);
    PrintNees(scenarios, reports);
    PrintConsistency(logs["five_drone_formation"], five_proposed);
    io::WriteFileAtomic(fs::path(*out) / "metrics.json", all.dump(2) + "\n");

    if (*plots) {
      const char* env = std::getenv("SWARMFUSE_SOURCE_DIR");
      const fs::path script =
          fs::path(env ? env : SWARMFUSE_SOURCE_DIR_DEFAULT) / "scripts" / "plot_demo.py";
      if (fs::exists(script) && fs::exists("/usr/bin/python3")) {
        const std::string c = fmt::format("/usr/bin/python3 '{}' '{}'", script.string(), *out);
        if (std::system(c.c_str()) != 0) fmt::print(stderr, "warning: plotting failed\n");
      } else {
        fmt::print(stderr, "warning: {} or /usr/bin/python3 not found; no plots\n",
                   script.string());
      }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("\nAll logs, estimates, metrics and plots are in {} ({:.0f} s)\n", *out, wall);
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
