// The files of `swarmfuse experiment` (docs/experiments.md): runs.csv,
// pairs.csv and timeseries/<run_id>.csv, written atomically, and read back
// by --resume.
#include <fmt/format.h>

#include <charconv>
#include <functional>
#include <map>
#include <utility>

#include "apps/experiment.h"
#include "apps/provenance.h"
#include "io/atomic_file.h"
#include "io/csv_reader.h"
#include "io/log_error.h"

namespace swarmfuse::apps {
namespace fs = std::filesystem;

namespace {

// The columns of runs.csv, each with its writer and reader, so that the
// two cannot drift apart (--resume reads what the experiment wrote).
struct RunColumn {
  const char* name;
  std::function<std::string(const RunRow&)> write;
  std::function<bool(std::string_view, RunRow&)> read;
};

std::string Text(double v) { return fmt::format("{}", v); }

// A number as written: nan and inf read back (they mark "nothing measured").
bool Number(std::string_view s, double& out) { return io::ParseDouble(s, out); }

template <typename T>
RunColumn Count(const char* name, T RunRow::*field) {
  return {name, [field](const RunRow& r) { return fmt::format("{}", r.*field); },
          [field](std::string_view s, RunRow& r) {
            const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), r.*field);
            return ec == std::errc() && ptr == s.data() + s.size();
          }};
}

RunColumn Real(const char* name, double RunRow::*field) {
  return {name, [field](const RunRow& r) { return Text(r.*field); },
          [field](std::string_view s, RunRow& r) { return Number(s, r.*field); }};
}

RunColumn Stat(const char* name, eval::ErrorStats RunRow::*stats, double eval::ErrorStats::*f) {
  return {name, [stats, f](const RunRow& r) { return Text(r.*stats.*f); },
          [stats, f](std::string_view s, RunRow& r) { return Number(s, r.*stats.*f); }};
}

RunColumn Str(const char* name, std::string RunRow::*field) {
  return {name, [field](const RunRow& r) { return r.*field; },
          [field](std::string_view s, RunRow& r) {
            r.*field = std::string(s);
            return true;
          }};
}

const std::vector<RunColumn>& RunColumns() {
  using S = eval::ErrorStats;
  static const std::vector<RunColumn> columns = {
      Str("run_id", &RunRow::run_id),
      Str("scenario", &RunRow::scenario),
      Count("seed", &RunRow::seed),
      Str("strategy", &RunRow::strategy),
      {"pruning", [](const RunRow& r) { return std::string(r.pruning ? "true" : "false"); },
       [](std::string_view s, RunRow& r) {
         r.pruning = s == "true";
         return s == "true" || s == "false";
       }},
      Count("window", &RunRow::window),
      Stat("rmse_x_m", &RunRow::realtime, &S::rmse_x_m),
      Stat("rmse_y_m", &RunRow::realtime, &S::rmse_y_m),
      Stat("rmse_z_m", &RunRow::realtime, &S::rmse_z_m),
      Stat("rmse_yaw_deg", &RunRow::realtime, &S::rmse_yaw_deg),
      Stat("rmse_pos_m", &RunRow::realtime, &S::rmse_pos_m),
      Stat("solve_rmse_pos_m", &RunRow::solve, &S::rmse_pos_m),
      Stat("solve_rmse_yaw_deg", &RunRow::solve, &S::rmse_yaw_deg),
      {"scored_estimates", [](const RunRow& r) { return fmt::format("{}", r.realtime.n); },
       [](std::string_view s, RunRow& r) {
         const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), r.realtime.n);
         return ec == std::errc() && ptr == s.data() + s.size();
       }},
      Real("solve_ms_median", &RunRow::solve_ms_median),
      Real("solve_ms_p95", &RunRow::solve_ms_p95),
      Count("solves", &RunRow::solves),
      Real("residuals_median", &RunRow::residuals),
      Real("residuals_before_pruning_median", &RunRow::residuals_before_pruning),
      Real("variables_median", &RunRow::variables),
      Real("variables_before_pruning_median", &RunRow::variables_before_pruning),
      Real("keyframes_median", &RunRow::keyframes),
      Real("init_time_s", &RunRow::init_time_s),
      Count("uninitialized_pairs", &RunRow::uninitialized_pairs),
      Real("wall_s", &RunRow::wall_s),
      Count("replay_threads", &RunRow::replay_threads),
      Count("solver_threads", &RunRow::solver_threads),
      Str("fault", &RunRow::fault),
      {"fault_drone", [](const RunRow& r) { return fmt::format("{}", r.fault_drone); },
       [](std::string_view s, RunRow& r) { return io::ParseInt(s, r.fault_drone); }},
      Real("scored_fraction", &RunRow::scored_fraction),
      Real("rmse_pos_m_unaffected", &RunRow::rmse_pos_m_unaffected),
      Real("recovery_s", &RunRow::recovery_s),
      Count("nonfinite_estimates", &RunRow::nonfinite_estimates),
      Count("vio_jumps", &RunRow::vio_jumps),
      Count("silent_reports", &RunRow::silent_reports),
      Count("clock_warnings", &RunRow::clock_warnings),
      // The provenance.json beside runs.csv (written by the command).
      {"provenance", [](const RunRow&) { return std::string(kProvenanceFile); },
       [](std::string_view s, RunRow&) { return s == kProvenanceFile; }},
      // Last, and with commas made safe: the error message of a failed run.
      {"status",
       [](const RunRow& r) {
         std::string s = r.status;
         for (char& c : s) c = (c == ',' || c == '\n' || c == '\r') ? ';' : c;
         return s;
       },
       [](std::string_view s, RunRow& r) {
         r.status = std::string(s);
         return !s.empty();
       }},
  };
  return columns;
}

}  // namespace

