// armlog on logs recorded in-process (tests/armlog/log_maker.cpp): the plant and controller nodes
// in lockstep over memq://, every message written with lcm::LogFile from a ".*" subscriber.
// The subcommands run in-process (tools/armlog/commands.hpp); armlog_cli_test.sh runs the binary.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "arm/messages/decode.hpp"
#include "arm_msgs/arm_command_t.hpp"
#include "arm_msgs/arm_state_t.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "arm_msgs/planner_request_t.hpp"
#include "arm_msgs/task_objective_t.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "log_maker.hpp"

namespace arm::armlog {
namespace {

namespace fs = std::filesystem;
using arm_msgs::arm_state_t;

constexpr double kDuration = 2.0;  // [s] sim time of the recorded run

struct Fixture {
  std::string dir;
  test::RecordedRun run;
  std::vector<std::uint8_t> bytes;  // the whole log
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.dir = (fs::temp_directory_path() / ("armlog_test_" + std::to_string(getpid()))).string();
    x.run = test::record_run(x.dir, kDuration);
    std::ifstream in(x.run.log, std::ios::binary);
    x.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return x;
  }();
  return f;
}

std::string write_file(const std::string& name, const std::vector<std::uint8_t>& b) {
  std::string path = fixture().dir + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return path;
}

struct Ran {
  int rc = 0;
  std::string out, err;
};

Ran info(const std::string& log, bool json, bool skip = false) {
  InfoOptions o;
  o.log = log;
  o.json = json;
  o.skip_damaged = skip;
  std::ostringstream out, err;
  Ran r;
  r.rc = run_info(o, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

const nlohmann::json& channel(const nlohmann::json& j, const std::string& name) {
  for (const auto& c : j["channels"]) {
    if (c["channel"] == name) return c;
  }
  ADD_FAILURE() << "no channel " << name;
  static const nlohmann::json none = nlohmann::json::object();
  return none;
}

const nlohmann::json& sender(const nlohmann::json& ch, std::int64_t id) {
  for (const auto& s : ch["senders"]) {
    if (s["sender_id"] == id) return s;
  }
  ADD_FAILURE() << "no sender " << id << " on " << ch.value("channel", "?");
  static const nlohmann::json none = nlohmann::json::object();
  return none;
}

std::string ch(const char* suffix) { return std::string(test::kPrefix) + "/" + suffix; }

// ---- info --------------------------------------------------------------------------------

// Exact counts: memq:// loses nothing and the recorder sees every message, so each count must
// equal what its sender counted, to the message.
TEST(ArmlogInfo, CountsEqualWhatTheSendersCounted) {
  const auto& f = fixture();
  const Ran r = info(f.run.log, true);
  ASSERT_EQ(r.rc, kExitOk) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["events"], f.run.event_offsets.size() - 1);
  EXPECT_EQ(j["bytes"], f.run.event_offsets.back());
  EXPECT_TRUE(j["damage"].empty());

  const auto& plant = f.run.plant;
  const auto& ctl = f.run.controller;
  const auto& st = sender(channel(j, ch("ARM_STATE")), test::kPlantSession);
  EXPECT_EQ(st["new"], plant.states_published);
  EXPECT_EQ(st["resent"], plant.state_resends);
  EXPECT_EQ(st["messages"], plant.states_published + plant.state_resends);
  EXPECT_EQ(st["lost"], 0);
  EXPECT_EQ(st["first_seq"], 0);
  EXPECT_EQ(st["last_seq"], plant.states_published - 1);

  const auto& cmd = channel(j, ch("ARM_COMMAND"));
  EXPECT_EQ(sender(cmd, test::kControllerSession)["messages"], ctl.commands_sent);
  EXPECT_EQ(sender(cmd, test::kControllerSession)["resent"], ctl.command_resends);
  EXPECT_EQ(sender(cmd, test::kTool)["messages"], f.run.tool_messages_command);
  EXPECT_EQ(sender(channel(j, ch("LYAPUNOV")), test::kControllerSession)["messages"],
            ctl.lyapunov_sent);
  EXPECT_EQ(sender(channel(j, ch("CONTROLLER_STATUS")), test::kControllerSession)["messages"],
            ctl.statuses_sent);
  // Refusals: the controller's (the malformed select) and the plant's (the 3-value command and
  // the answer to the state made obsolete by the reset).
  const auto& ref = channel(j, ch("REFUSAL"));
  EXPECT_EQ(sender(ref, test::kControllerSession)["messages"], ctl.inputs_refused);
  EXPECT_EQ(sender(ref, test::kPlantSession)["messages"],
            plant.commands_refused + plant.sim_controls_refused);
  EXPECT_EQ(plant.commands_refused, 2);
  EXPECT_EQ(ctl.inputs_refused, 1);
  EXPECT_EQ(sender(channel(j, ch("SIM_CONTROL")), test::kTool)["messages"],
            f.run.tool_messages_sim);
  EXPECT_EQ(plant.sim_controls_applied, f.run.tool_messages_sim);
  // The 7-byte select is a malformed message, not log damage: counted apart from the seqs.
  const auto& sel = channel(j, ch("CONTROLLER_SELECT"));
  EXPECT_EQ(sel["messages"], f.run.tool_messages_select);
  EXPECT_EQ(sel["malformed_messages"], 1);
  EXPECT_EQ(sender(sel, test::kTool)["messages"], f.run.tool_messages_select - 1);
  // Every channel's seqs are complete.
  for (const auto& c : j["channels"]) {
    for (const auto& s : c["senders"]) EXPECT_EQ(s["lost"], 0) << c["channel"];
  }
}

// The second log lacks every 100th new state: info must count exactly those as lost.
TEST(ArmlogInfo, CountsTheStatesTheLoggerMissed) {
  const auto& f = fixture();
  ASSERT_GT(f.run.dropped, 10);
  const Ran r = info(f.run.dropped_log, true);
  ASSERT_EQ(r.rc, kExitOk) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& st = sender(channel(j, ch("ARM_STATE")), test::kPlantSession);
  EXPECT_EQ(st["lost"], f.run.dropped);
  EXPECT_EQ(st["new"], f.run.plant.states_published - f.run.dropped);
}

// Seq accounting on a hand-made log: re-sends, gaps, reordering, two senders.
TEST(ArmlogInfo, SeqAccountingOfResendsGapsAndReordering) {
  const std::string path = fixture().dir + "/seqs.lcm";
  {
    lcm::LogFile log(path, "w");
    auto put = [&](std::int64_t sender_id, std::int64_t seq) {
      arm_state_t s{};
      s.utime = 1000 * seq;
      s.sender_id = sender_id;
      s.seq = seq;
      s.num_joints = 0;
      std::vector<std::uint8_t> b(static_cast<std::size_t>(s.getEncodedSize()));
      s.encode(b.data(), 0, static_cast<int>(b.size()));
      lcm::LogEvent e{};
      e.timestamp = 1000 * seq;
      e.channel = "x/ARM_STATE";
      e.datalen = static_cast<std::int32_t>(b.size());
      e.data = b.data();
      log.writeEvent(&e);
    };
    for (std::int64_t s : {0, 1, 1, 2, 5, 3, 3, 7}) put(7, s);
    for (std::int64_t s : {10, 11}) put(8, s);  // a log that starts mid-session
  }
  const Ran r = info(path, true);
  ASSERT_EQ(r.rc, kExitOk) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& c = channel(j, "x/ARM_STATE");
  const auto& a = sender(c, 7);
  EXPECT_EQ(a["messages"], 8);
  EXPECT_EQ(a["new"], 6);           // 0 1 2 5 3 7
  EXPECT_EQ(a["resent"], 2);        // the second 1 and the second 3
  EXPECT_EQ(a["lost"], 2);          // 4 and 6
  EXPECT_EQ(a["out_of_order"], 1);  // 3 after 5
  const auto& b = sender(c, 8);
  EXPECT_EQ(b["lost"], 0);  // seqs before the log began are not losses
  EXPECT_EQ(b["first_seq"], 10);
}

// ---- damaged logs ------------------------------------------------------------------------

std::size_t complete_events_before(const std::vector<std::uint64_t>& offsets, std::uint64_t cut) {
  std::size_t k = 0;
  while (k + 1 < offsets.size() && offsets[k + 1] <= cut) ++k;
  return k;
}

// 100 cuts at reproducible random offsets: each is read to the last complete event; the report
// names the byte offset and number of the cut event and the exit status is 3, or 0 with
// --skip-damaged and the count of complete events. A cut on an event boundary is a shorter,
// undamaged log.
TEST(ArmlogDamage, LogCutAt100RandomOffsets) {
  const auto& f = fixture();
  const auto& offsets = f.run.event_offsets;
  std::mt19937_64 rng(20261213);
  std::uniform_int_distribution<std::uint64_t> pick(0, f.bytes.size() - 1);
  int boundaries = 0;
  for (int trial = 0; trial < 100; ++trial) {
    std::uint64_t cut = pick(rng);
    if (trial == 0) cut = offsets[10];       // exactly at a boundary
    if (trial == 1) cut = offsets[10] + 2;   // inside a magic
    if (trial == 2) cut = offsets[10] + 27;  // inside a header
    const std::vector<std::uint8_t> part(f.bytes.begin(),
                                         f.bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    const std::string path = write_file("cut.lcm", part);
    const std::size_t k = complete_events_before(offsets, cut);
    const bool boundary = offsets[k] == cut;
    boundaries += boundary ? 1 : 0;
    SCOPED_TRACE(testing::Message() << "cut at byte " << cut << ", " << k << " complete events");

    const Ran text = info(path, false);
    const Ran skip = info(path, true, true);
    const auto j = nlohmann::json::parse(skip.out);
    EXPECT_EQ(j["events"], k);
    EXPECT_EQ(skip.rc, kExitOk) << skip.err;
    if (boundary) {
      EXPECT_EQ(text.rc, kExitOk) << text.err;
      EXPECT_TRUE(j["damage"].empty());
      continue;
    }
    EXPECT_EQ(text.rc, kExitDamaged);
    const std::string expected =
        "at byte offset " + std::to_string(offsets[k]) + " (event #" + std::to_string(k) + ",";
    EXPECT_NE(text.err.find(expected), std::string::npos) << text.err;
    EXPECT_NE(text.err.find("truncated"), std::string::npos) << text.err;
    ASSERT_EQ(j["damage"].size(), 1u);
    EXPECT_EQ(j["damage"][0]["offset"], offsets[k]);
    EXPECT_EQ(j["damage"][0]["event_index"], k);
  }
  EXPECT_GE(boundaries, 1);
}

// The other subcommands read damaged logs the same way (one reader): stop with status 3, or
// read on with --skip-damaged.
TEST(ArmlogDamage, EverySubcommandStopsAtTheCut) {
  const auto& f = fixture();
  const std::uint64_t cut = f.run.event_offsets[3000] + 40;
  const std::vector<std::uint8_t> part(f.bytes.begin(),
                                       f.bytes.begin() + static_cast<std::ptrdiff_t>(cut));
  const std::string path = write_file("cut_all.lcm", part);
  const std::string where = "at byte offset " + std::to_string(f.run.event_offsets[3000]);
  for (bool skip : {false, true}) {
    std::ostringstream out, err;
    ResimOptions rs;
    rs.log = path;
    rs.robot = "planar_2link";
    rs.scenario = f.run.scenario;
    rs.skip_damaged = skip;
    EXPECT_EQ(run_resim(rs, out, err), skip ? kExitOk : kExitDamaged) << err.str();
    EXPECT_NE(err.str().find(where), std::string::npos) << err.str();
    EXPECT_NE(out.str().find("reproduced bit for bit"), std::string::npos) << out.str();

    CsvOptions cs;
    cs.log = path;
    cs.channel = ch("LYAPUNOV");
    cs.fields = {"v"};
    cs.skip_damaged = skip;
    std::ostringstream out2, err2;
    EXPECT_EQ(run_csv(cs, out2, err2), skip ? kExitOk : kExitDamaged);
    EXPECT_NE(err2.str().find(where), std::string::npos) << err2.str();
  }
}

// Corrupted header bytes (reproducible random draws: event, field, byte, XOR value): the damage is
// reported at the corrupted event, and --skip-damaged resynchronises at the next event, losing only
// that one. A corrupted timestamp or a printable change of a channel byte cannot be detected (no
// checksum in the format), so those bytes are not corrupted here.
TEST(ArmlogDamage, CorruptedHeaderBytesAreFoundAtTheirEvent) {
  const auto& f = fixture();
  const auto& offsets = f.run.event_offsets;
  const std::size_t n = offsets.size() - 1;
  std::mt19937_64 rng(7);
  // header bytes: magic 0..3, event number 4..11, channel length 20..23, data length 24..27
  const std::vector<int> bytes = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,
                                  10, 11, 20, 21, 22, 23, 24, 25, 26, 27};
  std::uniform_int_distribution<std::size_t> pick_event(0, n - 1);
  std::uniform_int_distribution<std::size_t> pick_byte(0, bytes.size() - 1);
  std::uniform_int_distribution<int> pick_xor(1, 255);
  for (int trial = 0; trial < 40; ++trial) {
    std::size_t k = pick_event(rng);
    if (trial == 0) k = 0;
    if (trial == 1) k = n - 1;
    const int b = bytes[pick_byte(rng)];
    const int x = pick_xor(rng);
    std::vector<std::uint8_t> bad = f.bytes;
    bad[offsets[k] + static_cast<std::uint64_t>(b)] ^= static_cast<std::uint8_t>(x);
    const std::string path = write_file("corrupt.lcm", bad);
    SCOPED_TRACE(testing::Message() << "event " << k << ", header byte " << b << " ^ " << x);
    const Ran text = info(path, false);
    EXPECT_EQ(text.rc, kExitDamaged);
    EXPECT_NE(text.err.find("at byte offset " + std::to_string(offsets[k]) + " (event #" +
                            std::to_string(k) + ","),
              std::string::npos)
        << text.err;
    const Ran skip = info(path, true, true);
    EXPECT_EQ(skip.rc, kExitOk);
    const auto j = nlohmann::json::parse(skip.out);
    EXPECT_EQ(j["events"], n - 1) << skip.err;
    ASSERT_EQ(j["damage"].size(), 1u) << skip.err;
    EXPECT_EQ(j["damage"][0]["offset"], offsets[k]);
    EXPECT_EQ(j["damage"][0]["resume_offset"], k + 1 < n ? offsets[k + 1] : offsets[n]);
  }
}

std::size_t event_of(const std::string& channel_name, std::int64_t seq) {
  const auto& f = fixture();
  for (std::size_t k = 0; k + 1 < f.run.event_offsets.size(); ++k) {
    if (f.run.event_channels[k] != channel_name) continue;
    const std::uint64_t data = f.run.event_offsets[k] + 28 + channel_name.size();
    const auto s = messages::decode<arm_state_t>(
        f.bytes.data() + data, static_cast<int>(f.run.event_offsets[k + 1] - data));
    if (s && s->seq == seq) return k;
  }
  ADD_FAILURE() << "no state seq " << seq;
  return 0;
}

// A corrupted fingerprint is a malformed message, not log damage: info reports it with its
// event and offset and reads on; resim stops there (it cannot compare that state).
TEST(ArmlogDamage, CorruptedPayloadFingerprintIsAMalformedMessage) {
  const auto& f = fixture();
  const std::size_t k = event_of(ch("ARM_STATE"), 500);
  std::vector<std::uint8_t> bad = f.bytes;
  bad[f.run.event_offsets[k] + 28 + ch("ARM_STATE").size() + 3] ^= 0x10;
  const std::string path = write_file("fingerprint.lcm", bad);
  const Ran r = info(path, true);
  EXPECT_EQ(r.rc, kExitOk) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& st = channel(j, ch("ARM_STATE"));
  EXPECT_EQ(st["malformed_messages"], 1);
  EXPECT_EQ(st["first_malformed"]["event_index"], k);
  EXPECT_EQ(st["first_malformed"]["offset"], f.run.event_offsets[k]);
  EXPECT_EQ(sender(st, test::kPlantSession)["lost"], 1);

  ResimOptions rs;
  rs.log = path;
  rs.robot = "planar_2link";
  rs.scenario = f.run.scenario;
  std::ostringstream out, err;
  EXPECT_EQ(run_resim(rs, out, err), kExitMismatch);
  EXPECT_NE(out.str().find("event #" + std::to_string(k)), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("malformed"), std::string::npos) << out.str();
}

// A log of one message per event on channels x/<suffix>, numbered from 0 as lcm-logger writes.
std::string write_messages(
    const std::string& name,
    const std::vector<std::pair<std::string, std::vector<std::uint8_t>>>& m) {
  const std::string path = fixture().dir + "/" + name;
  fs::remove(path);
  lcm::LogFile log(path, "w");
  std::int64_t n = 0;
  for (const auto& [suffix, bytes] : m) {
    lcm::LogEvent e{};
    e.eventnum = n;
    e.timestamp = 1000 * n++;
    e.channel = "x/" + suffix;
    e.datalen = static_cast<std::int32_t>(bytes.size());
    e.data = const_cast<std::uint8_t*>(bytes.data());
    log.writeEvent(&e);
  }
  return path;
}

template <typename T>
std::vector<std::uint8_t> encoded(const T& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

void put_be32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

// info judged task_objective_t and planner_request_t by their header alone, so an array count of
// -1 or 0x7FFFFFFF (which arm-controller and arm-planner refuse) was counted valid. Now the
// nodes' count checks and the full decode run: each such packet is malformed, the intact one not.
TEST(ArmlogInfo, ObjectiveAndRequestCountsAreJudgedAsTheNodesJudgeThem) {
  arm_msgs::task_objective_t objective{};  // every count 0: num_terms is the last 4 bytes
  objective.sender_id = 5;
  arm_msgs::planner_request_t request{};  // num_params, then time_limit (8 bytes), at the end
  request.sender_id = 5;
  request.time_limit = 1.0;
  const auto o = encoded(objective);
  const auto q = encoded(request);
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> m = {{"ARM_OBJECTIVE", o},
                                                                      {"PLANNER_REQUEST", q}};
  for (const std::uint32_t count : {0xFFFFFFFFu, 0x7FFFFFFFu}) {
    auto bad_o = o;
    put_be32(bad_o, bad_o.size() - 4, count);
    auto bad_q = q;
    put_be32(bad_q, bad_q.size() - 12, count);
    m.emplace_back("ARM_OBJECTIVE", bad_o);
    m.emplace_back("PLANNER_REQUEST", bad_q);
  }
  const Ran r = info(write_messages("counts.lcm", m), true);
  ASSERT_EQ(r.rc, kExitOk) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* c : {"x/ARM_OBJECTIVE", "x/PLANNER_REQUEST"}) {
    const auto& chj = channel(j, c);
    EXPECT_EQ(chj["malformed_messages"], 2) << c;  // -1 and 0x7FFFFFFF; the intact one counts
    EXPECT_EQ(sender(chj, 5)["messages"], 1) << c;
  }
}

// A log damaged at byte 0 has no state because of the damage: resim and replay-controller say
// where the log is damaged and exit 3 (they said "no state on <prefix>/ARM_STATE", exit 2).
// A corrupted state (a malformed message: the nodes refuse it) is damage for replay-controller,
// which skipped it and exited 0.
TEST(ArmlogDamage, ResimAndReplayReportDamageBeforeTheFirstStateAndCorruptedStates) {
  const auto& f = fixture();
  std::vector<std::uint8_t> bad = f.bytes;
  bad[0] ^= 0xFF;
  const std::string first = write_file("damaged_at_0.lcm", bad);
  ResimOptions rs;
  rs.log = first;
  rs.robot = "planar_2link";
  rs.scenario = f.run.scenario;
  std::ostringstream out, err;
  EXPECT_EQ(run_resim(rs, out, err), kExitDamaged) << out.str() << err.str();
  EXPECT_NE(err.str().find("damaged log '" + first + "': at byte offset 0 (event #0"),
            std::string::npos)
      << err.str();
  EXPECT_EQ(err.str().find("<prefix>"), std::string::npos) << err.str();

  ReplayOptions o;
  o.log = first;
  o.robot = "planar_2link";
  o.law = "pd_gravity";
  o.gains = test::pd_gravity_gains();
  o.max_torque_jump = 1e9;
  std::ostringstream out2, err2;
  EXPECT_EQ(run_replay_controller(o, out2, err2), kExitDamaged) << out2.str() << err2.str();
  EXPECT_NE(err2.str().find("at byte offset 0 (event #0"), std::string::npos) << err2.str();

  const std::size_t k = event_of(ch("ARM_STATE"), 500);
  std::vector<std::uint8_t> corrupted = f.bytes;
  corrupted[f.run.event_offsets[k] + 28 + ch("ARM_STATE").size() + 3] ^= 0x10;  // fingerprint
  o.log = write_file("corrupted_state.lcm", corrupted);
  std::ostringstream out3, err3;
  EXPECT_EQ(run_replay_controller(o, out3, err3), kExitDamaged) << out3.str() << err3.str();
  EXPECT_NE(err3.str().find("1 malformed messages the command needs"), std::string::npos)
      << err3.str();
  EXPECT_NE(err3.str().find("event #" + std::to_string(k)), std::string::npos) << err3.str();
  o.skip_damaged = true;  // read on: the state is skipped and reported, the rest compared
  std::ostringstream out4, err4;
  EXPECT_EQ(run_replay_controller(o, out4, err4), kExitOk) << out4.str() << err4.str();
  EXPECT_NE(err4.str().find("skipped (--skip-damaged)"), std::string::npos) << err4.str();
}

// ---- resim -------------------------------------------------------------------------------

// Bit for bit, no tolerance: Plant::step is a pure function of its inputs, and resim feeds it
// the logged commands through the node's own CommandGate, so every state (flags, counters,
// doubles) must come out byte-identical, including the refusals, the reset and the sim controls.
TEST(ArmlogResim, ReproducesALockstepLogBitForBit) {
  const auto& f = fixture();
  ResimOptions o;
  o.log = f.run.log;
  o.robot = "planar_2link";
  o.scenario = f.run.scenario;
  std::ostringstream out, err;
  ASSERT_EQ(run_resim(o, out, err), kExitOk) << out.str() << err.str();
  EXPECT_NE(out.str().find(std::to_string(f.run.plant.states_published) +
                           " states of plant session 4242"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("refused 2"), std::string::npos) << out.str();
}

void flip_lowest_bit(std::vector<std::uint8_t>& log, std::size_t k, const std::string& field,
                     std::size_t joint) {
  const auto& f = fixture();
  const std::uint64_t data = f.run.event_offsets[k] + 28 + ch("ARM_STATE").size();
  const int size = static_cast<int>(f.run.event_offsets[k + 1] - data);
  auto s = messages::decode<arm_state_t>(log.data() + data, size);
  ASSERT_TRUE(s);
  double& x = field == "q" ? s->q[joint] : s->tau_applied[joint];
  x = std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ 1u);
  ASSERT_EQ(s->encode(log.data() + data, 0, size), size);
}

// One flipped bit (the lowest mantissa bit, a relative change of 1e-16) in one logged state is
// found, named by event, seq and field, with exit status 1.
TEST(ArmlogResim, DetectsOneFlippedBitInALoggedState) {
  const auto& f = fixture();
  for (const auto& [seq, field, joint] :
       {std::tuple<std::int64_t, std::string, std::size_t>{1000, "q", 0},
        {1700, "tau_applied", 1}}) {
    const std::size_t k = event_of(ch("ARM_STATE"), seq);
    std::vector<std::uint8_t> bad = f.bytes;
    flip_lowest_bit(bad, k, field, joint);
    const std::string path = write_file("flipped.lcm", bad);
    ResimOptions o;
    o.log = path;
    o.robot = "planar_2link";
    o.scenario = f.run.scenario;
    std::ostringstream out, err;
    EXPECT_EQ(run_resim(o, out, err), kExitMismatch) << out.str();
    const std::string expected = "MISMATCH at event #" + std::to_string(k) + " (byte offset " +
                                 std::to_string(f.run.event_offsets[k]) + "), state seq " +
                                 std::to_string(seq) + ": " + field + "[" + std::to_string(joint) +
                                 "]";
    EXPECT_NE(out.str().find(expected), std::string::npos) << out.str();
  }
}

TEST(ArmlogResim, RefusesWhatItCannotReproduce) {
  const auto& f = fixture();
  ResimOptions o;
  o.log = f.run.log;
  o.robot = "panda";
  std::ostringstream out, err;
  try {
    run_resim(o, out, err);
    ADD_FAILURE() << "a 2-joint log on the 7-joint panda was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2 joints but robot 'panda' has 7"), std::string::npos)
        << e.what();
  }
  // Without the run's scenario the plant differs (default solver, fallback gains): the first
  // difference is found and named.
  o.robot = "planar_2link";
  std::ostringstream out2, err2;
  EXPECT_EQ(run_resim(o, out2, err2), kExitMismatch);
  EXPECT_NE(out2.str().find("MISMATCH at event #"), std::string::npos) << out2.str();
}

