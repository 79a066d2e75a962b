// The on-disk form of a run's results (written by `swarmfuse run`):
//   estimates_<observer>.csv  t,observer,target,x,y,z,yaw,kind,z_ambiguous
//                             (kind: solve|prediction; z_ambiguous: 1 while the data
//                             leaves the z mirror unresolved, optional when read)
//                             [,cov_xx,cov_xy,cov_xz,cov_xyaw,cov_yy,cov_yz,cov_yyaw,
//                              cov_zz,cov_zyaw,cov_yawyaw: when the run has covariances;
//                              empty on rows without one]
//   solves.csv                t,observer,solve_ms,iterations,residuals_before_pruning,
//                             residuals,variables_before_pruning,variables,keyframes
//   init_events.csv           t,observer,target,reinit,normalized_cost
//   health_events.csv         t,observer,drone,kind,value,message  (faults noticed:
//                             vio_jump, silent, back, clock_ahead, clock_offset)
//   detection_labels.csv      estimator,t,observer,track,label,kept  (the ID matching
//                             of anonymous detections; only when there were any)
//   run.json                  method, wall time, log duration, message counts
#ifndef SWARMFUSE_EVAL_RESULTS_IO_H_
#define SWARMFUSE_EVAL_RESULTS_IO_H_

#include <filesystem>
#include <string>
#include <vector>

#include "eval/replay.h"

namespace swarmfuse::eval {

void WriteResults(const ReplayResult& result, const std::string& method,
                  const std::filesystem::path& dir);
// A running node's results, appended as they come to the files WriteResults
// writes (its run.json excepted), whole lines at a time: a process killed at
// any moment leaves files that ReadResults(dir, kPartial) reads, up to its
// last Append.
// Estimates go to estimates_<observer>.csv, in the order appended.
class ResultsAppender {
 public:
  // Creates `dir` and the four CSV files with their headers (truncating
  // any there); `with_covariance` adds the covariance columns. Throws
  // std::runtime_error naming the file.
  ResultsAppender(const std::filesystem::path& dir, DroneId observer, bool with_covariance = false);
  ~ResultsAppender();
  ResultsAppender(const ResultsAppender&) = delete;
  ResultsAppender& operator=(const ResultsAppender&) = delete;
  void Append(const std::vector<RelativeEstimate>& estimates, const std::vector<SolveStats>& solves,
              const std::vector<InitEvent>& init_events,
              const std::vector<HealthEvent>& health_events = {});

 private:
  static constexpr int kAppendedFiles = 4;  // estimates, solves, init and health events
  std::filesystem::path paths_[kAppendedFiles];
  int fds_[kAppendedFiles] = {-1, -1, -1, -1};
  bool with_covariance_ = false;
};

// kComplete requires run.json, which WriteResults writes last, so that an
// interrupted run never passes for a whole one; kPartial reads what a
// ResultsAppender left (a killed node's files).
enum class ResultsCompleteness { kComplete, kPartial };

// Throws io::LogError naming file, line and column on bad input.
ReplayResult ReadResults(const std::filesystem::path& dir,
                         ResultsCompleteness need = ResultsCompleteness::kComplete);

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_RESULTS_IO_H_
