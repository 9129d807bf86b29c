#include "replay_bridge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <utility>

#include "arm/messages/decode.hpp"
#include "arm_msgs/lyapunov_report_t.hpp"
#include "message_json.hpp"
#include "session_info.hpp"

namespace arm::viewer {

using nlohmann::json;

namespace {

// More events than this between two frames (a fast replay, a long step) are not streamed one
// by one: the view is rebuilt at the new time instead.
constexpr std::size_t kMaxStreamedEvents = 20000;
constexpr std::size_t kReferencesKept = 8;

}  // namespace

ReplayBridge::ReplayBridge(std::unique_ptr<LogIndex> index, std::unique_ptr<ArmGeometry> geometry,
                           ReplayBridgeOptions options)
    : index_(std::move(index)), options_(std::move(options)), feed_(std::move(geometry)) {
  clock_.t = index_->start();
  WebServer::Handlers handlers;
  handlers.on_open = [this](ClientId c) { on_open(c); };
  handlers.on_text = [this](ClientId c, const std::string& t) { on_text(c, t); };
  server_ = std::make_unique<WebServer>(options_.server, std::move(handlers));
  player_ = std::thread([this] { player_loop(); });
}

ReplayBridge::~ReplayBridge() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  player_.join();
  server_.reset();
}

std::string ReplayBridge::banner() const {
  return fmt::format(
      "arm-viewer: http://127.0.0.1:{}/ (replay of {}: {} events of {}/*, t = {:.3f} .. {:.3f} s "
      "sim{})",
      port(), index_->path(), index_->entries().size(), index_->prefix(), index_->start(),
      index_->end(),
      index_->damaged_stretches() > 0
          ? fmt::format("; {} damaged stretches skipped", index_->damaged_stretches())
          : "");
}

std::string ReplayBridge::summary_line() const {
  return fmt::format("arm-viewer: replay ended; {} page commands refused as bad input",
                     input_.bad_inputs());
}

void ReplayBridge::on_open(ClientId client) {
  json extra = {{"log", index_->path()},
                {"start", index_->start()},
                {"end", index_->end()},
                {"events", index_->entries().size()},
                {"damaged", index_->damaged_stretches()},
                {"bad_inputs", input_.bad_inputs()}};
  // What ran (the log's first event, provenance_t), for the page's header.
  if (const auto& prov = index_->of("PROVENANCE"); !prov.empty()) {
    try {
      const std::vector<std::uint8_t> bytes = index_->payload(prov.front());
      if (const auto m = messages::decode<arm_msgs::provenance_t>(bytes.data(),
                                                                  static_cast<int>(bytes.size()))) {
        extra["provenance"] = provenance_json(*m);
      }
    } catch (const LogIndexError&) {
      // unreadable now: the page goes without it
    }
  }
  server_->send(client, to_text(hello_json(ViewerMode::kReplay, index_->prefix(),
                                           feed_.robot_description(), std::move(extra))));
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    clock_.jumped = true;  // the next frame sends every page the full view
    ++clock_.version;
  }
  wake_.notify_all();
}

void ReplayBridge::on_text(ClientId client, const std::string& text) {
  auto result = input_.read(text, nullptr);
  if (!result.command) {
    server_->send(client, to_text(result.reply));
    return;
  }
  const PageCommand& c = *result.command;
  const auto* r = std::get_if<ReplayRequest>(&c.action);
  if (r == nullptr) return;
  using K = ReplayRequest::Kind;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    switch (r->kind) {
      case K::kSeek:
        clock_.t = std::clamp(r->value, index_->start(), index_->end());
        clock_.jumped = true;
        break;
      case K::kPlay:
        if (clock_.t >= index_->end()) {
          clock_.t = index_->start();
          clock_.jumped = true;
        }
        clock_.playing = true;
        break;
      case K::kPause:
        clock_.playing = false;
        break;
      case K::kSpeed:
        clock_.speed = r->value;
        break;
      case K::kStep: {
        // n states on from the newest one shown; paused there.
        const auto& states = index_->of("ARM_STATE");
        const std::size_t shown = index_->count_until(clock_.t);
        const auto next = static_cast<std::size_t>(
            std::lower_bound(states.begin(), states.end(), shown) - states.begin());
        const std::size_t target =
            std::min(next + static_cast<std::size_t>(r->value) - 1, states.size() - 1);
        clock_.t = index_->entries()[states[target]].t;
        clock_.playing = false;
        break;
      }
    }
    ++clock_.version;
  }
  wake_.notify_all();
  server_->send(client, to_text(ok_reply(c)));
}

void ReplayBridge::ingest(std::size_t entry) {
  const auto data = index_->payload(entry);
  feed_.ingest(index_->names()[static_cast<std::size_t>(index_->entries()[entry].name)],
               data.data(), static_cast<int>(data.size()));
}