// ---- replay-controller ----------------------------------------------------------------------

Ran replay(const std::string& law, const controller::ParameterValues& gains, double tol = 0.0) {
  ReplayOptions o;
  o.log = fixture().run.log;
  o.robot = "planar_2link";
  o.law = law;
  o.gains = gains;
  o.tolerance = tol;
  o.max_torque_jump = 1e9;
  std::ostringstream out, err;
  Ran r;
  r.rc = run_replay_controller(o, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

// Exact (tolerance 0): the law sees the same states (decoded from the logged bytes) and the same
// reference rules as in the node, and laws are deterministic.
TEST(ArmlogReplayController, SameLawAndGainsReproduceTheLoggedCommandsExactly) {
  const Ran pd = replay("pd_gravity", test::pd_gravity_gains());
  EXPECT_EQ(pd.rc, kExitOk) << pd.out << pd.err;
  const std::string n_pd = std::to_string(test::kSwapAt + 1);
  EXPECT_NE(pd.out.find(n_pd + " commands compared, " + n_pd + " bit-identical"), std::string::npos)
      << pd.out;
  const Ran ct = replay("computed_torque", test::computed_torque_gains());
  EXPECT_EQ(ct.rc, kExitOk) << ct.out << ct.err;
  EXPECT_NE(ct.out.find("bit-identical"), std::string::npos) << ct.out;
}

TEST(ArmlogReplayController, OtherGainsAreFoundAtTheFirstCommand) {
  auto gains = test::pd_gravity_gains();
  gains["kp"] = {21.0, 10.0};
  const Ran r = replay("pd_gravity", gains);
  EXPECT_EQ(r.rc, kExitMismatch);
  EXPECT_NE(r.out.find("answering state 0, joint 0"), std::string::npos) << r.out;
  // With a tolerance above the difference it passes: kp 21 vs 20 on |q - q_d| <= ~1.3 rad
  // gives at most ~1.3 N m.
  EXPECT_EQ(replay("pd_gravity", gains, 2.0).rc, kExitOk);
}

// ---- csv -----------------------------------------------------------------------------------

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// The exported numbers are the logged ones exactly (17 significant digits read back to the same
// double), checked against LCM's own reader and lcm-gen's decoder.
TEST(ArmlogCsv, ExportsTheLoggedNumbers) {
  const auto& f = fixture();
  CsvOptions o;
  o.log = f.run.log;
  o.channel = ch("ARM_STATE");
  o.fields = {"seq", "q", "tau_applied[1]", "@event"};
  std::ostringstream out, err;
  ASSERT_EQ(run_csv(o, out, err), kExitOk) << err.str();
  const auto rows = parse_csv(out.str());
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0], (std::vector<std::string>{"seq", "q[0]", "q[1]", "tau_applied[1]", "@event"}));

  LogReader log(f.run.log, /*skip_damaged=*/false);
  std::size_t row = 1;
  Event event;
  const Event* e = &event;
  while (log.next(event)) {
    if (e->channel != ch("ARM_STATE")) continue;
    const auto s = messages::decode<arm_state_t>(e->data.data(), static_cast<int>(e->data.size()));
    ASSERT_TRUE(s);
    ASSERT_LT(row, rows.size());
    const auto& r = rows[row++];
    ASSERT_EQ(r.size(), 5u);
    EXPECT_EQ(std::stoll(r[0]), s->seq);
    EXPECT_EQ(std::strtod(r[1].c_str(), nullptr), s->q[0]) << r[1];
    EXPECT_EQ(std::strtod(r[2].c_str(), nullptr), s->q[1]) << r[2];
    EXPECT_EQ(std::strtod(r[3].c_str(), nullptr), s->tau_applied[1]) << r[3];
    EXPECT_EQ(std::stoll(r[4]), e->number);
  }
  EXPECT_TRUE(log.damage().empty());
  EXPECT_EQ(row, rows.size());
  EXPECT_EQ(static_cast<std::int64_t>(rows.size()) - 1, f.run.plant.states_published);

  // Other types: commands (whole array), Lyapunov reports, statuses (strings).
  for (const auto& [channel_name, fields, header] :
       {std::tuple<std::string, std::vector<std::string>, std::string>{
            ch("ARM_COMMAND"), {"state_seq", "value"}, "state_seq,value[0],value[1]"},
        {ch("LYAPUNOV"), {"v", "vdot_measured", "error_norm"}, "v,vdot_measured,error_norm"},
        {ch("CONTROLLER_STATUS"), {"num_swaps", "active_law"}, "num_swaps,active_law"}}) {
    CsvOptions c;
    c.log = f.run.log;
    c.channel = channel_name;
    c.fields = fields;
    std::ostringstream o2, e2;
    ASSERT_EQ(run_csv(c, o2, e2), kExitOk) << e2.str();
    EXPECT_EQ(o2.str().substr(0, header.size() + 1), header + "\n");
  }
  CsvOptions c;
  c.log = f.run.log;
  c.channel = ch("CONTROLLER_STATUS");
  c.fields = {"num_swaps", "active_law"};
  std::ostringstream o3, e3;
  ASSERT_EQ(run_csv(c, o3, e3), kExitOk);
  const auto st = parse_csv(o3.str());
  // The first status answers the initial selection before the swap (0 swaps, no law yet).
  EXPECT_EQ(st[1], (std::vector<std::string>{"0"}));
  EXPECT_EQ(st[2], (std::vector<std::string>{"1", "pd_gravity"}));
  EXPECT_EQ(st.back(), (std::vector<std::string>{"2", "computed_torque"}));
}

