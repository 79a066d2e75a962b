#include "io/importers/stream_cleaning.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "io/importers/import_util.h"

namespace swarmfuse::importers {
namespace {

struct Row {
  double t;
  int sender;
  double value;
};

const auto kLess = [](const Row& a, const Row& b) {
  return std::tie(a.t, a.sender) < std::tie(b.t, b.sender);
};
const auto kSameValue = [](const Row& a, const Row& b) { return a.value == b.value; };

TEST(StreamCleaningTest, CountsOutOfOrderPerSender) {
  // Sender 1 goes back once; sender 2 interleaves earlier times but is in
  // order by itself; irregular spacing and a long gap are fine.
  const std::vector<Row> rows = {{0.0, 1, 0},   {5.0, 2, 0},  {0.013, 1, 0}, {7.5, 2, 0},
                                 {0.011, 1, 0}, {30.0, 1, 0}, {12.0, 1, 0},  {7.5, 2, 0}};
  EXPECT_EQ(CountOutOfOrder(
                rows, [](const Row& r) { return r.t; }, [](const Row& r) { return r.sender; }),
            2u);
}

TEST(StreamCleaningTest, SortsAndDropsOnlyExactDuplicates) {
  std::vector<Row> rows = {{2.0, 1, 7}, {1.0, 1, 3}, {2.0, 1, 8}, {1.0, 2, 3},
                           {2.0, 1, 7}, {1.0, 1, 3}, {0.5, 1, 1}};
  EXPECT_EQ(SortAndDropDuplicates(rows, kLess, kSameValue), 2u);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].t, 0.5);
  EXPECT_EQ(rows[1].t, 1.0);
  EXPECT_EQ(rows[1].sender, 1);
  EXPECT_EQ(rows[2].sender, 2);
  // Stable: the two different values at t = 2 keep their file order.
  EXPECT_EQ(rows[3].value, 7);
  EXPECT_EQ(rows[4].value, 8);
}

TEST(StreamCleaningTest, DuplicateSeparatedByAConflictIsStillFound) {
  std::vector<Row> rows = {{1.0, 1, 5}, {1.0, 1, 6}, {1.0, 1, 5}};
  EXPECT_EQ(SortAndDropDuplicates(rows, kLess, kSameValue), 1u);
  EXPECT_EQ(rows.size(), 2u);
}

TEST(StreamCleaningTest, KeepsFirstOrLastOfAConflict) {
  std::vector<Row> rows = {{1.0, 1, 5}, {1.0, 1, 6}, {1.0, 2, 0}, {2.0, 1, 9}};
  std::vector<Row> first = rows, last = rows;
  EXPECT_EQ(KeepOnePerClass(first, kLess, false), 1u);
  EXPECT_EQ(KeepOnePerClass(last, kLess, true), 1u);
  ASSERT_EQ(first.size(), 3u);
  ASSERT_EQ(last.size(), 3u);
  EXPECT_EQ(first[0].value, 5);
  EXPECT_EQ(last[0].value, 6);
  EXPECT_EQ(first[1].sender, 2);
  EXPECT_EQ(last[2].value, 9);
}

TEST(StreamCleaningTest, EmptyInput) {
  std::vector<Row> rows;
  EXPECT_EQ(SortAndDropDuplicates(rows, kLess, kSameValue), 0u);
  EXPECT_EQ(KeepOnePerClass(rows, kLess, true), 0u);
  EXPECT_EQ(CountOutOfOrder(
                rows, [](const Row& r) { return r.t; }, [](const Row& r) { return r.sender; }),
            0u);
}

TEST(DropJitteredGroundTruthTest, DropsRowsFarCloserThanThePeriod) {
  // Drone 1 at 100 Hz with one row late (0.029 instead of 0.02) and the next
  // on time 1 ms later; drone 2 at 50 Hz is untouched by drone 1's period.
  std::vector<GroundTruthSample> rows;
  auto add = [&](DroneId d, double t) {
    GroundTruthSample g;
    g.drone = d;
    g.t = t;
    rows.push_back(g);
  };
  for (double t : {0.0, 0.01, 0.029, 0.03, 0.04, 0.05}) add(1, t);
  for (double t : {0.0, 0.02, 0.04}) add(2, t);
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.t < b.t; });
  StreamStats stats;
  DropJitteredGroundTruth(rows, 0.5, stats);
  std::vector<double> kept1;
  int kept2 = 0;
  for (const auto& g : rows) {
    if (g.drone == 1) kept1.push_back(g.t);
    kept2 += g.drone == 2;
  }
  EXPECT_EQ(kept1, (std::vector<double>{0.0, 0.01, 0.029, 0.04, 0.05}));
  EXPECT_EQ(kept2, 3);
  EXPECT_EQ(stats.dropped.begin()->second, 1u);
  EXPECT_EQ(stats.kept, 8u);
}

}  // namespace
}  // namespace swarmfuse::importers
