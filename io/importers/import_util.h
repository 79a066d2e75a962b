// Steps shared by the importers: ordering and de-duplicating each stream,
// cropping, and the meta every imported log carries.
#ifndef SWARMFUSE_IO_IMPORTERS_IMPORT_UTIL_H_
#define SWARMFUSE_IO_IMPORTERS_IMPORT_UTIL_H_

#include <string>
#include <vector>

#include "core/swarm_log.h"
#include "io/importers/import_report.h"
#include "io/importers/vio_synthesis.h"

namespace swarmfuse::importers {

// Each sorts by (time, sender, …), drops exact duplicates, and drops all but
// one row of a same-time conflict (same sender and time, or same pair and
// time for ranges, but different values): the first in file order is kept.
// Counts go to `stats` (duplicates, conflicts, kept).
void CleanGroundTruth(std::vector<GroundTruthSample>& rows, StreamStats& stats);
void CleanVio(std::vector<VioSample>& rows, StreamStats& stats);
// Drops ground-truth rows stamped less than min_fraction × the drone's median
// sample period after its previous kept row (time-sorted rows). Stamps that
// are reception times jitter: a row can arrive late and the next one on time,
// a fraction of a millisecond apart but a full period apart in position, and
// a velocity differenced over that gap is tens of m/s. Counted in
// stats.dropped.
void DropJitteredGroundTruth(std::vector<GroundTruthSample>& rows, double min_fraction,
                             StreamStats& stats);
void CleanUwb(std::vector<UwbRange>& rows, StreamStats& stats);
// Detections of the same pair at the same time are kept (a camera can see a
// target twice in one frame only by mistake, but both rows are real output).
void CleanDetections(std::vector<Detection>& rows, StreamStats& stats);

// Earliest time over all streams (0 for an empty log).
Time EarliestTime(const SwarmLog& log);
// Drops rows after t_end from every stream.
void CropLog(SwarmLog& log, Time t_end);

// "1.23 m" style helpers for notes.
std::string DescribeVio(const VioSynthesisOptions& options, const VioSynthesisInfo& info);

// Rows of `rows` whose t lies outside the [first, last] VIO time of `sender(row)`.
template <typename Row, typename SenderFn>
size_t CountOutsideVio(const std::vector<Row>& rows, const std::vector<VioSample>& vio,
                       SenderFn sender);

}  // namespace swarmfuse::importers

#include <map>
#include <utility>

namespace swarmfuse::importers {

template <typename Row, typename SenderFn>
size_t CountOutsideVio(const std::vector<Row>& rows, const std::vector<VioSample>& vio,
                       SenderFn sender) {
  std::map<DroneId, std::pair<Time, Time>> span;
  for (const VioSample& s : vio) {
    auto [it, inserted] = span.try_emplace(s.drone, s.t, s.t);
    if (!inserted) {
      it->second.first = std::min(it->second.first, s.t);
      it->second.second = std::max(it->second.second, s.t);
    }
  }
  size_t n = 0;
  for (const Row& r : rows) {
    const auto it = span.find(sender(r));
    n += it == span.end() || r.t < it->second.first || r.t > it->second.second;
  }
  return n;
}

}  // namespace swarmfuse::importers

#endif  // SWARMFUSE_IO_IMPORTERS_IMPORT_UTIL_H_
