#include "selection_schedule.hpp"

#include <algorithm>
#include <utility>

namespace arm::controller {

void SelectionSchedule::add(TimedRequest t) {
  const auto at =
      std::upper_bound(entries_.begin(), entries_.end(), t.apply_utime,
                       [](std::int64_t u, const TimedRequest& x) { return u < x.apply_utime; });
  entries_.insert(at, std::move(t));
}

std::optional<TimedRequest> SelectionSchedule::take_due(std::int64_t utime,
                                                        std::int64_t sim_utime) {
  const auto it = std::find_if(entries_.begin(), entries_.end(), [&](const TimedRequest& t) {
    return t.apply_utime <= (t.sim_clock ? sim_utime : utime);
  });
  if (it == entries_.end()) return std::nullopt;
  TimedRequest t = std::move(*it);
  entries_.erase(it);
  return t;
}

int SelectionSchedule::from_bus() const {
  return static_cast<int>(std::count_if(entries_.begin(), entries_.end(),
                                        [](const TimedRequest& t) { return t.from_bus; }));
}

}  // namespace arm::controller
