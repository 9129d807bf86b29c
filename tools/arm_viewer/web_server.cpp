#include "web_server.hpp"

#include <civetweb.h>
#include <fmt/format.h>

#include <cstring>
#include <utility>
#include <vector>

namespace arm::viewer {

namespace {

constexpr int kClose = 0, kKeepOpen = 1;

}  // namespace

WebServer::WebServer(WebServerOptions options, Handlers handlers)
    : options_(std::move(options)), handlers_(std::move(handlers)) {
  if (!std::filesystem::is_regular_file(options_.web_root / "index.html")) {
    throw ServerError(
        fmt::format("web root '{}' has no index.html (--web-root)", options_.web_root.string()));
  }
  mg_init_library(0);
  const std::string ports = fmt::format("127.0.0.1:{}", options_.port);
  const std::string root = options_.web_root.string();
  // No directory listings, no CGI or server-side scripts: files and the WebSocket only.
  const char* civet_options[] = {"listening_ports",
                                 ports.c_str(),
                                 "document_root",
                                 root.c_str(),
                                 "enable_directory_listing",
                                 "no",
                                 "cgi_pattern",
                                 "",
                                 "ssi_pattern",
                                 "",
                                 "num_threads",
                                 "8",
                                 nullptr};
  mg_callbacks callbacks{};
  context_ = mg_start(&callbacks, this, civet_options);
  if (context_ == nullptr) {
    throw ServerError(fmt::format("cannot listen on {} (port in use? try --port 0)", ports));
  }
  mg_server_port info[2]{};
  if (mg_get_server_ports(context_, 2, info) < 1) {
    mg_stop(context_);
    throw ServerError("civetweb did not report its port");
  }
  port_ = info[0].port;
  for (const auto& entry : options_.libraries)
    mg_set_request_handler(context_, entry.first.c_str(), &WebServer::on_library, this);
  mg_set_websocket_handler(context_, "/ws", &WebServer::on_connect, &WebServer::on_ready,
                           &WebServer::on_data, &WebServer::on_close, this);
}

WebServer::~WebServer() {
  if (context_ != nullptr) mg_stop(context_);
}

std::size_t WebServer::clients() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return clients_.size();
}

void WebServer::send(ClientId client, const std::string& text) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = clients_.find(static_cast<const mg_connection*>(client));
  if (it == clients_.end()) return;
  // civetweb's write takes a non-const connection; the set holds what its callbacks gave us.
  mg_websocket_write(const_cast<mg_connection*>(*it), MG_WEBSOCKET_OPCODE_TEXT, text.data(),
                     text.size());
}

void WebServer::broadcast(const std::string& text) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const mg_connection* c : clients_) {
    mg_websocket_write(const_cast<mg_connection*>(c), MG_WEBSOCKET_OPCODE_TEXT, text.data(),
                       text.size());
  }
}

// /lib/<name>/<file>: a file of one of the page's libraries; nothing outside their folders.
int WebServer::on_library(mg_connection* conn, void* self_ptr) {
  auto* self = static_cast<WebServer*>(self_ptr);
  const mg_request_info* req = mg_get_request_info(conn);
  const std::string uri = req->local_uri != nullptr ? req->local_uri : "";
  for (const auto& [prefix, dir] : self->options_.libraries) {
    if (uri.rfind(prefix, 0) != 0) continue;
    const std::string rest = uri.substr(prefix.size());
    if (rest.empty() || rest.find("..") != std::string::npos || rest.front() == '/') break;
    const std::filesystem::path file = dir / rest;
    if (!std::filesystem::is_regular_file(file)) break;
    mg_send_file(conn, file.c_str());
    return 200;
  }
  mg_send_http_error(conn, 404, "%s",
                     "not found (are the page's libraries installed? tools/setup.sh)");
  return 404;
}

int WebServer::on_connect(const mg_connection* /*conn*/, void* /*self*/) { return 0; }

void WebServer::on_ready(mg_connection* conn, void* self_ptr) {
  auto* self = static_cast<WebServer*>(self_ptr);
  {
    const std::lock_guard<std::mutex> lock(self->mutex_);
    self->clients_.insert(conn);
  }
  if (self->handlers_.on_open) self->handlers_.on_open(conn);
}

int WebServer::on_data(mg_connection* conn, int flags, char* data, std::size_t size,
                       void* self_ptr) {
  auto* self = static_cast<WebServer*>(self_ptr);
  const int opcode = flags & 0xf;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return kClose;
  if (opcode != MG_WEBSOCKET_OPCODE_TEXT) return kKeepOpen;  // pings, binary: ignored
  if (size > self->options_.max_message_bytes) return kClose;
  if (self->handlers_.on_text) self->handlers_.on_text(conn, std::string(data, size));
  return kKeepOpen;
}

void WebServer::on_close(const mg_connection* conn, void* self_ptr) {
  auto* self = static_cast<WebServer*>(self_ptr);
  const std::lock_guard<std::mutex> lock(self->mutex_);
  self->clients_.erase(conn);
}

}  // namespace arm::viewer
