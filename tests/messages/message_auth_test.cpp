// The bus's message authentication (messages/include/arm/messages/message_auth.hpp): the tag is
// HMAC-SHA256 as documented (checked against Python's hmac module), signing and verifying round
// trip, and every kind of tampering is caught. Exact comparisons: a MAC has no tolerance.
#include "arm/messages/message_auth.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <variant>

#include "arm/messages/decode.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/controller_select_t.hpp"

namespace {

using arm::messages::AuthKey;
using arm::messages::AuthResult;

AuthKey counting_key() {
  AuthKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(i);
  return k;
}

arm_msgs::arm_command_t command() {
  arm_msgs::arm_command_t c;
  c.utime = 1000;
  c.sender_id = 42;
  c.seq = 7;
  c.state_seq = 6;
  c.state_sender_id = 99;
  c.armed = true;
  c.mode = arm_msgs::arm_command_t::MODE_TORQUE;
  c.controller_name = "ctl";
  c.law_name = "pd";
  c.num_joints = 2;
  c.value = {0.5, -1.25};
  c.mac_length = 0;
  return c;
}

// Not inlined: GCC 12 at -O3 otherwise sees through lcm-gen's decode into this test's known
// buffer and warns (wrongly) that the fingerprint it reads may be uninitialised.
[[gnu::noinline]] std::optional<arm_msgs::arm_command_t> decode_command(
    const std::vector<std::uint8_t>& wire) {
  return arm::messages::decode<arm_msgs::arm_command_t>(wire.data(), static_cast<int>(wire.size()));
}

std::string write_key_file(const std::string& text, mode_t mode) {
  const std::string path =
      "/tmp/arm_auth_key_" + std::to_string(::getpid()) + "_" + std::to_string(mode);
  std::ofstream(path) << text;
  ::chmod(path.c_str(), mode);
  return path;
}

TEST(MessageAuth, TagIsHmacSha256OverDomainChannelAndBytesAsPythonsHmacComputesIt) {
  // Expected value: python3 hmac.new(bytes(range(32)),
  //   b'arm-sim mac v1\x00panda/ARM_COMMAND\x00\x01\x02\x03', hashlib.sha256).hexdigest()
  const std::uint8_t data[] = {1, 2, 3};
  const auto tag = arm::messages::message_mac(counting_key(), "panda/ARM_COMMAND", data, 3);
  std::string hex;
  for (const std::uint8_t b : tag) {
    char two[3];
    std::snprintf(two, sizeof two, "%02x", b);
    hex += two;
  }
  EXPECT_EQ(hex, "330c58cc5fd57706138a403d18f107756b731dd48b03a73fc78c50d4a774e14b");
}

TEST(MessageAuth, SignedCommandVerifiesAndSurvivesEncodeDecode) {
  auto c = command();
  arm::messages::sign(c, counting_key(), "panda/ARM_COMMAND");
  ASSERT_EQ(c.mac_length, 32);
  std::vector<std::uint8_t> wire(static_cast<std::size_t>(c.getEncodedSize()));
  c.encode(wire.data(), 0, static_cast<int>(wire.size()));
  const auto back = decode_command(wire);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(arm::messages::verify(*back, counting_key(), "panda/ARM_COMMAND"), AuthResult::kOk);
}

TEST(MessageAuth, UnsignedAlteredReplayedElsewhereOrOtherKeyIsRefused) {
  const auto key = counting_key();
  auto c = command();
  EXPECT_EQ(arm::messages::verify(c, key, "panda/ARM_COMMAND"), AuthResult::kUnsigned);
  arm::messages::sign(c, key, "panda/ARM_COMMAND");

  auto altered = c;
  altered.value[1] = -1.0;  // a changed torque
  EXPECT_EQ(arm::messages::verify(altered, key, "panda/ARM_COMMAND"), AuthResult::kMismatch);
  auto new_seq = c;
  new_seq.seq = 8;  // a replay renumbered to pass the sequence rule
  EXPECT_EQ(arm::messages::verify(new_seq, key, "panda/ARM_COMMAND"), AuthResult::kMismatch);
  auto new_sender = c;
  new_sender.sender_id = 43;
  EXPECT_EQ(arm::messages::verify(new_sender, key, "panda/ARM_COMMAND"), AuthResult::kMismatch);
  EXPECT_EQ(arm::messages::verify(c, key, "puma/ARM_COMMAND"), AuthResult::kMismatch);
  auto other = key;
  other.bytes[31] ^= 1;
  EXPECT_EQ(arm::messages::verify(c, other, "panda/ARM_COMMAND"), AuthResult::kMismatch);
  auto flipped = c;
  flipped.mac[0] ^= 0x80;
  EXPECT_EQ(arm::messages::verify(flipped, key, "panda/ARM_COMMAND"), AuthResult::kMismatch);
  auto short_tag = c;
  short_tag.mac.pop_back();
  short_tag.mac_length = 31;
  EXPECT_EQ(arm::messages::verify(short_tag, key, "panda/ARM_COMMAND"), AuthResult::kWrongLength);
}

TEST(MessageAuth, SelectionIsSignedOverItsParameters) {
  arm_msgs::controller_select_t s;
  s.utime = 0;
  s.sender_id = 5;
  s.seq = 0;
  s.request_id = 1;
  s.action = arm_msgs::controller_select_t::ACTION_SELECT;
  s.law_name = "pd_gravity";
  s.num_params = 1;
  s.param_names = {"kp"};
  s.param_values = {100.0};
  s.apply_at_utime = 0;
  s.extra_config = "";
  s.mac_length = 0;
  const auto key = counting_key();
  arm::messages::sign(s, key, "panda/CONTROLLER_SELECT");
  EXPECT_EQ(arm::messages::verify(s, key, "panda/CONTROLLER_SELECT"), AuthResult::kOk);
  s.param_values[0] = 1e6;  // a rogue gain
  EXPECT_EQ(arm::messages::verify(s, key, "panda/CONTROLLER_SELECT"), AuthResult::kMismatch);
}

TEST(MessageAuthKeyFile, ReadsSixtyFourHexDigitsWithOptionalNewline) {
  const std::string hex = "000102030405060708090a0b0c0d0e0f101112131415161718191A1B1C1D1E1F";
  const std::string path = write_key_file(hex + "\n", 0600);
  const auto key = arm::messages::load_auth_key(path);
  ::unlink(path.c_str());
  ASSERT_TRUE(std::holds_alternative<AuthKey>(key)) << std::get<std::string>(key);
  EXPECT_EQ(std::get<AuthKey>(key).bytes, counting_key().bytes);
}

TEST(MessageAuthKeyFile, RefusesMissingWorldReadableShortAndNonHexFilesNamingTheFile) {
  const auto error = [](const std::string& path) {
    const auto r = arm::messages::load_auth_key(path);
    ::unlink(path.c_str());
    return std::holds_alternative<std::string>(r) ? std::get<std::string>(r) : std::string();
  };
  EXPECT_NE(error("/nonexistent/key").find("/nonexistent/key"), std::string::npos);
  const std::string hex(64, 'a');
  EXPECT_NE(error(write_key_file(hex, 0644)).find("chmod 600"), std::string::npos);
  EXPECT_NE(error(write_key_file("abcd", 0600)).find("64 hex digits"), std::string::npos);
  EXPECT_NE(error(write_key_file(std::string(63, 'a') + "g", 0600)).find("character 64"),
            std::string::npos);
}

}  // namespace