std::string input_error(const CsvOptions& o) {
  std::ostringstream out, err;
  try {
    run_csv(o, out, err);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ArmlogCsv, BadInputIsNamed) {
  CsvOptions o;
  o.log = fixture().run.log;
  o.channel = ch("ARM_STATE");
  o.fields = {"q", "nope"};
  EXPECT_NE(input_error(o).find("unknown field 'nope' for arm_state_t (channel 'arm1/ARM_STATE')"),
            std::string::npos)
      << input_error(o);
  o.fields = {"utime[2]"};
  EXPECT_NE(input_error(o).find("field 'utime' of arm_state_t is not an array"), std::string::npos)
      << input_error(o);
  o.fields = {"q[x]"};
  EXPECT_NE(input_error(o).find("'q[x]' is not a field name or name[index]"), std::string::npos);
  o.fields = {};
  o.channel = "arm1/[";
  EXPECT_NE(input_error(o).find("--channel 'arm1/[' is not a valid regular expression"),
            std::string::npos)
      << input_error(o);
  o.channel = "arm2/.*";
  EXPECT_NE(input_error(o).find("no message on a channel matching --channel 'arm2/.*'"),
            std::string::npos)
      << input_error(o);
  o.log = fixture().dir + "/no_such.lcm";
  EXPECT_NE(input_error(o).find("cannot open log file '" + o.log + "'"), std::string::npos)
      << input_error(o);
}

// The definitions armlog reads messages/*.lcm into (lcm_schema.py, compiled in) are the ones
// lcm-gen compiled: for every type the fingerprint computed from armlog's description (field
// names, primitive types, dimensions, nested types) equals the generated getHash(), so no field
// can be missing, renamed, retyped or reordered in one and not the other. Exact: an integer.
TEST(ArmlogSchema, DefinitionsHaveLcmGensFingerprints) {
  ASSERT_FALSE(known_types().empty());
  for (const TypeInfo& t : known_types()) {
    const LcmStruct* s = lcm_struct(t.name);
    ASSERT_NE(s, nullptr) << t.name;
    EXPECT_FALSE(s->embedded) << t.name;
    EXPECT_EQ(lcm_fingerprint(*s), t.fingerprint) << t.name;
    auto a = make_accessor(t.name);
    ASSERT_NE(a, nullptr) << t.name;
    EXPECT_EQ(a->field_names().size(), s->fields.size()) << t.name;
  }
  // Every standalone type of messages/ is one armlog knows (embedded ones travel inside others).
  for (const LcmStruct& s : lcm_structs()) {
    if (!s.embedded) {
      EXPECT_NE(type_by_name(s.name), nullptr) << s.name << " has no channel";
    }
  }
  // Units reach the JSON Schema's descriptions.
  const Json js = json_schema(*lcm_struct("arm_state_t"));
  EXPECT_EQ(js["title"], "arm_msgs.arm_state_t");
  EXPECT_EQ(js["properties"]["q"]["description"].get<std::string>().substr(0, 6), "[rad] ");
  EXPECT_EQ(js["properties"]["q"]["type"], "array");
}

std::vector<std::vector<std::string>> read_csv_file(const std::string& path) {
  std::ifstream f(path);
  return parse_csv(std::string(std::istreambuf_iterator<char>(f), {}));
}

// A regex over the channels of several types: one file per channel with --output-dir, each with
// as many rows as the log has messages on that channel; without it, an error naming the types.
TEST(ArmlogCsv, SeveralChannelsGoToOneFilePerChannel) {
  const auto& f = fixture();
  CsvOptions o;
  o.log = f.run.log;
  o.channel = "arm1/.*";
  EXPECT_NE(input_error(o).find("matches channels of "), std::string::npos) << input_error(o);
  EXPECT_NE(input_error(o).find("give --output-dir DIR"), std::string::npos);
  o.output_dir = f.dir + "/csv_per_channel";
  std::ostringstream out, err;
  ASSERT_EQ(run_csv(o, out, err), kExitOk) << err.str();
  std::map<std::string, std::int64_t> logged;
  for (const auto& c : f.run.event_channels) ++logged[c];
  std::map<std::string, std::int64_t> written;
  std::istringstream lines(out.str());
  for (std::string line; std::getline(lines, line);) {
    const auto tab = line.find('\t');
    const auto tab2 = line.rfind('\t');
    const std::string path = line.substr(0, tab), channel = line.substr(tab2 + 1);
    EXPECT_EQ(
        path, o.output_dir + "/" + [&] {
          std::string n = channel;
          std::replace(n.begin(), n.end(), '/', '.');
          return n + ".csv";
        }());
    written[channel] = static_cast<std::int64_t>(read_csv_file(path).size()) - 1;
  }
  // Malformed messages (the run sends some on purpose) are left out: compare with info's count.
  InfoOptions io;
  io.log = f.run.log;
  io.json = true;
  std::ostringstream iout, ierr;
  ASSERT_EQ(run_info(io, iout, ierr), kExitOk);
  const auto info = nlohmann::json::parse(iout.str());
  std::size_t checked = 0;
  for (const auto& [channel, n] : logged) {
    if (channel.rfind("arm1/", 0) != 0) continue;
    std::int64_t malformed = 0;
    for (const auto& c : info["channels"]) {
      if (c["channel"] == channel) malformed = c["malformed_messages"];
    }
    if (n == malformed) continue;
    EXPECT_EQ(written[channel], n - malformed) << channel;
    ++checked;
  }
  EXPECT_EQ(checked, written.size());
  EXPECT_GE(written.size(), 6u);
}

// @sim_t is the arm's sim time: a state's own sim_utime, and for a message naming the state it
// answers (state_seq) that state's. A lockstep run of 2 s of sim time spans 2 s in @sim_t while
// its log time spans what the simulation took. Exact: both are the same integer microseconds.
TEST(ArmlogCsv, SimTimeColumnIsTheStatesSimTime) {
  const auto& f = fixture();
  CsvOptions o;
  o.log = f.run.log;
  o.channel = ch("ARM_STATE");
  o.fields = {"@sim_t", "sim_utime", "seq"};
  std::ostringstream out, err;
  ASSERT_EQ(run_csv(o, out, err), kExitOk) << err.str();
  const auto states = parse_csv(out.str());
  ASSERT_GT(states.size(), 100u);
  std::map<std::int64_t, double> sim_of_seq;
  for (std::size_t i = 1; i < states.size(); ++i) {
    EXPECT_EQ(std::strtod(states[i][0].c_str(), nullptr),
              static_cast<double>(std::stoll(states[i][1])) / 1e6);
    sim_of_seq[std::stoll(states[i][2])] = std::strtod(states[i][0].c_str(), nullptr);
  }
  EXPECT_NEAR(std::strtod(states.back()[0].c_str(), nullptr), 2.0, 0.01);  // a step or two
  o.channel = ch("ARM_COMMAND");
  o.fields = {"@sim_t", "state_seq"};
  std::ostringstream out2, err2;
  ASSERT_EQ(run_csv(o, out2, err2), kExitOk) << err2.str();
  const auto commands = parse_csv(out2.str());
  std::size_t matched = 0;
  for (std::size_t i = 1; i < commands.size(); ++i) {
    const auto s = sim_of_seq.find(std::stoll(commands[i][1]));
    if (s == sim_of_seq.end()) continue;
    EXPECT_EQ(std::strtod(commands[i][0].c_str(), nullptr), s->second) << i;
    ++matched;
  }
  EXPECT_GT(matched, commands.size() / 2);
}

// Nested structs flatten to dotted paths: the run's ARM_REFERENCE knots.
TEST(ArmlogCsv, NestedFieldsAreDottedPaths) {
  CsvOptions o;
  o.log = fixture().run.log;
  o.channel = ch("ARM_REFERENCE");
  o.fields = {"num_knots", "knots[0].q", "knots[1].t"};
  std::ostringstream out, err;
  ASSERT_EQ(run_csv(o, out, err), kExitOk) << err.str();
  const auto rows = parse_csv(out.str());
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"num_knots", "knots[0].q[0]", "knots[0].q[1]",
                                               "knots[1].t"}));
  o.fields = {"knots[0].nope"};
  EXPECT_NE(input_error(o).find("'knots[0].nope': reference_knot_t has no field 'nope'"),
            std::string::npos)
      << input_error(o);
  o.fields = {"knots.t"};
  EXPECT_NE(input_error(o).find("'knots.t': knots is an array"), std::string::npos)
      << input_error(o);
}

