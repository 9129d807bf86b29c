// armlog_make_log DIR [DURATION]: writes DIR/run.lcm (and run_dropped.lcm, scenario.yaml) for the
// armlog CLI test; prints the event count and the sender counters as KEY=VALUE lines.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "log_maker.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: armlog_make_log DIR [DURATION]\n");
    return 2;
  }
  const double duration = argc > 2 ? std::atof(argv[2]) : 2.0;
  const auto run = arm::armlog::test::record_run(argv[1], duration);
  std::printf("events=%zu\nbytes=%llu\nstates=%lld\ncommands_sent=%lld\n",
              run.event_offsets.size() - 1,
              static_cast<unsigned long long>(run.event_offsets.back()),
              static_cast<long long>(run.plant.states_published),
              static_cast<long long>(run.controller.commands_sent));
  return 0;
}
