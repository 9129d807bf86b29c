// armlog: tools over LCM event logs (the lcm-logger format) of this project's bus.
//   armlog info LOG [--json] [--texts]
//   armlog csv LOG --channel arm1/ARM_STATE --fields utime,q,tau_applied[0]
//   armlog csv LOG --channel 'panda/.*' --output-dir DIR
//   armlog mcap LOG -o RUN.mcap
//   armlog plot LOG -o DIR
//   armlog play LOG [--speed 2] [--loop] [--start 1.5] [--channel 'arm1/.*'] [--clock utime]
//   armlog resim LOG --robot planar_2link [--scenario FILE]
//   armlog replay-controller LOG --robot planar_2link --law pd_gravity --gain kp=20
// Exit status: 0 fine, 1 a difference (resim, replay-controller), 2 bad input, 3 a damaged log,
// 4 an internal error.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <memory>

#include "arm/messages/command_line.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "plugin_option.hpp"

namespace {

using arm::armlog::InputError;

std::string parse_gain(const std::string& text, std::map<std::string, std::vector<double>>& out) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    return fmt::format("--gain '{}' is not name=value (e.g. --gain kp=20 --gain kd[1]=0.5)", text);
  const std::string value = text.substr(eq + 1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc() || ptr != value.data() + value.size())
    return fmt::format("--gain '{}': '{}' is not a number", text, value);
  out[text.substr(0, eq)].push_back(v);
  return "";
}

