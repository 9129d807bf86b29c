// armlog play: publishes a log's events again, timed by log time or by the messages' utime, with
// speed, loop, start offset, a channel filter, and interactive pause / step / quit.
// (lcm-logplayer replays by log time only and has no pause or step.)
#include <fmt/format.h>
#include <fmt/ostream.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "commands.hpp"
#include "common.hpp"

namespace arm::armlog {

namespace {

using Clock = std::chrono::steady_clock;

// Puts a terminal into single-key mode for the lifetime of the object (nothing for a pipe).
class RawKeys {
 public:
  explicit RawKeys(int fd) : fd_(fd) {
    if (fd_ >= 0 && isatty(fd_) && tcgetattr(fd_, &saved_) == 0) {
      termios raw = saved_;
      raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      active_ = tcsetattr(fd_, TCSANOW, &raw) == 0;
    }
  }
  ~RawKeys() {
    if (active_) tcsetattr(fd_, TCSANOW, &saved_);
  }
  RawKeys(const RawKeys&) = delete;
  RawKeys& operator=(const RawKeys&) = delete;

 private:
  int fd_;
  termios saved_{};
  bool active_ = false;
};

}  // namespace

int run_play(const PlayOptions& o, const Publish& publish, std::ostream& out, std::ostream& err) {
  if (!(o.speed > 0.0) || !std::isfinite(o.speed))
    throw InputError(fmt::format("--speed must be a positive number, got {}", o.speed));
  if (!(o.start >= 0.0) || !std::isfinite(o.start))
    throw InputError(fmt::format("--start must be >= 0 s, got {}", o.start));
  if (o.times < 0) throw InputError(fmt::format("--times must be >= 0, got {}", o.times));
  const ChannelFilter filter(o.channel);
  const bool keys = o.interactive || o.start_paused;
  const RawKeys raw(keys ? o.key_fd : -1);
  bool keys_open = keys && o.key_fd >= 0;
  bool paused = o.start_paused;
  bool quit = false;
  std::int64_t published = 0, pass = 0;
  if (keys) {
    fmt::print(err,
               "armlog play: keys: space = pause/resume, n = one message (while paused), "
               "q = quit{}\n",
               paused ? " (paused)" : "");
  }

  // Waits until `deadline` (or forever while paused), handling keys. Returns what to do next.
  enum class Next { kPublish, kStep, kQuit };
  Clock::time_point pause_started = Clock::now();
  auto wait_until = [&](Clock::time_point& base, Clock::time_point deadline) -> Next {
    for (;;) {
      if (quit) return Next::kQuit;
      // Keys first (without waiting), so that a key typed while messages are due is seen.
      if (keys_open) {
        pollfd p{o.key_fd, POLLIN, 0};
        if (poll(&p, 1, 0) > 0) {
          char c = 0;
          if (read(o.key_fd, &c, 1) <= 0) {
            keys_open = false;  // end of the key input: play on
            continue;
          }
          if (c == 'q') {
            quit = true;
            return Next::kQuit;
          }
          if (c == ' ') {
            paused = !paused;
            if (paused) {
              pause_started = Clock::now();
              fmt::print(err, "armlog play: paused after {} messages\n", published);
            } else {
              base += Clock::now() - pause_started;  // the schedule moves by the pause
              deadline += Clock::now() - pause_started;
              fmt::print(err, "armlog play: resumed\n");
            }
            continue;
          }
          if (c == 'n' && paused) return Next::kStep;
          continue;
        }
      }
      const auto now = Clock::now();
      if (!paused && now >= deadline) return Next::kPublish;
      if (paused && !keys_open) return Next::kQuit;  // nothing can resume it
      int timeout_ms = 100;
      if (!paused) {
        timeout_ms = std::clamp(
            static_cast<int>(
                std::ceil(std::chrono::duration<double, std::milli>(deadline - now).count())),
            0, 100);
      }
      if (keys_open) {
        pollfd p{o.key_fd, POLLIN, 0};
        poll(&p, 1, timeout_ms);
      } else if (timeout_ms > 0) {
        poll(nullptr, 0, timeout_ms);
      }
    }
  };

  ScanResult last;
  while (!quit && (o.times == 0 || pass < o.times)) {
    ++pass;
    std::optional<std::int64_t> t_first;  // [us] first event's time on the chosen clock
    std::int64_t t_prev = 0;
    Clock::time_point base = Clock::now();
    std::int64_t t_base = 0;
    bool based = false;
    last = scan_log(
        o.log, ScanOptions{o.skip_damaged, "play", !keys},
        [&](const Event& e, const Classified& c) {
          std::int64_t t = e.timestamp;
          if (o.clock == PlayClock::kUtime) t = c.header ? c.header->utime : t_prev;
          if (!t_first) t_first = t;
          t = std::max(t, t_prev);  // a clock that goes back (another sender) does not wait
          t_prev = t;
          if (static_cast<double>(t - *t_first) * 1e-6 < o.start) return true;
          if (!filter.matches(e.channel)) return true;
          if (!based) {
            based = true;
            base = Clock::now();
            t_base = t;
          }
          const auto offset =
              std::chrono::duration<double>(static_cast<double>(t - t_base) * 1e-6 / o.speed);
          const auto deadline = base + std::chrono::duration_cast<Clock::duration>(offset);
          const Next next = wait_until(base, deadline);
          if (next == Next::kQuit) return false;
          if (next == Next::kStep) {
            // Later events keep their spacing from this one.
            base = Clock::now();
            t_base = t;
            fmt::print(err, "armlog play: step: event #{} on {} (log time {} us)\n", e.index,
                       e.channel, e.timestamp);
          }
          if (!publish(e.channel, e.data.data(), e.data.size())) {
            throw InputError(fmt::format("publishing event #{} on '{}' failed; check --lcm-url",
                                         e.index, e.channel));
          }
          ++published;
          return true;
        },
        err);
    if (!last.damage.empty() && !o.skip_damaged) break;
    if (!based && !quit) {
      throw InputError(fmt::format(
          "nothing to play in '{}': no event on a channel matching --channel '{}' at or after "
          "--start {} s",
          o.log, o.channel, o.start));
    }
  }
  fmt::print(out, "armlog play: {} messages published ({} pass{}){}\n", published, pass,
             pass == 1 ? "" : "es", quit ? ", quit" : "");
  return report_damage(last, o.skip_damaged, err);
}

}  // namespace arm::armlog