void WriteRunsCsv(const std::vector<RunRow>& rows, const fs::path& path) {
  // Atomic, so that a reader never sees half a file while the experiment
  // rewrites it after every run.
  io::AtomicFile f(path);
  std::string header;
  for (const RunColumn& c : RunColumns())
    header += (header.empty() ? "" : ",") + std::string(c.name);
  f.out().print("{}\n", header);
  for (const RunRow& r : rows) {
    std::string line;
    for (const RunColumn& c : RunColumns()) line += (line.empty() ? "" : ",") + c.write(r);
    f.out().print("{}\n", line);
  }
  f.Commit();
}

void WritePairsCsv(const std::vector<RunRow>& rows, const fs::path& path) {
  io::AtomicFile f(path);
  f.out().print("run_id,observer,target,n,rmse_pos_m,rmse_yaw_deg,scored_fraction\n");
  for (const RunRow& r : rows) {
    for (const PairRow& p : r.pairs) {
      f.out().print("{},{},{},{},{},{},{}\n", r.run_id, p.observer, p.target, p.n, p.rmse_pos_m,
                    p.rmse_yaw_deg, p.scored_fraction);
    }
  }
  f.Commit();
}

std::vector<RunRow> ReadRunsCsv(const fs::path& runs, const fs::path& pairs) {
  io::IssueSink sink = io::IssueSink::Throwing();
  const auto text = [](const fs::path& p) {
    auto t = io::ReadFileText(p);
    if (!t) throw io::LogError({p.string(), 0, "", "cannot read the file"});
    return std::move(*t);
  };
  std::vector<RunRow> rows;
  std::map<std::string, size_t> index;
  {
    io::CsvReader csv(runs.string(), text(runs), sink);
    csv.ReadHeader();
    std::vector<int> cols;
    for (const RunColumn& c : RunColumns()) cols.push_back(csv.Require(c.name));
    while (csv.Next()) {
      RunRow r;
      for (size_t i = 0; i < cols.size(); ++i) {
        if (!RunColumns()[i].read(csv.Field(cols[i]), r)) {
          csv.Error(cols[i], fmt::format("cannot read '{}'", csv.Field(cols[i])));
        }
      }
      index[r.run_id] = rows.size();
      rows.push_back(std::move(r));
    }
  }
  if (!fs::exists(pairs)) return rows;
  io::CsvReader csv(pairs.string(), text(pairs), sink);
  csv.ReadHeader();
  const int c_id = csv.Require("run_id"), c_o = csv.Require("observer"),
            c_t = csv.Require("target"), c_n = csv.Require("n"), c_p = csv.Require("rmse_pos_m"),
            c_y = csv.Require("rmse_yaw_deg"), c_f = csv.Require("scored_fraction");
  while (csv.Next()) {
    PairRow p;
    int n = 0;
    const auto it = index.find(std::string(csv.Field(c_id)));
    if (it == index.end()) csv.Error(c_id, "a run that runs.csv does not have");
    if (!csv.GetInt(c_o, p.observer) || !csv.GetInt(c_t, p.target) || !csv.GetInt(c_n, n) ||
        !Number(csv.Field(c_p), p.rmse_pos_m) || !Number(csv.Field(c_y), p.rmse_yaw_deg) ||
        !csv.GetDouble(c_f, p.scored_fraction)) {
      csv.Error(-1, "cannot read the pair");
    }
    p.n = static_cast<size_t>(std::max(0, n));
    rows[it->second].pairs.push_back(p);
  }
  return rows;
}

void WriteTimeseriesCsv(const std::vector<ErrorSample>& samples, const fs::path& path) {
  io::AtomicFile f(path);
  f.out().print("t,observer,target,err_pos_m,err_yaw_deg\n");
  for (const ErrorSample& s : samples) {
    f.out().print("{:.3f},{},{},{:.6g},{:.6g}\n", s.t, s.observer, s.target, s.err_pos_m,
                  s.err_yaw_deg);
  }
  f.Commit();
}

}  // namespace swarmfuse::apps
