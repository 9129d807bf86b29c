// BusLog (tools/arm_logger), in one process over memq://: the log holds every message of a burst
// in order and byte for byte, the channel regex filters, and an existing file is never truncated
// without overwrite. (memq:// queues without a limit, so the queue capacity's effect is shown on
// udpm:// by arm_logger_netns_test.)
#include "bus_log.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "log_reader.hpp"

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "_" + std::to_string(::getpid()) + ".lcm"))
      .string();
}

std::vector<std::uint8_t> payload(int i) {
  std::vector<std::uint8_t> p(64);
  for (std::size_t k = 0; k < p.size(); ++k)
    p[k] = static_cast<std::uint8_t>(i + static_cast<int>(k));
  return p;
}

// Publishes n messages before anything is dispatched (memq:// queues them in the publisher's
// process), then dispatches all of them.
void burst(lcm::LCM& lcm, const std::string& channel, int n) {
  for (int i = 0; i < n; ++i) {
    const auto p = payload(i);
    lcm.publish(channel, p.data(), static_cast<unsigned>(p.size()));
  }
  while (lcm.handleTimeout(0) > 0) {
  }
}

struct Event {
  std::string channel;
  std::vector<std::uint8_t> data;
  std::int64_t eventnum;
};

std::vector<Event> read_log(const std::string& path) {
  std::vector<Event> out;
  arm::armlog::LogReader f(path, /*skip_damaged=*/false);  // armlog's checked reader
  arm::armlog::Event ev;
  while (f.next(ev)) out.push_back({ev.channel, ev.data, ev.number});
  for (const auto& d : f.damage()) ADD_FAILURE() << arm::armlog::describe(path, d);
  return out;
}

// Exact counts and bytes: memq:// loses nothing.
TEST(BusLog, WritesEveryMessageOfABurstInOrderByteForByte) {
  const std::string path = temp_path("bus_log_burst");
  std::filesystem::remove(path);
  constexpr int kBurst = 5000;
  {
    lcm::LCM lcm("memq://");
    ASSERT_TRUE(lcm.good());
    arm::logger::BusLog log(lcm, path);
    burst(lcm, "PROBE", kBurst);
    EXPECT_EQ(log.events(), kBurst);
    EXPECT_EQ(log.bytes(), kBurst * 64LL);
    EXPECT_EQ(log.failures(), 0);
  }
  const auto events = read_log(path);
  ASSERT_EQ(events.size(), static_cast<std::size_t>(kBurst));
  for (int i = 0; i < kBurst; ++i) {
    ASSERT_EQ(events[static_cast<std::size_t>(i)].eventnum, i);
    ASSERT_EQ(events[static_cast<std::size_t>(i)].channel, "PROBE");
    ASSERT_EQ(events[static_cast<std::size_t>(i)].data, payload(i)) << "event " << i;
  }
  std::filesystem::remove(path);
}

TEST(BusLog, RecordsOnlyTheChannelsItsRegexMatchesWhole) {
  const std::string path = temp_path("bus_log_regex");
  std::filesystem::remove(path);
  {
    lcm::LCM lcm("memq://");
    arm::logger::BusLogOptions opt;
    opt.channel = "arm/.*";
    arm::logger::BusLog log(lcm, path, opt);
    burst(lcm, "arm/ARM_STATE", 3);
    burst(lcm, "other/ARM_STATE", 4);
    burst(lcm, "xarm/ARM_STATE", 5);  // the regex must match the whole name
    EXPECT_EQ(log.events(), 3);
  }
  const auto events = read_log(path);
  ASSERT_EQ(events.size(), 3U);
  for (const auto& e : events) EXPECT_EQ(e.channel, "arm/ARM_STATE");
  std::filesystem::remove(path);
}

TEST(BusLog, RefusesAnExistingFileWithoutOverwriteAndLeavesItIntact) {
  const std::string path = temp_path("bus_log_exists");
  { std::ofstream(path) << "recorded before"; }
  lcm::LCM lcm("memq://");
  try {
    arm::logger::BusLog log(lcm, path);
    FAIL() << "an existing file was opened for writing";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-f"), std::string::npos) << e.what();
  }
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "recorded before");
  arm::logger::BusLogOptions opt;
  opt.overwrite = true;
  {
    arm::logger::BusLog log(lcm, path, opt);
    burst(lcm, "X", 2);
  }
  EXPECT_EQ(read_log(path).size(), 2U);
  std::filesystem::remove(path);
}

TEST(BusLog, RefusesANonPositiveQueueCapacityNamingIt) {
  lcm::LCM lcm("memq://");
  arm::logger::BusLogOptions opt;
  opt.queue_capacity = 0;
  try {
    arm::logger::BusLog log(lcm, temp_path("bus_log_capacity"), opt);
    FAIL() << "capacity 0 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("queue capacity 0"), std::string::npos) << e.what();
  }
}

}  // namespace
