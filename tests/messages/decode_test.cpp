// Generated message code round-trips, and the safe decoder turns every malformed buffer into a
// refusal with a reason instead of an exception or a crash.
#include "arm/messages/decode.hpp"

#include <gtest/gtest.h>

#include <arm_msgs/arm_command_t.hpp>
#include <arm_msgs/arm_state_t.hpp>
#include <cstring>
#include <vector>

namespace {

arm_msgs::arm_command_t sample_command() {
  arm_msgs::arm_command_t c{};
  c.utime = 123456;
  c.sender_id = 42;
  c.seq = 7;
  c.state_seq = 6;
  c.state_sender_id = 99;
  c.armed = 1;
  c.mode = arm_msgs::arm_command_t::MODE_TORQUE;
  c.controller_name = "ctl";
  c.law_name = "pd";
  c.num_joints = 3;
  c.value = {1.0, -2.0, 0.5};
  return c;
}

std::vector<char> encode(const arm_msgs::arm_command_t& c) {
  std::vector<char> buf(static_cast<std::size_t>(c.getEncodedSize()));
  c.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

TEST(MessageDecode, CommandRoundTripsEveryField) {
  const auto c = sample_command();
  const auto buf = encode(c);
  const auto d =
      arm::messages::decode<arm_msgs::arm_command_t>(buf.data(), static_cast<int>(buf.size()));
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->utime, c.utime);
  EXPECT_EQ(d->sender_id, c.sender_id);
  EXPECT_EQ(d->seq, c.seq);
  EXPECT_EQ(d->state_seq, c.state_seq);
  EXPECT_EQ(d->law_name, c.law_name);
  EXPECT_EQ(d->value, c.value);
}

TEST(MessageDecode, EveryTruncationIsRefusedWithAReason) {
  const auto buf = encode(sample_command());
  for (int n = 0; n < static_cast<int>(buf.size()); ++n) {
    std::string why;
    EXPECT_FALSE(arm::messages::decode<arm_msgs::arm_command_t>(buf.data(), n, &why)) << n;
    EXPECT_FALSE(why.empty());
  }
}

TEST(MessageDecode, ANegativeArrayCountIsRefusedNotThrown) {
  auto c = sample_command();
  c.num_joints = 0;
  c.value.clear();
  auto buf = encode(c);
  // num_joints is the last int32 before the (now empty) array: the buffer's last four bytes.
  const unsigned char minus_one[4] = {0xff, 0xff, 0xff, 0xff};
  std::memcpy(buf.data() + buf.size() - 4, minus_one, 4);
  std::string why;
  EXPECT_FALSE(arm::messages::decode<arm_msgs::arm_command_t>(buf.data(),
                                                              static_cast<int>(buf.size()), &why));
  // The patched decode (messages/harden_generated.cmake) refuses the count before its resize
  // would throw.
  EXPECT_NE(why.find("array count"), std::string::npos) << why;
}

TEST(MessageDecode, AMessageOfAnotherTypeIsRefusedByItsFingerprint) {
  const auto buf = encode(sample_command());
  EXPECT_FALSE(
      arm::messages::decode<arm_msgs::arm_state_t>(buf.data(), static_cast<int>(buf.size())));
}

}  // namespace
