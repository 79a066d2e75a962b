#include <fmt/core.h>
#include <fmt/os.h>

#include <filesystem>

#include "apps/commands.h"
#include "apps/provenance.h"
#include "eval/error_detail.h"
#include "eval/labels.h"
#include "eval/metrics.h"
#include "eval/results_io.h"
#include "eval/samples.h"
#include "io/atomic_file.h"
#include "io/log_reader.h"

namespace swarmfuse::apps {

void AddEvalCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("eval", "Score a run's estimates against the log's ground truth");
  auto log_dir = std::make_shared<std::string>();
  auto results = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto settle = std::make_shared<double>(0.0);
  auto errors = std::make_shared<std::string>();
  auto rpe_delta = std::make_shared<double>(1.0);
  cmd->add_option("--log", *log_dir, "Swarm log directory (with groundtruth.csv)")->required();
  cmd->add_option("--results", *results, "Results directory of `swarmfuse run`")->required();
  cmd->add_option("--json", *json, "Write the metrics as JSON (docs/eval.md)");
  cmd->add_option("--settle", *settle, "Skip this many seconds after each initialization")
      ->capture_default_str();
  cmd->add_option("--errors", *errors,
                  "Write every scored sample's error as CSV (t, observer, target, stream, "
                  "err_x_m, err_y_m, err_z_m, err_yaw_deg, err_pos_m)");
  cmd->add_option("--rpe-delta", *rpe_delta,
                  "RPE over this distance travelled by the relative pose, m (evo_rpe --delta "
                  "D --delta_unit m --pairs_from_reference)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([=, &exit_code]() {
    const SwarmLog log = io::ReadLog(*log_dir);
    const eval::ReplayResult r = eval::ReadResults(*results);
    eval::EvalOptions opts;
    opts.settle_s = *settle;
    const eval::EvalReport report = eval::Evaluate(log, r, opts);
    const std::vector<eval::ScoredSample> samples = eval::ScoredSamples(log, r, opts);
    const eval::EvalDetail detail = eval::EvaluateDetail(samples, log.meta.drones, *rpe_delta);
    fmt::print("{}", eval::FormatReport(report));
    fmt::print("{}", eval::FormatDetail(detail));
    // The wrong-label rate, when the log has the renderer's truth.
    const bool labels = !log.detection_truth.empty() && !r.detection_labels.empty();
    const eval::LabelScore label_score =
        labels ? eval::ScoreLabels(r.detection_labels, log.detection_truth) : eval::LabelScore{};
    if (labels) fmt::print("{}", eval::FormatLabelScore(label_score));
    if (!json->empty()) {
      nlohmann::json j = eval::ToJson(report);
      eval::AddDetailToJson(detail, j);
      if (labels) j["labels"] = eval::ToJson(label_score);
      // What produced the results (written by run, demo, experiment, swarm).
      const std::filesystem::path prov = std::filesystem::path(*results) / kProvenanceFile;
      if (std::filesystem::exists(prov)) j["provenance"] = prov.string();
      io::WriteFileAtomic(*json, j.dump(2) + "\n");
    }
    if (report.nothing_scored()) {
      // RMSE of nothing is not 0: a script must not read this as a result.
      fmt::print(stderr, "error: {}\n", eval::NothingScoredMessage(report));
      exit_code = 1;
      return;
    }
    if (!errors->empty()) eval::WriteErrorsCsv(samples, *errors);
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
