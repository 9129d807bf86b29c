// The armlog subcommands as functions (main.cpp only parses the command line), so tests run them
// in-process. Each returns an exit status (common.hpp) and writes results to `out`, diagnostics
// and progress to `err`; bad input throws InputError.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace arm::armlog {

struct InfoOptions {
  std::string log;
  bool json = false;
  bool skip_damaged = false;
  bool texts = false;  ///< also print the scenario and robot file texts of the provenance
};
int run_info(const InfoOptions& o, std::ostream& out, std::ostream& err);

struct CsvOptions {
  std::string log;
  std::string channel;              ///< regex matching whole channel names
  std::vector<std::string> fields;  ///< "q", "q[2]", "knots[0].q", "@sim_t", ...; empty = all
  /// "" = one CSV on `out` (every matching channel must carry one type); else one file per
  /// matching channel in this directory (created), and `out` gets "file<TAB>N rows<TAB>channel"
  std::string output_dir;
  bool skip_damaged = false;
};
int run_csv(const CsvOptions& o, std::ostream& out, std::ostream& err);

struct McapOptions {
  std::string log;
  std::string output;  ///< the .mcap file (overwritten)
  std::size_t chunk_size = std::size_t{1}
                           << 20;  ///< [bytes] a chunk is closed once its records reach this
  bool skip_damaged = false;
};
/// The log as MCAP (JSON messages, a JSON Schema per type); `out` gets one summary line.
int run_mcap(const McapOptions& o, std::ostream& out, std::ostream& err);

struct PlotOptions {
  std::string log;
  std::string out_dir;
  std::string prefix;  ///< "" = every prefix with an ARM_STATE channel
  bool skip_damaged = false;
  std::string gnuplot = "gnuplot";  ///< the program to run
  std::size_t max_points = 20000;   ///< per series; longer ones are decimated
  std::string robot;       ///< "" = none; else its torque limits are drawn on the torque panels
  std::string robots_dir;  ///< extra directory to search for robots
};
int run_plot(const PlotOptions& o, std::ostream& out, std::ostream& err);

enum class PlayClock { kLog, kUtime };
struct PlayOptions {
  std::string log;
  double speed = 1.0;
  int times = 1;       ///< plays of the log; 0 = forever (--loop)
  double start = 0.0;  ///< [s] skip this much from the first event (on the chosen clock)
  std::string channel = ".*";
  PlayClock clock = PlayClock::kLog;
  bool interactive = false;  ///< read keys: space pause/resume, n step, q quit
  bool start_paused = false;
  bool skip_damaged = false;
  int key_fd = 0;  ///< where keys come from (interactive)
};
/// publish(channel, data, size): the bus; returns false on failure.
using Publish = std::function<bool(const std::string&, const std::uint8_t*, std::size_t)>;
int run_play(const PlayOptions& o, const Publish& publish, std::ostream& out, std::ostream& err);

struct ResimOptions {
  std::string log;
  std::string robot;
  std::string robots_dir;
  std::string scenario;           ///< its plant: section; "" = PlantOptions defaults
  std::string prefix;             ///< "" = the only prefix with an ARM_STATE channel
  std::vector<double> initial_q;  ///< empty = the first logged state's q
  bool skip_damaged = false;
};
int run_resim(const ResimOptions& o, std::ostream& out, std::ostream& err);

struct ReplayOptions {
  std::string log;
  std::string robot;
  std::string robots_dir;
  std::string prefix;
  std::string law;
  std::vector<std::string> plugins;  ///< control-law plugins whose laws --law may name
  std::map<std::string, std::vector<double>> gains;
  std::vector<double> set_point;  ///< reference when the log has none; empty = first q
  double dt = 1e-3;
  double max_torque_jump = 10.0;
  double tolerance = 0.0;  ///< [N m] largest |logged - replayed| accepted
  bool skip_damaged = false;
};
int run_replay_controller(const ReplayOptions& o, std::ostream& out, std::ostream& err);

}  // namespace arm::armlog
