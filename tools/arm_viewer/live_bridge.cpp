#include "live_bridge.hpp"

#include <fmt/format.h>

#include <chrono>
#include <utility>
#include <variant>

#include "arm/messages/node_support.hpp"
#include "message_json.hpp"
#include "session_info.hpp"

namespace arm::viewer {

using nlohmann::json;

LiveBridge::LiveBridge(lcm::LCM& lcm, std::unique_ptr<ArmGeometry> geometry,
                       LiveBridgeOptions options)
    : lcm_(lcm),
      options_(std::move(options)),
      feed_(std::move(geometry)),
      stamper_(messages::random_session_id()) {
  stamper_.auth_key = options_.auth_key;
  subscription_ = lcm_.subscribe(options_.prefix + "/.*", &LiveBridge::on_bus, this);
  if (subscription_ == nullptr)
    throw ServerError(fmt::format("cannot subscribe to {}/.*", options_.prefix));
  WebServer::Handlers handlers;
  handlers.on_open = [this](ClientId c) { on_open(c); };
  handlers.on_text = [this](ClientId c, const std::string& t) { on_text(c, t); };
  server_ = std::make_unique<WebServer>(options_.server, std::move(handlers));
  sender_ = std::thread([this] { sender_loop(); });
}

LiveBridge::~LiveBridge() {
  {
    const std::lock_guard<std::mutex> lock(stop_mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  sender_.join();
  server_.reset();  // no page command arrives after this
  lcm_.unsubscribe(subscription_);
}

std::string LiveBridge::banner() const {
  return fmt::format("arm-viewer: http://127.0.0.1:{}/ (live, {}/*, session {})", port(),
                     options_.prefix, stamper_.session());
}

std::string LiveBridge::summary_line() const {
  return fmt::format(
      "arm-viewer: {} messages shown, {} malformed; {} page commands sent, {} refused as bad "
      "input",
      feed_.ingested(), feed_.malformed(), commands_sent_.load(), input_.bad_inputs());
}

void LiveBridge::on_bus(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const std::string name = channel.substr(options_.prefix.size() + 1);
  feed_.ingest(name, rbuf->data, static_cast<int>(rbuf->data_size));
}

void LiveBridge::on_open(ClientId client) {
  json extra = {{"session", id_json(stamper_.session())}, {"bad_inputs", input_.bad_inputs()}};
  server_->send(
      client, to_text(hello_json(ViewerMode::kLive, options_.prefix, feed_.robot_description(),
                                 std::move(extra),
                                 options_.laws ? *options_.laws : controller::default_registry())));
  server_->send(client, to_text(feed_.snapshot()));
}

void LiveBridge::publish(const BusRequest& request) {
  const std::string channel = options_.prefix + "/" + request.channel_name;
  const auto state = feed_.newest_state();
  const std::lock_guard<std::mutex> lock(publish_mutex_);
  std::visit(
      [&](auto msg) {
        stamper_.stamp(msg, channel, state ? &*state : nullptr);
        if (lcm_.publish(channel, &msg) != 0)
          throw PageError(fmt::format("publishing on {} failed", channel));
      },
      request.message);
}

void LiveBridge::on_text(ClientId client, const std::string& text) {
  const auto state = feed_.newest_state();
  auto result = input_.read(text, state ? &*state : nullptr);
  if (!result.command) {
    server_->send(client, to_text(result.reply));
    return;
  }
  const PageCommand& c = *result.command;
  const auto* request = std::get_if<BusRequest>(&c.action);
  if (request == nullptr) return;  // live commands are all bus requests
  try {
    publish(*request);
  } catch (const PageError& e) {
    server_->send(
        client,
        to_text(
            {{"type", "reply"}, {"id", c.id}, {"cmd", c.cmd}, {"ok", false}, {"error", e.what()}}));
    return;
  }
  ++commands_sent_;
  server_->send(client,
                to_text(ok_reply(c, {{"request_id", request->request_id},
                                     {"channel", options_.prefix + "/" + request->channel_name},
                                     {"session", id_json(stamper_.session())}})));
}

void LiveBridge::sender_loop() {
  const auto period = std::chrono::duration<double>(options_.frame_period);
  int frames = 0;
  std::unique_lock<std::mutex> lock(stop_mutex_);
  while (!stop_cv_.wait_for(lock, period, [this] { return stop_; })) {
    lock.unlock();
    json batch = feed_.drain();
    if (++frames % 30 == 0) {  // about once a second: the bridge's own counts
      json counts = {{"type", "bridge"},
                     {"bad_inputs", input_.bad_inputs()},
                     {"malformed", feed_.malformed()},
                     {"commands_sent", commands_sent_.load()},
                     {"clients", server_->clients()}};
      if (batch.is_null()) batch = {{"type", "batch"}, {"items", json::array()}};
      batch["items"].push_back(std::move(counts));
    }
    if (!batch.is_null() && server_->clients() > 0) server_->broadcast(to_text(batch));
    lock.lock();
  }
}

}  // namespace arm::viewer