// ---- plot ----------------------------------------------------------------------------------

TEST(ArmlogPlot, WritesNonEmptyPngs) {
  PlotOptions o;
  o.log = fixture().run.log;
  o.out_dir = fixture().dir + "/plots";
  std::ostringstream out, err;
  ASSERT_EQ(run_plot(o, out, err), kExitOk) << err.str();
  for (const char* name : {"joint_error.png", "torques.png", "lyapunov.png"}) {
    const fs::path p = fs::path(o.out_dir) / name;
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_GT(fs::file_size(p), 10000u) << p;  // a 1200x900 figure with curves, not a blank
    std::ifstream in(p, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    EXPECT_EQ(std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8), 0) << p;
  }
  // The same figures as SVG beside the PNGs.
  for (const char* name : {"joint_error.svg", "torques.svg", "lyapunov.svg"}) {
    const fs::path p = fs::path(o.out_dir) / name;
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream in(p);
    const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(svg.find("<svg"), std::string::npos) << p;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << p << " is cut short";
  }
  // gnuplot's standard error is passed on to err: a clean script draws without a warning.
  EXPECT_EQ(err.str().find("gnuplot"), std::string::npos) << err.str();
  // The swaps are marked: the initial law and computed_torque.
  std::ifstream script(fs::path(o.out_dir) / "armlog_plot_data" / "plot.gp");
  const std::string gp((std::istreambuf_iterator<char>(script)), std::istreambuf_iterator<char>());
  EXPECT_NE(gp.find("-> pd_gravity"), std::string::npos);
  EXPECT_NE(gp.find("-> computed_torque"), std::string::npos);
  // Every panel has the same left and right margins (set once, never changed), so the panels
  // of a figure share one time axis whatever their legends hold.
  std::vector<std::string> margins;
  std::size_t plots = 0;
  std::istringstream lines(gp);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("margin") != std::string::npos) margins.push_back(line);
    if (line.rfind("plot ", 0) == 0) ++plots;
  }
  EXPECT_EQ(margins,
            (std::vector<std::string>{"set lmargin at screen 0.08", "set rmargin at screen 0.75"}));
  EXPECT_GE(plots, 2u * 6u) << "PNG and SVG of at least 6 panels";
  EXPECT_LT(gp.find("set rmargin"), gp.find("set multiplot layout"))
      << "margins set before the first figure";
  // Per-joint series carry the log's joint names (arm_state_t.joint_names), on the error, q
  // and torque panels.
  for (const char* title : {"title \"joint1\"", "title \"joint2\"", "title \"joint1 q_d\""}) {
    std::size_t uses = 0;
    for (std::size_t at = gp.find(title); at != std::string::npos; at = gp.find(title, at + 1))
      ++uses;
    EXPECT_GE(uses, 2u) << title;
  }
  EXPECT_EQ(gp.find("joint 0"), std::string::npos) << "the fallback name, not the log's";
  // Per-joint errors q - q_d and qd - qd_d, not only the stacked norm.
  EXPECT_NE(gp.find("set ylabel \"q - q_d [rad]\""), std::string::npos);
  EXPECT_NE(gp.find("set ylabel \"qd - qd_d [rad/s]\""), std::string::npos);
  // V in each law's unit, one data block per law.
  EXPECT_NE(gp.find("index 1 using 1:2 with lines"), std::string::npos) << "V breaks at the swap";
  // The text output counts the CERT_VIOLATED reports, here as many as the controller sent.
  EXPECT_NE(out.str().find(fmt::format("arm1: {} of {} LYAPUNOV reports CERT_VIOLATED",
                                       fixture().run.controller.lyapunov_violations,
                                       fixture().run.controller.lyapunov_sent)),
            std::string::npos)
      << out.str();
}

