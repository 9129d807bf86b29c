// The controller's reference-decoding thread (controller/node/reference_decoder.hpp): in
// realtime mode an ARM_REFERENCE larger than async_reference_bytes is decoded and checked off
// the control loop, and takes effect at the first state after it is ready. Every test here
// sets async_reference_bytes = 1 so that the small references of a test take that path, and
// holds the thread with the test hook (a gate) to make "while it decodes" a fact, not a race:
// states sent while the gate is shut are answered with the old reference; after it opens, the
// next state uses the new one. No wall-clock timing is asserted; waits are bounded (5 s) only so
// that a broken thread fails instead of hanging.
// Wall clock (label wallclock): the realtime controller and its thread; the gate orders the
// events, so nothing here depends on scheduling but the bounded waits' length.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "controller_node.hpp"
#include "memq_fixture.hpp"

namespace arm::controller {
namespace {

using namespace memq_testing;  // NOLINT(google-build-using-namespace): the fixture's vocabulary

// Shut until open(); the decoding thread waits in pass() (the node's reference_decode_hook).
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool opened = false;
  int passed = 0;  // jobs that went through
  void pass() {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [this] { return opened; });
    ++passed;
  }
  void open() {
    {
      const std::lock_guard<std::mutex> lock(m);
      opened = true;
    }
    cv.notify_all();
  }
};
const std::vector<double> kStart = {0.25, -0.5};  // [rad] the options' set point

struct Rig {
  lcm::LCM lcm{"memq://"};
  model::RobotDescription robot = two_link();
  Gate gate;
  std::unique_ptr<ControllerNode> node;
  std::unique_ptr<Observer> obs;
  std::int64_t seq = 0;