int run(int argc, char** argv) {
  CLI::App app{
      "Tools over LCM logs of the arm bus: info, csv, mcap, plot, play, resim, "
      "replay-controller. Exit status: 0 fine, 1 a difference found (resim, "
      "replay-controller), 2 bad input, 3 a damaged log (unless --skip-damaged)."};
  app.require_subcommand(1);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return fmt::format("armlog: error: {} (armlog --help, armlog <command> --help)\n", e.what());
  });

  auto add_log = [](CLI::App* sub, std::string& log, bool& skip) {
    sub->add_option("log", log, "LCM log file (lcm-logger format)")->required();
    sub->add_flag("--skip-damaged", skip,
                  "read past damaged parts (report them, exit 0) instead of stopping there with "
                  "exit status 3");
  };

  arm::armlog::InfoOptions info;
  auto* s_info = app.add_subcommand("info",
                                    "what ran (the log's provenance: scenario, robot, build), "
                                    "channels, counts, rates, time span, lost messages and "
                                    "lockstep re-sends per (channel, sender)");
  add_log(s_info, info.log, info.skip_damaged);
  s_info->add_flag("--json", info.json, "print JSON");
  s_info->add_flag("--texts", info.texts,
                   "also print the scenario and robot files as the log's provenance holds them");

  arm::armlog::CsvOptions csv;
  std::string csv_out;
  auto* s_csv = app.add_subcommand("csv", "chosen channels and fields as CSV");
  add_log(s_csv, csv.log, csv.skip_damaged);
  s_csv
      ->add_option("--channel", csv.channel,
                   "channel name or regex (whole name), e.g. arm1/ARM_STATE")
      ->required();
  s_csv
      ->add_option("--fields", csv.fields,
                   "comma-separated fields: name (arrays expand to name[0], name[1], ...), "
                   "name[i], nested paths (knots[0].q), or @event, @log_utime, @t (log time [s] "
                   "from the first event), @sim_t (the arm's sim time [s]), @channel; default: "
                   "@log_utime, @sim_t and every field")
      ->delimiter(',');
  auto* csv_file =
      s_csv->add_option("-o,--output", csv_out, "write to this file instead of standard output");
  s_csv
      ->add_option("--output-dir", csv.output_dir,
                   "one CSV per matching channel in this directory (panda/ARM_STATE -> "
                   "DIR/panda.ARM_STATE.csv); needed when the channels carry several types")
      ->excludes(csv_file);

  arm::armlog::McapOptions mcap;
  auto* s_mcap = app.add_subcommand(
      "mcap", "the log as MCAP (JSON with a JSON Schema per type) for Foxglove and PlotJuggler");
  add_log(s_mcap, mcap.log, mcap.skip_damaged);
  s_mcap->add_option("-o,--output", mcap.output, "the .mcap file to write")->required();
  s_mcap->add_option("--chunk-size", mcap.chunk_size,
                     "close a chunk once its records reach this many bytes (default 1 MiB)");

  arm::armlog::PlotOptions plot;
  auto* s_plot = app.add_subcommand(
      "plot", "PNG and SVG figures: joint errors, torques, V and V', estimates, swaps");
  add_log(s_plot, plot.log, plot.skip_damaged);
  s_plot->add_option("-o,--output-dir", plot.out_dir, "directory for the PNGs and SVGs")
      ->required();
  s_plot->add_option("--prefix", plot.prefix, "only this channel prefix (default: every arm)");
  s_plot->add_option("--gnuplot", plot.gnuplot, "gnuplot program (default: gnuplot on PATH)");
  s_plot->add_option("--robot", plot.robot,
                     "shipped robot name or robot .yaml: draw its joint torque limits");
  s_plot->add_option("--robots-dir", plot.robots_dir, "extra directory to search for robots");

  arm::armlog::PlayOptions play;
  std::string clock = "log", lcm_url;
  bool loop = false;
  auto* s_play = app.add_subcommand("play", "publish the log again, timed, with pause and step");
  add_log(s_play, play.log, play.skip_damaged);
  s_play->add_option("--speed", play.speed, "time factor (2 = twice as fast)");
  s_play->add_flag("--loop", loop, "play again and again (until q or Ctrl-C)");
  s_play->add_option("--times", play.times, "play the log this many times (default 1)");
  s_play->add_option("--start", play.start, "skip this many seconds from the first event [s]");
  s_play->add_option("--channel", play.channel, "only channels matching this regex (whole name)");
  s_play->add_option("--clock", clock, "log: the logger's timestamps; utime: the messages' utime")
      ->check(CLI::IsMember({"log", "utime"}));
  s_play->add_flag("--interactive", play.interactive,
                   "keys on standard input: space pause/resume, n one message, q quit");
  s_play->add_flag("--paused", play.start_paused, "start paused (implies --interactive)");
  s_play->add_option("--lcm-url", lcm_url, "where to publish (default: LCM's default)");

  arm::armlog::ResimOptions resim;
  auto* s_resim = app.add_subcommand(
      "resim", "re-run the plant in lockstep on the logged commands; compare every state");
  add_log(s_resim, resim.log, resim.skip_damaged);
  s_resim->add_option("--robot", resim.robot, "shipped robot name or robot .yaml")->required();
  s_resim->add_option("--robots-dir", resim.robots_dir, "extra directory to search for robots");
  s_resim->add_option("--scenario", resim.scenario,
                      "scenario YAML whose plant: section the run used");
  s_resim->add_option("--prefix", resim.prefix, "channel prefix (default: the first ARM_STATE's)");
  s_resim
      ->add_option("--initial-q", resim.initial_q,
                   "the plant's initial q [rad] (default: the first logged state's q)")
      ->delimiter(',');

  arm::armlog::ReplayOptions replay;
  std::vector<std::string> gains;
  auto* s_replay = app.add_subcommand(
      "replay-controller", "feed the logged states to a law; diff its commands with the logged");
  add_log(s_replay, replay.log, replay.skip_damaged);
  s_replay->add_option("--robot", replay.robot, "shipped robot name or robot .yaml")->required();
  s_replay->add_option("--robots-dir", replay.robots_dir, "extra directory to search for robots");
  s_replay->add_option("--prefix", replay.prefix,
                       "channel prefix (default: the first ARM_STATE's)");
  s_replay->add_option("--law", replay.law, "registry name of the law")->required();
  arm::controller::add_plugin_option(*s_replay, replay.plugins, "Its laws --law may name");
  s_replay->add_option("--gain", gains, "name=value, repeatable (as arm-controller --gain)");
  s_replay
      ->add_option("--set-point", replay.set_point,
                   "reference when the log has none [rad] (default: the first state's q)")
      ->delimiter(',');
  s_replay->add_option("--dt", replay.dt, "control period the law is told [s] (default 1e-3)");
  s_replay->add_option("--max-torque-jump", replay.max_torque_jump, "as arm-controller [N m]");
  s_replay->add_option("--tolerance", replay.tolerance,
                       "largest |logged - replayed| accepted per joint [N m] (default 0: exact)");

  if (const auto rc = arm::messages::parse_command_line(app, "armlog", argc, argv)) return *rc;

  try {
    if (s_info->parsed()) return arm::armlog::run_info(info, std::cout, std::cerr);
    if (s_csv->parsed()) {
      if (csv_out.empty() || !csv.output_dir.empty())
        return arm::armlog::run_csv(csv, std::cout, std::cerr);
      std::ofstream f(csv_out);
      if (!f) throw InputError(fmt::format("cannot write -o '{}'", csv_out));
      return arm::armlog::run_csv(csv, f, std::cerr);
    }
    if (s_mcap->parsed()) return arm::armlog::run_mcap(mcap, std::cout, std::cerr);
    if (s_plot->parsed()) return arm::armlog::run_plot(plot, std::cout, std::cerr);
    if (s_play->parsed()) {
      play.clock = clock == "utime" ? arm::armlog::PlayClock::kUtime : arm::armlog::PlayClock::kLog;
      if (loop) play.times = 0;
      auto lcm = std::make_unique<lcm::LCM>(lcm_url);
      if (!lcm->good()) {
        throw InputError(fmt::format("cannot open LCM at --lcm-url '{}'",
                                     lcm_url.empty() ? "(LCM's default)" : lcm_url));
      }
      return arm::armlog::run_play(
          play,
          [&](const std::string& channel, const std::uint8_t* data, std::size_t size) {
            return lcm->publish(channel, data, static_cast<unsigned int>(size)) == 0;
          },
          std::cout, std::cerr);
    }
    if (s_resim->parsed()) return arm::armlog::run_resim(resim, std::cout, std::cerr);
    if (s_replay->parsed()) {
      for (const auto& g : gains) {
        if (const std::string bad = parse_gain(g, replay.gains); !bad.empty())
          throw InputError(bad);
      }
      return arm::armlog::run_replay_controller(replay, std::cout, std::cerr);
    }
  } catch (const InputError& e) {
    fmt::print(stderr, "armlog: error: {}\n", e.what());
    return arm::armlog::kExitInput;
  }
  return arm::armlog::kExitInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "armlog: internal error: {} (please report it with the command line)\n",
               e.what());
    return 4;
  }
}
