#include "eval/results_io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/os.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "io/atomic_file.h"
#include "io/csv_reader.h"
#include "io/log_error.h"

namespace swarmfuse::eval {
namespace fs = std::filesystem;

namespace {

constexpr const char* kEstimatesHeader = "t,observer,target,x,y,z,yaw,kind,z_ambiguous\n";
constexpr const char* kSolvesHeader =
    "t,observer,solve_ms,iterations,residuals_before_pruning,residuals,"
    "variables_before_pruning,variables,keyframes\n";
constexpr const char* kInitEventsHeader = "t,observer,target,reinit,normalized_cost\n";
constexpr const char* kHealthEventsHeader = "t,observer,drone,kind,value,message\n";
constexpr const char* kLabelsFile = "detection_labels.csv";
constexpr const char* kLabelsHeader = "estimator,t,observer,track,label,kept\n";

// The upper triangle of an estimate's covariance, row by row, as columns of
// estimates_<observer>.csv when the run has covariances.
constexpr const char* kCovColumns[10] = {"cov_xx", "cov_xy",   "cov_xz", "cov_xyaw", "cov_yy",
                                         "cov_yz", "cov_yyaw", "cov_zz", "cov_zyaw", "cov_yawyaw"};
constexpr int kCovRow[10] = {0, 0, 0, 0, 1, 1, 1, 2, 2, 3};
constexpr int kCovCol[10] = {0, 1, 2, 3, 1, 2, 3, 2, 3, 3};

std::string EstimatesHeader(bool with_covariance) {
  std::string h = kEstimatesHeader;
  if (!with_covariance) return h;
  h.pop_back();
  for (const char* c : kCovColumns) h += std::string(",") + c;
  return h + "\n";
}

std::string EstimateRow(const RelativeEstimate& e, bool with_covariance = false) {
  std::string row = fmt::format("{},{},{},{},{},{},{},{},{}", e.t, e.observer, e.target,
                                e.pose.p().x(), e.pose.p().y(), e.pose.p().z(), e.pose.yaw(),
                                e.kind == RelativeEstimate::Kind::kSolve ? "solve" : "prediction",
                                e.z_ambiguous ? 1 : 0);
  if (with_covariance) {
    for (int i = 0; i < 10; ++i) {
      row += e.covariance ? fmt::format(",{}", (*e.covariance)(kCovRow[i], kCovCol[i])) : ",";
    }
  }
  return row + "\n";
}
std::string SolveRow(const SolveStats& s) {
  return fmt::format("{},{},{},{},{},{},{},{},{}\n", s.t, s.observer, s.solve_ms, s.iterations,
                     s.residuals_before_pruning, s.residuals, s.variables_before_pruning,
                     s.variables, s.keyframes);
}
std::string InitEventRow(const InitEvent& e) {
  return fmt::format("{},{},{},{},{}\n", e.t, e.observer, e.target, e.reinit ? 1 : 0,
                     e.normalized_cost);
}
std::string HealthEventRow(const HealthEvent& e) {
  // The message is one quoted field: no quotes or commas inside it.
  std::string message = e.message;
  std::replace(message.begin(), message.end(), '"', '\'');
  std::replace(message.begin(), message.end(), ',', ';');
  return fmt::format("{},{},{},{},{},\"{}\"\n", e.t, e.observer, e.drone, e.kind, e.value, message);
}
std::string LabelRow(const DetectionLabel& l) {
  return fmt::format("{},{},{},{},{},{}\n", l.estimator, l.t, l.observer, l.track_id, l.label,
                     l.kept ? 1 : 0);
}
fs::path EstimatesFile(const fs::path& dir, DroneId observer) {
  return dir / fmt::format("estimates_{}.csv", observer);
}

// Writes all of `text` with write(2): whole lines reach the file at once, so a
// killed writer leaves no partial line behind.
void WriteAll(int fd, const std::string& text, const fs::path& path) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(path.string() + ": write failed: " + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

}  // namespace

void WriteResults(const ReplayResult& result, const std::string& method, const fs::path& dir) {
  // run.json goes first and comes back last: ReadResults requires it, so an
  // interrupted write never passes for complete results (io/atomic_file.h).
  fs::create_directories(dir);
  io::RemoveStaleTemporaries(dir);
  fs::remove(dir / "run.json");
  std::map<DroneId, std::vector<const RelativeEstimate*>> by_observer;
  for (const auto& e : result.estimates) by_observer[e.observer].push_back(&e);
  // Estimates of observers this run does not have are a previous run's.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    int id = 0;
    if (name.rfind("estimates_", 0) == 0 && entry.path().extension() == ".csv" &&
        io::ParseInt(name.substr(10, name.size() - 14), id) && !by_observer.count(id)) {
      fs::remove(entry.path());
    }
  }
  for (auto& [obs, list] : by_observer) {
    std::stable_sort(list.begin(), list.end(),
                     [](const auto* a, const auto* b) { return a->t < b->t; });
    const bool cov = std::any_of(list.begin(), list.end(), [](const RelativeEstimate* e) {
      return e->covariance.has_value();
    });
    io::AtomicFile f(EstimatesFile(dir, obs));
    f.out().print("{}", EstimatesHeader(cov));
    for (const auto* e : list) f.out().print("{}", EstimateRow(*e, cov));
    f.Commit();
  }
  {
    io::AtomicFile f(dir / "solves.csv");
    f.out().print("{}", kSolvesHeader);
    for (const auto& s : result.solves) f.out().print("{}", SolveRow(s));
    f.Commit();
  }
  {
    io::AtomicFile f(dir / "init_events.csv");
    f.out().print("{}", kInitEventsHeader);
    for (const auto& e : result.init_events) f.out().print("{}", InitEventRow(e));
    f.Commit();
  }
  {
    io::AtomicFile f(dir / "health_events.csv");
    f.out().print("{}", kHealthEventsHeader);
    for (const auto& e : result.health_events) f.out().print("{}", HealthEventRow(e));
    f.Commit();
  }
  if (result.detection_labels.empty()) {
    fs::remove(dir / kLabelsFile);  // a stale one would pass for this run's
  } else {
    io::AtomicFile f(dir / kLabelsFile);
    f.out().print("{}", kLabelsHeader);
    for (const auto& l : result.detection_labels) f.out().print("{}", LabelRow(l));
    f.Commit();
  }
  nlohmann::json j;
  j["method"] = method;
  j["wall_s"] = result.wall_s;
  j["log_duration_s"] = result.log_duration_s;
  j["messages_sent"] = result.messages_sent;
  j["messages_lost"] = result.messages_lost;
  j["messages_duplicated"] = result.messages_duplicated;
  io::WriteFileAtomic(dir / "run.json", j.dump(2) + "\n");
}

ResultsAppender::ResultsAppender(const fs::path& dir, DroneId observer, bool with_covariance)
    : with_covariance_(with_covariance) {
  fs::create_directories(dir);
  const fs::path paths[kAppendedFiles] = {EstimatesFile(dir, observer), dir / "solves.csv",
                                          dir / "init_events.csv", dir / "health_events.csv"};
  const std::string estimates_header = EstimatesHeader(with_covariance);
  const char* headers[kAppendedFiles] = {estimates_header.c_str(), kSolvesHeader, kInitEventsHeader,
                                         kHealthEventsHeader};
  for (int i = 0; i < kAppendedFiles; ++i) {
    paths_[i] = paths[i];
    fds_[i] = ::open(paths[i].c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
    if (fds_[i] < 0) {
      throw std::runtime_error(paths[i].string() + ": cannot create: " + std::strerror(errno));
    }
    WriteAll(fds_[i], headers[i], paths[i]);
  }
}

ResultsAppender::~ResultsAppender() {
  for (int fd : fds_) {
    if (fd >= 0) ::close(fd);
  }
}

void ResultsAppender::Append(const std::vector<RelativeEstimate>& estimates,
                             const std::vector<SolveStats>& solves,
                             const std::vector<InitEvent>& init_events,
                             const std::vector<HealthEvent>& health_events) {
  std::string rows[kAppendedFiles];
  for (const auto& e : estimates) rows[0] += EstimateRow(e, with_covariance_);
  for (const auto& s : solves) rows[1] += SolveRow(s);
  for (const auto& e : init_events) rows[2] += InitEventRow(e);
  for (const auto& e : health_events) rows[3] += HealthEventRow(e);
  for (int i = 0; i < kAppendedFiles; ++i) {
    if (!rows[i].empty()) WriteAll(fds_[i], rows[i], paths_[i]);
  }
}

namespace {

std::string Text(const fs::path& p) {
  auto t = io::ReadFileText(p);
  if (!t) throw io::LogError({p.string(), 0, "", "cannot open file"});
  return *t;
}

}  // namespace

namespace {

// The covariance columns of a row: all ten empty is none; some empty is an
// error.
bool ReadCovariance(io::CsvReader& csv, const int (&cols)[10], std::optional<Matrix4>* out) {
  int empty = 0;
  for (int c : cols) empty += csv.Field(c).empty();
  if (empty == 10) return true;
  Matrix4 m;
  for (int i = 0; i < 10; ++i) {
    double v = 0;
    if (csv.Field(cols[i]).empty()) {
      csv.Error(cols[i], "a covariance entry is missing while others are given");
      return false;
    }
    if (!csv.GetDouble(cols[i], v)) return false;
    m(kCovRow[i], kCovCol[i]) = m(kCovCol[i], kCovRow[i]) = v;
  }
  *out = m;
  return true;
}

void ReadEstimatesFile(const fs::path& path, io::IssueSink& sink, ReplayResult* r) {
  io::CsvReader csv(path.string(), Text(path), sink);
  if (!csv.ReadHeader()) return;
  const int ct = csv.Require("t"), co = csv.Require("observer"), cg = csv.Require("target"),
            cx = csv.Require("x"), cy = csv.Require("y"), cz = csv.Require("z"),
            cw = csv.Require("yaw"), ck = csv.Require("kind");
  const int cza = csv.Find("z_ambiguous");  // optional: older files lack it
  int cov[10];
  bool has_cov = true;
  for (int i = 0; i < 10; ++i) has_cov = (cov[i] = csv.Find(kCovColumns[i])) >= 0 && has_cov;
  while (csv.Next()) {
    RelativeEstimate e;
    double x, y, z, yaw;
    if (!csv.GetDouble(ct, e.t) || !csv.GetInt(co, e.observer) || !csv.GetInt(cg, e.target) ||
        !csv.GetDouble(cx, x) || !csv.GetDouble(cy, y) || !csv.GetDouble(cz, z) ||
        !csv.GetDouble(cw, yaw)) {
      continue;
    }
    const std::string_view kind = csv.Field(ck);
    if (kind == "solve") {
      e.kind = RelativeEstimate::Kind::kSolve;
    } else if (kind == "prediction") {
      e.kind = RelativeEstimate::Kind::kPrediction;
    } else {
      csv.Error(ck, "expected 'solve' or 'prediction', got '" + std::string(kind) + "'");
      continue;
    }
    if (has_cov && !ReadCovariance(csv, cov, &e.covariance)) continue;
    int za = 0;
    if (!csv.GetOptionalInt(cza, za)) continue;
    if (za != 0 && za != 1) {
      csv.Error(cza, "expected 0 or 1, got " + std::to_string(za));
      continue;
    }
    e.z_ambiguous = za == 1;
    e.pose = Pose4(x, y, z, yaw);
    r->estimates.push_back(e);
  }
}

void ReadSolves(const fs::path& path, io::IssueSink& sink, ReplayResult* r) {
  io::CsvReader csv(path.string(), Text(path), sink);
  if (!csv.ReadHeader()) return;
  const int ct = csv.Require("t"), co = csv.Require("observer"), cm = csv.Require("solve_ms"),
            ci = csv.Find("iterations"), crb = csv.Find("residuals_before_pruning"),
            cr = csv.Find("residuals"), cvb = csv.Find("variables_before_pruning"),
            cv = csv.Find("variables"), ck = csv.Find("keyframes");
  while (csv.Next()) {
    SolveStats s;
    if (!csv.GetDouble(ct, s.t) || !csv.GetInt(co, s.observer) || !csv.GetDouble(cm, s.solve_ms) ||
        !csv.GetOptionalInt(ci, s.iterations) ||
        !csv.GetOptionalInt(crb, s.residuals_before_pruning) ||
        !csv.GetOptionalInt(cr, s.residuals) ||
        !csv.GetOptionalInt(cvb, s.variables_before_pruning) ||
        !csv.GetOptionalInt(cv, s.variables) || !csv.GetOptionalInt(ck, s.keyframes)) {
      continue;
    }
    r->solves.push_back(s);
  }
}

void ReadInitEvents(const fs::path& path, io::IssueSink& sink, ReplayResult* r) {
  io::CsvReader csv(path.string(), Text(path), sink);
  if (!csv.ReadHeader()) return;
  const int ct = csv.Require("t"), co = csv.Require("observer"), cg = csv.Require("target"),
            cr = csv.Find("reinit"), cc = csv.Find("normalized_cost");
  while (csv.Next()) {
    InitEvent e;
    int reinit = 0;
    if (!csv.GetDouble(ct, e.t) || !csv.GetInt(co, e.observer) || !csv.GetInt(cg, e.target) ||
        !csv.GetOptionalInt(cr, reinit) || !csv.GetOptionalDouble(cc, e.normalized_cost)) {
      continue;
    }
    e.reinit = reinit != 0;
    r->init_events.push_back(e);
  }
}

void ReadHealthEvents(const fs::path& path, io::IssueSink& sink, ReplayResult* r) {
  io::CsvReader csv(path.string(), Text(path), sink);
  if (!csv.ReadHeader()) return;
  const int ct = csv.Require("t"), co = csv.Require("observer"), cd = csv.Require("drone"),
            ck = csv.Require("kind"), cv = csv.Find("value"), cm = csv.Find("message");
  while (csv.Next()) {
    HealthEvent e;
    if (!csv.GetDouble(ct, e.t) || !csv.GetInt(co, e.observer) || !csv.GetInt(cd, e.drone) ||
        !csv.GetOptionalDouble(cv, e.value)) {
      continue;
    }
    e.kind = std::string(csv.Field(ck));
    if (cm >= 0) {
      std::string_view m = csv.Field(cm);
      if (m.size() >= 2 && m.front() == '"' && m.back() == '"') m = m.substr(1, m.size() - 2);
      e.message = std::string(m);
    }
    r->health_events.push_back(std::move(e));
  }
}

void ReadLabels(const fs::path& path, io::IssueSink& sink, ReplayResult* r) {
  io::CsvReader csv(path.string(), Text(path), sink);
  if (!csv.ReadHeader()) return;
  const int ce = csv.Require("estimator"), ct = csv.Require("t"), co = csv.Require("observer"),
            ck = csv.Require("track"), cl = csv.Require("label"), cp = csv.Require("kept");
  while (csv.Next()) {
    DetectionLabel l;
    int kept = 0;
    if (csv.GetInt(ce, l.estimator) && csv.GetDouble(ct, l.t) && csv.GetInt(co, l.observer) &&
        csv.GetInt(ck, l.track_id) && csv.GetInt(cl, l.label) && csv.GetInt(cp, kept)) {
      l.kept = kept != 0;
      r->detection_labels.push_back(l);
    }
  }
}

}  // namespace

ReplayResult ReadResults(const fs::path& dir, ResultsCompleteness need) {
  if (!fs::is_directory(dir)) {
    throw io::LogError({dir.string(), 0, "", "results directory does not exist"});
  }
  ReplayResult r;
  io::IssueSink sink = io::IssueSink::Throwing();
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("estimates_", 0) == 0 && entry.path().extension() == ".csv") {
      files.push_back(entry.path());
    }
  }
  if (files.empty()) {
    throw io::LogError({dir.string(), 0, "", "no estimates_<observer>.csv files in results"});
  }
  std::sort(files.begin(), files.end());
  for (const auto& path : files) ReadEstimatesFile(path, sink, &r);
  if (need == ResultsCompleteness::kComplete && !fs::exists(dir / "run.json")) {
    throw io::LogError({(dir / "run.json").string(), 0, "",
                        "missing: the results are incomplete (a run that was interrupted? "
                        "run.json is written last)"});
  }
  if (fs::exists(dir / "solves.csv")) ReadSolves(dir / "solves.csv", sink, &r);
  if (fs::exists(dir / "init_events.csv")) ReadInitEvents(dir / "init_events.csv", sink, &r);
  if (fs::exists(dir / "health_events.csv")) {
    ReadHealthEvents(dir / "health_events.csv", sink, &r);
  }
  if (fs::exists(dir / kLabelsFile)) ReadLabels(dir / kLabelsFile, sink, &r);
  return r;
}

}  // namespace swarmfuse::eval
