// Per-stream time order of a log's CSV files (used by log_reader.cc).
#ifndef SWARMFUSE_IO_TIME_ORDER_H_
#define SWARMFUSE_IO_TIME_ORDER_H_

#include <fmt/format.h>

#include <map>

#include "core/types.h"
#include "io/csv_reader.h"

namespace swarmfuse::io {

// Per-stream time order: each sender's stamps must not decrease. Keeps each
// sender's first and last row: with the order checked, they hold its
// extreme stamps, which the log-span check needs.
class TimeOrder {
 public:
  struct Stamp {
    Time t;
    int line;
  };
  explicit TimeOrder(const char* who) : who_(who) {}
  bool Check(CsvReader& r, int col_t, DroneId id, Time t) {
    auto [it, inserted] = last_.try_emplace(id, Stamp{t, r.line()});
    if (inserted) {
      first_.emplace(id, Stamp{t, r.line()});
      return true;
    }
    if (t < it->second.t) {
      r.Error(col_t, fmt::format("time runs backwards for {} {}: {} comes after {} (line {})", who_,
                                 id, t, it->second.t, it->second.line));
      return false;
    }
    it->second = {t, r.line()};
    return true;
  }
  const std::map<DroneId, Stamp>& first() const { return first_; }
  const std::map<DroneId, Stamp>& last() const { return last_; }

 private:
  const char* who_;
  std::map<DroneId, Stamp> first_, last_;
};

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_TIME_ORDER_H_