// --robot draws the robot file's torque limits (planar_2link: 150 and 15 N m, one joint each)
// on both torque panels, in the PNG and the SVG; a robot with another joint count is refused
// with both counts named. Exact: the script's text.
TEST(ArmlogPlot, DrawsTheRobotsTorqueLimits) {
  PlotOptions o;
  o.log = fixture().run.log;
  o.out_dir = fixture().dir + "/plots_limits";
  o.robot = "planar_2link";
  std::ostringstream out, err;
  ASSERT_EQ(run_plot(o, out, err), kExitOk) << err.str();
  std::ifstream script(fs::path(o.out_dir) / "armlog_plot_data" / "plot.gp");
  const std::string gp((std::istreambuf_iterator<char>(script)), std::istreambuf_iterator<char>());
  for (const char* limit : {", 150 with lines dt 3 lw 1.5 lc rgb \"#555555\" title \"+-150 N m "
                            "limit (joint1)\", -150 with lines",
                            ", 15 with lines dt 3 lw 1.5 lc rgb \"#aaaaaa\" title \"+-15 N m "
                            "limit (joint2)\", -15 with lines"}) {
    std::size_t uses = 0;
    for (std::size_t at = gp.find(limit); at != std::string::npos; at = gp.find(limit, at + 1))
      ++uses;
    EXPECT_EQ(uses, 4u) << limit << ": command and tau_applied panels, PNG and SVG";
  }
  EXPECT_EQ(err.str().find("gnuplot"), std::string::npos) << err.str();
  o.robot = "panda";
  std::string message = "(no error)";
  try {
    run_plot(o, out, err);
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("--robot panda has 7 joints but arm1/ARM_STATE has 2"), std::string::npos)
      << message;
}

