// SenderSeqMemory (messages/include/arm/messages/sender_seq_memory.hpp): the newest seq per
// sender behind the plant gate's check 8 and the controller's selection replay rule. Exact
// comparisons: seqs are integers.
#include "arm/messages/sender_seq_memory.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

using arm::messages::SenderSeqMemory;

TEST(SenderSeqMemory, OnlyASeqAboveTheNewestFromItsSenderIsNewer) {
  SenderSeqMemory m(4);
  EXPECT_TRUE(m.is_newer(7, 0)) << "an unknown sender's first seq is newer";
  EXPECT_EQ(m.find(7), nullptr);
  m.record(7, 10);
  EXPECT_FALSE(m.is_newer(7, 10)) << "equal: a duplicate";
  EXPECT_FALSE(m.is_newer(7, 9)) << "older: reordered or replayed";
  EXPECT_TRUE(m.is_newer(7, 11));
  EXPECT_TRUE(m.is_newer(8, 0)) << "another sender has its own seq";
  ASSERT_NE(m.find(7), nullptr);
  EXPECT_EQ(m.find(7)->seq, 10);
}

TEST(SenderSeqMemory, RecordReplacesTheNewestAndKeepsTheExtraValueWithIt) {
  SenderSeqMemory m(4);
  m.record(3, 5, 41);
  m.record(3, 6, 42);
  ASSERT_NE(m.find(3), nullptr);
  EXPECT_EQ(m.find(3)->seq, 6);
  EXPECT_EQ(m.find(3)->extra, 42);
  EXPECT_EQ(m.size(), 1U) << "one sender, one entry";
}

TEST(SenderSeqMemory, TheLeastRecentlyRecordedSenderIsForgottenFirst) {
  SenderSeqMemory m(3);
  m.record(1, 100);
  m.record(2, 200);
  m.record(3, 300);
  m.record(1, 101);  // 1 is now the most recently used: 2 is the least
  (void)m.find(2);   // looking is no use
  m.record(4, 400);  // full: forgets 2
  EXPECT_EQ(m.size(), 3U);
  EXPECT_EQ(m.find(2), nullptr);
  EXPECT_TRUE(m.is_newer(2, 0)) << "a forgotten sender's next message is judged as its first";
  EXPECT_FALSE(m.is_newer(1, 101));
  EXPECT_FALSE(m.is_newer(3, 300));
  EXPECT_FALSE(m.is_newer(4, 400));
  m.record(5, 500);  // forgets 3, now the least recently recorded
  EXPECT_EQ(m.find(3), nullptr);
  EXPECT_NE(m.find(1), nullptr);
  EXPECT_NE(m.find(4), nullptr);
}

// 1000 senders through a memory of 64: it never holds more than 64, the 64 most recent are the
// ones remembered with their own seqs, and every older one is forgotten.
TEST(SenderSeqMemory, ManySendersKeepTheMostRecentCapacityOfThem) {
  constexpr std::int64_t kSenders = 1000;
  SenderSeqMemory m(64);
  for (std::int64_t s = 1; s <= kSenders; ++s) {
    m.record(s, 10 * s);
    ASSERT_LE(m.size(), 64U);
  }
  EXPECT_EQ(m.size(), 64U);
  for (std::int64_t s = 1; s <= kSenders; ++s) {
    if (s > kSenders - 64) {
      ASSERT_NE(m.find(s), nullptr) << "sender " << s;
      EXPECT_EQ(m.find(s)->seq, 10 * s);
      EXPECT_FALSE(m.is_newer(s, 10 * s));
    } else {
      EXPECT_EQ(m.find(s), nullptr) << "sender " << s;
    }
  }
}

TEST(SenderSeqMemory, ACapacityOfZeroRemembersOneSender) {
  SenderSeqMemory m(0);
  EXPECT_EQ(m.capacity(), 1U);
  m.record(1, 5);
  EXPECT_FALSE(m.is_newer(1, 5));
  m.record(2, 5);
  EXPECT_EQ(m.find(1), nullptr);
  EXPECT_FALSE(m.is_newer(2, 5));
}

}  // namespace
