// SelectionSchedule: (time, arrival) order, each entry due by its own clock (a scenario event by
// sim time, a request by state time), and the count of bus requests the node bounds.
#include "selection_schedule.hpp"

#include <gtest/gtest.h>

#include <string>

namespace arm::controller {
namespace {

TimedRequest request(std::int64_t at, const std::string& origin, bool sim_clock = false,
                     bool from_bus = false) {
  TimedRequest t;
  t.apply_utime = at;
  t.sim_clock = sim_clock;
  t.from_bus = from_bus;
  t.origin = origin;
  return t;
}

TEST(SelectionSchedule, EqualTimesKeepTheirArrivalOrder) {
  SelectionSchedule s;
  s.add(request(200, "b"));
  s.add(request(100, "a1"));
  s.add(request(200, "c"));
  s.add(request(100, "a2"));
  std::string order;
  while (auto t = s.take_due(1000, 1000)) order += t->origin + " ";
  EXPECT_EQ(order, "a1 a2 b c ");
  EXPECT_EQ(s.size(), 0);
}

TEST(SelectionSchedule, NothingIsHandedOutBeforeItsTime) {
  SelectionSchedule s;
  s.add(request(500, "later"));
  EXPECT_FALSE(s.take_due(499, 499));
  EXPECT_EQ(s.size(), 1);
  const auto t = s.take_due(500, 500);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->origin, "later");
}

// Realtime: utime is wall time (huge), sim_utime the plant's time since its start. A scenario
// event at sim time 5 ms is not due at the first state though its utime is far past 5 ms; a
// request for a wall time is due by utime.
TEST(SelectionSchedule, ScenarioEventsAreDueBySimTimeRequestsByStateTime) {
  constexpr std::int64_t kWall = 1'798'135'700'000'000;  // [us]
  SelectionSchedule s;
  s.add(request(5'000, "event", /*sim_clock=*/true));
  s.add(request(kWall + 2'000, "request", false, /*from_bus=*/true));
  EXPECT_EQ(s.from_bus(), 1);
  EXPECT_FALSE(s.take_due(kWall, 0));
  const auto first = s.take_due(kWall + 2'000, 2'000);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->origin, "request");
  EXPECT_EQ(s.from_bus(), 0);
  EXPECT_FALSE(s.take_due(kWall + 4'000, 4'000));
  const auto second = s.take_due(kWall + 5'000, 5'000);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->origin, "event");
}

}  // namespace
}  // namespace arm::controller