// Rows of a whitespace-separated data file written by plot, comments skipped.
std::vector<std::vector<std::string>> read_columns(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    rows.emplace_back(std::istream_iterator<std::string>(fields),
                      std::istream_iterator<std::string>());
  }
  return rows;
}

// Runs whose monitor fires (tests/armlog/log_maker.hpp): computed torque with a robot file at
// half the plant's inertia (the V' test fires) and pd_tracking with a reference speed bound 30
// times too small (the envelope test fires). Every CERT_VIOLATED report is in the flag column of
// lyapunov.dat (column 7, the status) and in violations.dat with the test that fired (1 V',
// 2 envelope); the figures mark them on the error and V' panels with a legend entry naming the
// test and the count, and a line at the first one; the text output counts them. Exact: the
// controller's own count (no decimation: fewer reports than max_points).
struct ViolationCase {
  test::Violating what;
  double duration;     // [s]
  const char* kind;    // violations.dat's test column
  const char* name;    // in the legend and the text output
  const char* reason;  // in the first report's reason
  const char* absent;  // the other test's legend entry
};

void PrintTo(const ViolationCase& c, std::ostream* os) { *os << c.name; }

class ArmlogPlotViolations : public ::testing::TestWithParam<ViolationCase> {};

TEST_P(ArmlogPlotViolations, MarksTheReportsWhereTheMonitorFired) {
  const ViolationCase& c = GetParam();
  const std::string tag = c.what == test::Violating::kWrongModel ? "wrong_model" : "speed";
  const test::ViolationRun run =
      test::record_violation_run(fixture().dir + "/" + tag, c.what, c.duration);
  ASSERT_GT(run.violations, 0) << "the monitor did not fire: nothing to mark";
  PlotOptions o;
  o.log = run.log;
  o.out_dir = fixture().dir + "/" + tag + "_plots";
  std::ostringstream out, err;
  ASSERT_EQ(run_plot(o, out, err), kExitOk) << err.str();
  const std::string summary = fmt::format(
      "arm1: {} of {} LYAPUNOV reports CERT_VIOLATED ({} {}), first at t = ", run.violations,
      run.reports, c.name, run.violations);
  EXPECT_NE(out.str().find(summary), std::string::npos) << out.str();
  EXPECT_NE(out.str().find(c.reason), std::string::npos) << out.str();
  std::cout << out.str().substr(0, out.str().find('\n')) << "\n";

  const fs::path data = fs::path(o.out_dir) / "armlog_plot_data";
  const auto lyap = read_columns(data / "lyapunov.dat");
  ASSERT_EQ(static_cast<std::int64_t>(lyap.size()), run.reports);
  std::int64_t flagged = 0;
  for (const auto& row : lyap) {
    ASSERT_EQ(row.size(), 8u);
    if (row[6] == "3") ++flagged;  // lyapunov_report_t::CERT_VIOLATED
  }
  EXPECT_EQ(flagged, run.violations);
  const auto marks = read_columns(data / "violations.dat");
  ASSERT_EQ(static_cast<std::int64_t>(marks.size()), run.violations);
  double previous = -1.0;
  for (const auto& row : marks) {
    ASSERT_EQ(row.size(), 5u);
    EXPECT_EQ(row[4], c.kind);
    const double t = std::stod(row[0]);
    EXPECT_GE(t, previous);
    previous = t;
  }

  std::ifstream script(data / "plot.gp");
  const std::string gp((std::istreambuf_iterator<char>(script)), std::istreambuf_iterator<char>());
  const std::string legend = fmt::format("CERT_VIOLATED, {} ({})", c.name, run.violations);
  std::size_t uses = 0;
  for (std::size_t at = gp.find(legend); at != std::string::npos; at = gp.find(legend, at + 1))
    ++uses;
  EXPECT_EQ(uses, 4u) << "marked on the error panel and on the V' panel, in the PNG and the SVG";
  if (c.what == test::Violating::kWrongModel) {
    // The V' test's excess over its bound, on a log axis, marked where the report says violated.
    EXPECT_NE(gp.find("set ylabel \"V' measured - bound [V unit/s]\"\nset logscale y"),
              std::string::npos);
    EXPECT_NE(gp.find("title \"above, CERT_VIOLATED ("), std::string::npos);
  }
  EXPECT_EQ(err.str().find("gnuplot"), std::string::npos) << err.str();
  EXPECT_NE(gp.find(fmt::format("set arrow from first {}, graph 0", marks.front()[0])),
            std::string::npos)
      << "a line at the first violation";
  EXPECT_NE(gp.find("first CERT_VIOLATED"), std::string::npos);
  EXPECT_EQ(gp.find(c.absent), std::string::npos) << "the other test did not fire here";
  for (const char* name : {"joint_error.png", "lyapunov.png"}) {
    EXPECT_GT(fs::file_size(fs::path(o.out_dir) / name), 10000u) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    BothTests, ArmlogPlotViolations,
    ::testing::Values(ViolationCase{test::Violating::kWrongModel, 1.5, "1", "V' test",
                                    "V' measured", "envelope test ("},
                      ViolationCase{test::Violating::kUnderstatedSpeed, 10.0, "2", "envelope test",
                                    "outside the envelope", "V' test ("}),
    [](const ::testing::TestParamInfo<ViolationCase>& p) {
      return std::string(p.param.what == test::Violating::kWrongModel ? "VdotTest"
                                                                      : "EnvelopeTest");
    });

// ---- play ----------------------------------------------------------------------------------

struct Captured {
  std::vector<std::string> channels;
  std::vector<std::vector<std::uint8_t>> data;
  Publish publish() {
    return [this](const std::string& c, const std::uint8_t* d, std::size_t n) {
      channels.push_back(c);
      data.emplace_back(d, d + n);
      return true;
    };
  }
};

// Timed by utime at 20x: 2 s of sim time take at least 0.1 s (a lower bound only: the machine
// may be slower, never faster), every state in log order.
TEST(ArmlogPlay, ChannelFilterSpeedAndUtimeClock) {
  const auto& f = fixture();
  PlayOptions o;
  o.log = f.run.log;
  o.channel = "arm1/ARM_ST.*";
  o.clock = PlayClock::kUtime;
  o.speed = 20.0;
  Captured cap;
  std::ostringstream out, err;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run_play(o, cap.publish(), out, err), kExitOk) << err.str();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(took, kDuration / 20.0 * 0.95);
  ASSERT_EQ(static_cast<std::int64_t>(cap.channels.size()), f.run.plant.states_published);
  for (std::size_t i = 0; i < cap.data.size(); ++i) {
    const auto s =
        messages::decode<arm_state_t>(cap.data[i].data(), static_cast<int>(cap.data[i].size()));
    ASSERT_TRUE(s);
    ASSERT_EQ(s->seq, static_cast<std::int64_t>(i));
  }
}

