// Writes one LCM message into a hand-written test log (lcm::LogFile), as event k at log time
// 1000 + k us: the tests that build logs event by event share it.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

namespace arm::test {

template <typename Message>
void write_log_event(lcm::LogFile& log, int k, const std::string& channel, Message& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  ASSERT_EQ(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  lcm::LogEvent ev{};
  ev.eventnum = k;
  ev.timestamp = 1000 + k;
  ev.channel = channel;
  ev.datalen = static_cast<std::int32_t>(bytes.size());
  ev.data = bytes.data();
  ASSERT_EQ(log.writeEvent(&ev), 0);
}

}  // namespace arm::test