json ReplayBridge::rebuild(std::size_t count) {
  feed_.clear();
  std::vector<std::size_t> picks;
  for (const char* name : {"CONTROLLER_STATUS", "PLANNER_REQUEST", "ARM_OBJECTIVE", "PLAN_STATUS",
                           "ARM_STATE", "LYAPUNOV"}) {
    if (const auto i = index_->last_of(name, count)) picks.push_back(*i);
  }
  const auto& refs = index_->of("ARM_REFERENCE");
  const auto refs_end = std::lower_bound(refs.begin(), refs.end(), count);
  for (auto it = refs_end - std::min<std::ptrdiff_t>(kReferencesKept, refs_end - refs.begin());
       it != refs_end; ++it)
    picks.push_back(*it);
  std::sort(picks.begin(), picks.end());  // in log order, as the page would have seen them
  for (const std::size_t i : picks) ingest(i);

  json items = json::array({json{{"type", "reset"}}});
  // The plots' history: evenly spaced states and reports of the last seconds before t.
  const double t = count > 0 ? index_->entries()[count - 1].t : index_->start();
  json history = {{"type", "history"}, {"states", json::array()}, {"lyapunov", json::array()}};
  for (const char* name : {"ARM_STATE", "LYAPUNOV"}) {
    const auto& list = index_->of(name);
    const auto last = std::lower_bound(list.begin(), list.end(), count);
    const auto first =
        std::lower_bound(list.begin(), last, t - options_.history,
                         [&](std::size_t i, double time) { return index_->entries()[i].t < time; });
    const auto n = static_cast<std::size_t>(last - first);
    const std::size_t samples = std::min(n, options_.history_samples);
    for (std::size_t k = 0; k < samples; ++k) {
      const std::size_t i = *(
          first + static_cast<std::ptrdiff_t>(samples == 1 ? n - 1 : k * (n - 1) / (samples - 1)));
      const auto data = index_->payload(i);
      const int size = static_cast<int>(data.size());
      if (std::string(name) == "ARM_STATE") {
        if (auto s = messages::decode<arm_msgs::arm_state_t>(data.data(), size)) {
          json j = feed_.state_sample(*s);
          j.erase("frames");
          history["states"].push_back(std::move(j));
        }
      } else if (auto l = messages::decode<arm_msgs::lyapunov_report_t>(data.data(), size)) {
        json j = lyapunov_json(*l);
        j["t"] = index_->entries()[i].t;
        history["lyapunov"].push_back(std::move(j));
      }
    }
  }
  items.push_back(std::move(history));
  json rest = feed_.drain();
  if (!rest.is_null())
    for (auto& item : rest["items"]) items.push_back(std::move(item));
  return {{"type", "batch"}, {"items", std::move(items)}};
}

json ReplayBridge::advance(std::size_t from, std::size_t to) {
  const auto last_state = index_->last_of("ARM_STATE", to);
  const auto last_report = index_->last_of("LYAPUNOV", to);
  const int state_name =
      static_cast<int>(std::find(index_->names().begin(), index_->names().end(), "ARM_STATE") -
                       index_->names().begin());
  const int report_name =
      static_cast<int>(std::find(index_->names().begin(), index_->names().end(), "LYAPUNOV") -
                       index_->names().begin());
  for (std::size_t i = from; i < to; ++i) {
    const int name = index_->entries()[i].name;
    if (name == state_name && i != last_state) continue;  // streams: only the newest
    if (name == report_name && i != last_report) continue;
    ingest(i);
  }
  return feed_.drain();
}

json ReplayBridge::clock_json(const Clock& c, std::size_t count) const {
  return {{"type", "replay"},         {"t", c.t},
          {"playing", c.playing},     {"speed", c.speed},
          {"start", index_->start()}, {"end", index_->end()},
          {"events_shown", count},    {"events", index_->entries().size()}};
}

void ReplayBridge::player_loop() {
  const auto period = std::chrono::duration<double>(options_.frame_period);
  std::size_t shown = 0;
  long version_sent = -1;
  auto last = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, period);
    if (stop_) break;
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - last).count();
    last = now;
    if (clock_.playing) {
      clock_.t += clock_.speed * wall;
      if (clock_.t >= index_->end()) {
        clock_.t = index_->end();
        clock_.playing = false;
      }
      ++clock_.version;
    }
    const Clock c = clock_;
    clock_.jumped = false;
    lock.unlock();
    const std::size_t count = index_->count_until(c.t);
    json batch;
    try {
      if (c.jumped || count < shown || count - shown > kMaxStreamedEvents) {
        batch = rebuild(count);
      } else if (count > shown) {
        batch = advance(shown, count);
      }
    } catch (const LogIndexError& e) {
      batch = {{"type", "batch"},
               {"items", json::array({{{"type", "error"}, {"error", e.what()}}})}};
    }
    shown = count;
    if (c.version != version_sent) {
      if (batch.is_null()) batch = {{"type", "batch"}, {"items", json::array()}};
      batch["items"].push_back(clock_json(c, count));
      version_sent = c.version;
    }
    if (!batch.is_null()) server_->broadcast(to_text(batch));
    lock.lock();
  }
}

}  // namespace arm::viewer
