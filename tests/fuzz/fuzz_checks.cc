#include "tests/fuzz/fuzz_checks.h"

#include <cxxabi.h>
#include <fmt/format.h>
#include <unistd.h>
#include <yaml-cpp/exceptions.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <typeinfo>

#include "apps/experiment.h"
#include "apps/run_config.h"
#include "io/log_error.h"
#include "io/log_format.h"
#include "io/log_reader.h"
#include "io/log_writer.h"
#include "sim/scenario.h"
#include "sim/simulator.h"
#include "tests/fuzz/log_template.h"

namespace swarmfuse::fuzz {
namespace fs = std::filesystem;

fs::path ScratchDir() {
  // Never destroyed: the exit handler that removes it runs after statics die.
  static const fs::path* dir = [] {
    auto* d = new fs::path(fs::temp_directory_path() /
                           fmt::format("swarmfuse_fuzz_{}", static_cast<int>(::getpid())));
    fs::remove_all(*d);
    fs::create_directories(*d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return *dir;
}

void WriteText(const fs::path& path, std::string_view text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

std::vector<std::string_view> SplitPieces(std::string_view input) {
  std::vector<std::string_view> pieces;
  constexpr std::string_view kSeparator = "\n@@@@\n";
  while (true) {
    const size_t at = input.find(kSeparator);
    if (at == std::string_view::npos) {
      pieces.push_back(input);
      return pieces;
    }
    pieces.push_back(input.substr(0, at + 1));
    input.remove_prefix(at + kSeparator.size());
  }
}

Violation UnexpectedException(const std::exception& e, const char* allowed) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> name(
      abi::__cxa_demangle(typeid(e).name(), nullptr, nullptr, &status), std::free);
  return fmt::format("refused with {} instead of {}: {}", status == 0 ? name.get() : "?", allowed,
                     e.what());
}

namespace {

// A log that reads must hold only what the reader promises.
Violation CheckLogInvariants(const SwarmLog& log) {
  const std::set<DroneId> ids = NodeIds(log.meta);
  Time t_min = INFINITY, t_max = -INFINITY;
  const auto stamp = [&](Time t) -> Violation {
    if (!(std::abs(t) <= io::kMaxAbsTimeS)) return fmt::format("stamp {} accepted", t);
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
    return std::nullopt;
  };
  const auto pos = [](const Eigen::Vector3d& p) {
    return p.allFinite() && p.cwiseAbs().maxCoeff() <= io::kMaxAbsPositionM;
  };
  for (const VioSample& s : log.vio) {
    if (auto v = stamp(s.t)) return v;
    if (!ids.count(s.drone) || !pos(s.p) || !s.v.allFinite() || !s.q.coeffs().allFinite()) {
      return fmt::format("vio row at t = {} of drone {} accepted with bad values", s.t, s.drone);
    }
  }
  for (const UwbRange& u : log.uwb) {
    if (auto v = stamp(u.t)) return v;
    if (!ids.count(u.from) || !ids.count(u.to) || !(u.range_m >= 0) || u.from == u.to) {
      return fmt::format("uwb row at t = {} accepted with bad values", u.t);
    }
  }
  for (const Detection& d : log.detections) {
    if (auto v = stamp(d.t)) return v;
    if (!ids.count(d.observer) || !pos(d.p) || !d.cov.allFinite()) {
      return fmt::format("detection at t = {} accepted with bad values", d.t);
    }
  }
  for (const GroundTruthSample& g : log.groundtruth) {
    if (auto v = stamp(g.t)) return v;
    if (!ids.count(g.drone) || !pos(g.p)) return fmt::format("groundtruth at t = {} bad", g.t);
  }
  if (t_max - t_min > 2 * io::kMaxLogSpanS) {
    return fmt::format("a log spanning {} s accepted", t_max - t_min);
  }
  return std::nullopt;
}

// What `swarmfuse run` does with a log that passed `check`: it must neither
// throw nor emit a non-finite estimate. Only short logs, to stay fast.
Violation CheckReplay(const SwarmLog& log) {
  Time t0 = INFINITY, t1 = -INFINITY;
  for (const VioSample& s : log.vio) {
    t0 = std::min(t0, s.t);
    t1 = std::max(t1, s.t);
  }
  if (!(t1 - t0 <= 5.0) || log.vio.size() + log.uwb.size() + log.detections.size() > 4000) {
    return std::nullopt;
  }
  // A small window and few initialization trials keep this fast; the code
  // paths are those of the defaults.
  apps::RunConfig config;
  config.threads = 1;
  config.use_comm_model = false;
  config.estimator.keyframes.window_size = 6;
  config.estimator.init.yaw_hypotheses = 4;
  config.estimator.init.translation_trials = 1;
  config.estimator.solver.max_iterations = 5;
  try {
    const eval::ReplayResult r = apps::RunMethod(log, config);
    for (const RelativeEstimate& e : r.estimates) {
      if (!e.pose.p().allFinite() || !std::isfinite(e.pose.yaw())) {
        return fmt::format("run emitted a non-finite estimate at t = {}", e.t);
      }
    }
  } catch (const std::exception& e) {
    return "a log that passes check makes run throw: " + std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace

Violation CheckLogFile(const std::string& file, std::string_view text) {
  const fs::path dir = ScratchDir() / "log";
  static const bool written = [&] {
    WriteTemplateLog(dir);
    return true;
  }();
  (void)written;
  WriteText(dir / file, text);
  io::ValidationReport report;
  try {
    report = io::ValidateLog(dir);
  } catch (const std::exception& e) {
    return UnexpectedException(e, "a validation report");
  }
  std::optional<SwarmLog> log;
  try {
    log = io::ReadLog(dir);
  } catch (const io::LogError& e) {
    if (report.ok()) return "check says OK but ReadLog refuses: " + std::string(e.what());
  } catch (const std::exception& e) {
    return UnexpectedException(e, "io::LogError");
  }
  WriteTemplateFile(dir, file);  // the next input starts from the template
  if (!log) return std::nullopt;
  if (!report.ok()) {
    return "ReadLog accepts what check refuses: " + io::FormatIssue(report.errors.front());
  }
  if (auto v = CheckLogInvariants(*log)) return v;
  return CheckReplay(*log);
}

Violation CheckScenarioYaml(std::string_view text) {
  sim::Scenario scenario;
  try {
    scenario = sim::ParseScenarioYaml(std::string(text), "fuzz.yaml");
  } catch (const sim::ScenarioError&) {
    return std::nullopt;
  } catch (const std::exception& e) {
    return UnexpectedException(e, "sim::ScenarioError");
  }
  std::optional<sim::Flight> flight;
  try {
    flight = sim::PlanFlight(scenario);
  } catch (const sim::ScenarioError&) {
    return std::nullopt;
  } catch (const std::exception& e) {
    return UnexpectedException(e, "sim::ScenarioError");
  }
  if (!std::isfinite(flight->duration()) || flight->duration() > sim::kMaxFlightDurationS) {
    return fmt::format("a flight of {} s was planned", flight->duration());
  }
  // Short flights are simulated too: the log must validate.
  if (flight->duration() > 3.0 || flight->size() > 3) return std::nullopt;
  try {
    const SwarmLog log = sim::Simulate(*flight, scenario.sensors, 1, scenario.name);
    const fs::path out = ScratchDir() / "simulated";
    io::WriteLog(log, out);
    const io::ValidationReport report = io::ValidateLog(out);
    if (!report.ok()) {
      return "the simulator wrote an invalid log: " + io::FormatIssue(report.errors.front());
    }
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // sensor options the models refuse, with their name
  } catch (const std::exception& e) {
    return UnexpectedException(e, "std::invalid_argument");
  }
  return std::nullopt;
}

Violation CheckRunConfig(std::string_view text) {
  try {
    apps::ParseRunConfig(std::string(text), "fuzz.yaml");
  } catch (const apps::ConfigError&) {
  } catch (const std::exception& e) {
    return UnexpectedException(e, "apps::ConfigError");
  }
  return std::nullopt;
}

Violation CheckExperimentConfig(std::string_view text) {
  const fs::path dir = ScratchDir() / "experiment";
  static const bool written = [&] {
    WriteText(dir / "short.yaml", "base: two_drone_aggressive\nname: short\n");
    return true;
  }();
  (void)written;
  try {
    const apps::ExperimentConfig c =
        apps::ParseExperimentConfig(std::string(text), "fuzz.yaml", dir);
    const size_t n = apps::ExpandGrid(c).size();
    // `faults` holds the clean run first: one cell per fault setting.
    if (n != c.scenarios.size() * c.seeds.size() * c.windows.size() * c.pruning.size() *
                 c.strategies.size() * c.faults.size()) {
      return fmt::format("the grid has {} cells, not the product of its axes", n);
    }
  } catch (const apps::ConfigError&) {
  } catch (const std::exception& e) {
    return UnexpectedException(e, "apps::ConfigError");
  }
  return std::nullopt;
}

const std::vector<FuzzTarget>& FuzzTargets() {
  static const std::vector<FuzzTarget> targets = [] {
    std::vector<FuzzTarget> t;
    for (const char* file :
         {io::kVioFile, io::kUwbFile, io::kDetectionsFile, io::kGroundTruthFile, io::kMetaFile}) {
      std::string name = std::string("log_") + file;
      name = name.substr(0, name.find('.'));
      t.push_back({name, [file](std::string_view in) { return CheckLogFile(file, in); }});
    }
    t.push_back({"scenario_yaml", CheckScenarioYaml});
    t.push_back({"run_config", CheckRunConfig});
    t.push_back({"experiment_config", CheckExperimentConfig});
    t.push_back({"import_miluv", CheckMiluvImport});
    t.push_back({"import_murp", CheckMurpImport});
    t.push_back({"import_mrclam", CheckMrclamImport});
    return t;
  }();
  return targets;
}

const FuzzTarget* FindFuzzTarget(std::string_view name) {
  for (const FuzzTarget& t : FuzzTargets()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

}  // namespace swarmfuse::fuzz