  explicit Rig(ControllerNodeOptions o, std::size_t async_bytes = 1) {
    o.set_point = kStart;
    o.async_reference_bytes = async_bytes;
    o.status_period = 100.0;  // no periodic status from poll()
    o.reference_decode_hook = [this] { gate.pass(); };
    node = std::make_unique<ControllerNode>(lcm, robot, o);
    obs = std::make_unique<Observer>(lcm);
  }
  ~Rig() {
    gate.open();
    node.reset();
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  void drain() {
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  void send_state() {
    const arm_state_t s = two_link_state(seq++);
    lcm.publish(std::string(kPrefix) + "/ARM_STATE", &s);
    drain();
  }
  // A one-knot hold trajectory at q (NaN in q for a refusal), id 7, the given version.
  void send_reference(std::int32_t version, const std::vector<double>& q, int knots = 1,
                      std::int64_t id = 7) {
    reference_trajectory_t m = hold_reference(id, version, q);
    for (int k = 1; k < knots; ++k) {  // more knots at rest at q, 1 s apart
      m.knots.push_back(m.knots[0]);
      m.knots.back().t = k;
    }
    m.num_knots = static_cast<std::int32_t>(m.knots.size());
    lcm.publish(std::string(kPrefix) + "/ARM_REFERENCE", &m);
    drain();
  }
  // Opens the gate and calls poll() until the thread has handed back `n` references (5 s at most).
  bool open_and_collect(std::int64_t n) {
    gate.open();
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (node->counters().references_decoded_aside < n) {
      if (std::chrono::steady_clock::now() > end) return false;
      node->poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    drain();
    return true;
  }
  [[nodiscard]] std::vector<double> last_q_desired() const {
    return obs->reports.empty() ? std::vector<double>{} : obs->reports.back().q_desired;
  }
};

ControllerNodeOptions realtime() {
  ControllerNodeOptions o = controller_opts();
  o.clock = ControllerClock::kRealtime;
  o.state_timeout = 10.0;  // the test's pauses are not a loss of states
  return o;
}

TEST(ReferenceDecodingThread, StatesAreAnsweredWhileItDecodesAndTheNextStateUsesIt) {
  Rig rig(realtime());
  for (int k = 0; k < 5; ++k) rig.send_state();
  ASSERT_EQ(rig.obs->commands.size(), 5u);
  rig.send_reference(0, {0.3, 0.1});
  rig.send_reference(0, {0.3, 0.1});  // a re-send while the first copy waits: skipped
  for (int k = 0; k < 10; ++k) rig.send_state();
  // The gate is shut: every state was answered, armed, with the old set point.
  ASSERT_EQ(rig.obs->commands.size(), 15u);
  for (const auto& c : rig.obs->commands) EXPECT_EQ(c.armed, 1);
  EXPECT_EQ(rig.last_q_desired(), kStart);
  EXPECT_EQ(rig.gate.passed, 0);
  ASSERT_TRUE(rig.open_and_collect(1)) << "the decoding thread never handed the reference back";
  rig.send_state();
  EXPECT_EQ(rig.last_q_desired(), (std::vector<double>{0.3, 0.1}));
  EXPECT_EQ(rig.node->counters().references_decoded_aside, 1) << "the re-send was decoded too";
  EXPECT_EQ(rig.gate.passed, 1);
  EXPECT_EQ(rig.node->counters().inputs_refused, 0);
  EXPECT_TRUE(rig.obs->refusals.empty());
}

TEST(ReferenceDecodingThread, ItsRefusalIsPublishedAndTheOldReferenceStays) {
  Rig rig(realtime());
  rig.send_state();
  rig.send_reference(0, {0.3, std::nan("")});
  ASSERT_TRUE(rig.open_and_collect(1));
  ASSERT_EQ(rig.obs->refusals.size(), 1u);
  const refusal_t& r = rig.obs->refusals.front();
  EXPECT_EQ(r.reason_code, refusal_t::REASON_NOT_FINITE);
  EXPECT_EQ(r.field, "knots[0]");
  EXPECT_EQ(r.offending_sender_id, kTool);
  rig.send_state();
  EXPECT_EQ(rig.last_q_desired(), kStart);
  EXPECT_EQ(rig.node->counters().inputs_refused, 1);
}

// Inline, a reference that arrived before a set point event is replaced by it; decoded aside
// and handed back after the event, it must not come back.
TEST(ReferenceDecodingThread, ASetPointAfterItArrivedSupersedesIt) {
  ControllerNodeOptions o = realtime();
  ScheduledEvent e;
  e.kind = ScheduledEvent::Kind::kSetPoint;
  e.at = 0.005;  // [s] state time: the state of seq 5
  e.set_point = {-0.2, 0.2};
  e.origin = "test";
  o.schedule = {e};
  Rig rig(o);
  rig.send_state();
  rig.send_reference(0, {0.3, 0.1});
  for (int k = 0; k < 6; ++k) rig.send_state();  // seq 1..6: the event applies at seq 5
  EXPECT_EQ(rig.last_q_desired(), (std::vector<double>{-0.2, 0.2}));
  ASSERT_TRUE(rig.open_and_collect(1));
  rig.send_state();
  EXPECT_EQ(rig.last_q_desired(), (std::vector<double>{-0.2, 0.2}))
      << "a reference older than the set point took over";
}

TEST(ReferenceDecodingThread, AFullQueueRefusesTheNextOneWithTheReason) {
  Rig rig(realtime());
  rig.send_state();
  for (std::int32_t v = 0; v < 5; ++v) rig.send_reference(v, {0.1 * v, 0.0});
  // 4 wait (or one is held in the hook); the fifth is refused.
  ASSERT_EQ(rig.obs->refusals.size(), 1u);
  EXPECT_EQ(rig.obs->refusals.front().reason_code, refusal_t::REASON_NOT_ALLOWED);
  EXPECT_NE(rig.obs->refusals.front().reason.find("already waiting to be decoded"),
            std::string::npos)
      << rig.obs->refusals.front().reason;
  EXPECT_EQ(rig.node->counters().references_busy, 1);
  ASSERT_TRUE(rig.open_and_collect(4));
  rig.send_state();
  EXPECT_EQ(rig.last_q_desired(), (std::vector<double>{0.1 * 3, 0.0}))
      << "the newest reference that was taken is in force";
}

// A small reference (decoded in the handler on its own) that arrives while a large one is on
// the thread waits behind it: references take effect in arrival order, the newest last.
TEST(ReferenceDecodingThread, ASmallOneWaitsBehindALargeOneAndTheNewestWins) {
  const std::size_t one_knot = hold_reference(8, 0, {0.0, 0.0}).getEncodedSize();
  Rig rig(realtime(), one_knot);  // one knot: in the handler; 50: on the thread
  rig.send_state();
  rig.send_reference(0, {0.3, 0.1}, 50, 7);
  rig.send_reference(0, {-0.4, 0.6}, 1, 8);
  rig.send_state();
  EXPECT_EQ(rig.last_q_desired(), kStart) << "the small one overtook the large one";
  ASSERT_TRUE(rig.open_and_collect(2));
  rig.send_state();
  EXPECT_EQ(rig.last_q_desired(), (std::vector<double>{-0.4, 0.6}))
      << "the older, larger reference took effect after the newer one";
  EXPECT_EQ(rig.gate.passed, 2);
}

TEST(ReferenceDecodingThread, LockstepDecodesInTheHandler) {
  ControllerNodeOptions o = controller_opts();  // lockstep
  Rig rig(o);
  rig.send_state();
  rig.send_reference(0, {0.3, 0.1});
  rig.send_state();
  EXPECT_EQ(rig.last_q_desired(), (std::vector<double>{0.3, 0.1}))
      << "lockstep must take a reference at the next state, bit for bit";
  EXPECT_EQ(rig.node->counters().references_decoded_aside, 0);
  EXPECT_EQ(rig.gate.passed, 0);
}

}  // namespace
}  // namespace arm::controller