TEST(ArmlogPlay, StartOffsetAndRepeats) {
  const auto& f = fixture();
  PlayOptions o;
  o.log = f.run.log;
  o.channel = ch("ARM_STATE");
  o.clock = PlayClock::kUtime;
  o.speed = 1000.0;
  o.start = 1.5;  // [s] of utime: states from 1.5 s on
  o.times = 2;
  Captured cap;
  std::ostringstream out, err;
  ASSERT_EQ(run_play(o, cap.publish(), out, err), kExitOk) << err.str();
  ASSERT_FALSE(cap.data.empty());
  const auto first =
      messages::decode<arm_state_t>(cap.data[0].data(), static_cast<int>(cap.data[0].size()));
  ASSERT_TRUE(first);
  EXPECT_EQ(first->utime, 1500000);
  // 1.5 s .. 2.0 s at 1 kHz: 501 states (the reset state is at 1.2 s), twice
  EXPECT_EQ(cap.data.size(), 2u * 501u);
}

// Paused from the start, three 'n' keys publish exactly the first three messages; the end of
// the key input (nothing can resume the pause) ends the play.
TEST(ArmlogPlay, PausedStepsOneMessagePerKey) {
  const auto& f = fixture();
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  ASSERT_EQ(write(fds[1], "nnn", 3), 3);
  close(fds[1]);
  PlayOptions o;
  o.log = f.run.log;
  o.start_paused = true;
  o.key_fd = fds[0];
  Captured cap;
  std::ostringstream out, err;
  EXPECT_EQ(run_play(o, cap.publish(), out, err), kExitOk) << err.str();
  close(fds[0]);
  ASSERT_EQ(cap.channels.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(cap.channels[i], f.run.event_channels[i]);
  EXPECT_NE(err.str().find("step: event #2"), std::string::npos) << err.str();
}

// 'q' quits at once, whatever is left.
TEST(ArmlogPlay, QuitKey) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  ASSERT_EQ(write(fds[1], " nq", 3), 3);  // pause, one step, quit
  PlayOptions o;
  o.log = fixture().run.log;
  o.interactive = true;
  o.key_fd = fds[0];
  Captured cap;
  std::ostringstream out, err;
  EXPECT_EQ(run_play(o, cap.publish(), out, err), kExitOk);
  close(fds[0]);
  close(fds[1]);
  EXPECT_LT(cap.channels.size(), fixture().run.event_channels.size());
  EXPECT_NE(out.str().find("quit"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace arm::armlog
