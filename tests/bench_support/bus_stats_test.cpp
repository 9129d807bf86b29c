// The order statistics and result lines of the bus benchmarks (bench/bus_stats.hpp).
#include "bus_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

namespace arm::bench {
namespace {

TEST(BusStats, PercentileIsNearestRank) {
  std::vector<double> v(100);
  std::iota(v.begin(), v.end(), 1.0);  // 1..100, shuffled below
  std::swap(v[0], v[99]);
  std::swap(v[10], v[50]);
  EXPECT_EQ(percentile(v, 50.0), 50.0);
  EXPECT_EQ(percentile(v, 99.0), 99.0);
  EXPECT_EQ(percentile(v, 100.0), 100.0);
  EXPECT_EQ(percentile(v, 0.0), 1.0);
  EXPECT_EQ(percentile(v, 0.5), 1.0);
  EXPECT_EQ(percentile(v, 1.5), 2.0);
  EXPECT_EQ(v[0], 100.0);  // the caller's order is kept
}

TEST(BusStats, PercentileOfSmallAndEmptySamples) {
  EXPECT_EQ(percentile({7.0}, 99.0), 7.0);
  EXPECT_EQ(percentile({3.0, 1.0, 2.0}, 50.0), 2.0);
  EXPECT_EQ(percentile({3.0, 1.0}, 50.0), 1.0);  // nearest rank never interpolates
  EXPECT_TRUE(std::isnan(percentile({}, 50.0)));
  EXPECT_TRUE(std::isnan(percentile({1.0}, 101.0)));
}

TEST(BusStats, MedianAveragesTheMiddlePair) {
  EXPECT_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_TRUE(std::isnan(median({})));
}

TEST(BusStats, SummaryOfASkewedSample) {
  std::vector<double> v(1000, 10.0);
  for (int i = 0; i < 5; ++i) v[static_cast<std::size_t>(i)] = 1000.0;  // 0.5 % outliers
  const Summary s = summarize(v);
  EXPECT_EQ(s.count, 1000u);
  EXPECT_EQ(s.median, 10.0);
  EXPECT_EQ(s.p99, 10.0);  // fewer than 1 % outliers stay above p99
  EXPECT_EQ(s.max, 1000.0);
  EXPECT_EQ(s.min, 10.0);
}

TEST(BusStats, ResultLineRoundTrips) {
  const ResultLine r{"rtt/raw_udp", {{"median", 21.5}, {"p99", 40.25}, {"lost", 0.0}}};
  const auto back = ResultLine::parse(r.str());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->key, "rtt/raw_udp");
  EXPECT_EQ(back->get("median"), 21.5);
  EXPECT_EQ(back->get("p99"), 40.25);
  EXPECT_EQ(back->get("lost"), 0.0);
  EXPECT_FALSE(back->get("max"));
}

TEST(BusStats, ResultLineRefusesOtherLines) {
  EXPECT_FALSE(ResultLine::parse("arm-plant: 2000 steps (2.000 s sim)"));
  EXPECT_FALSE(ResultLine::parse("RESULT"));
  EXPECT_FALSE(ResultLine::parse("RESULT k median=abc"));
  EXPECT_FALSE(ResultLine::parse("RESULT k median=1.5x"));
  EXPECT_FALSE(ResultLine::parse("RESULT k =3"));
  EXPECT_TRUE(ResultLine::parse("RESULT k"));
}

}  // namespace
}  // namespace arm::bench
