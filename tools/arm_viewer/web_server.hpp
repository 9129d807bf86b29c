// The page's server: static files and one WebSocket endpoint (/ws) on 127.0.0.1, through
// civetweb (Debian's libcivetweb-dev). It knows nothing of the bus: text in, text out.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>

struct mg_context;
struct mg_connection;

namespace arm::viewer {

class ServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A WebSocket client of the page: an opaque handle, valid until its on_close.
using ClientId = const void*;

struct WebServerOptions {
  int port = 8080;                 ///< on 127.0.0.1; 0 = any free port (see port())
  std::filesystem::path web_root;  ///< index.html, viewer.js, ... served at /
  /// URL prefix -> directory, e.g. "/lib/three/" -> node_modules/three (the page's libraries)
  std::map<std::string, std::filesystem::path> libraries;
  std::size_t max_message_bytes = 1 << 20;  ///< larger frames close the connection
};

class WebServer {
 public:
  struct Handlers {
    std::function<void(ClientId)> on_open;                      ///< a page connected
    std::function<void(ClientId, const std::string&)> on_text;  ///< a text message from it
  };

  /// Starts listening; throws ServerError (port in use, missing web root).
  WebServer(WebServerOptions options, Handlers handlers);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] std::size_t clients() const;

  /// Sends to one client (nothing if it has gone) / to every client. Thread-safe.
  void send(ClientId client, const std::string& text);
  void broadcast(const std::string& text);

 private:
  static int on_library(mg_connection* conn, void* self);
  static int on_connect(const mg_connection* conn, void* self);
  static void on_ready(mg_connection* conn, void* self);
  static int on_data(mg_connection* conn, int flags, char* data, std::size_t size, void* self);
  static void on_close(const mg_connection* conn, void* self);

  WebServerOptions options_;
  Handlers handlers_;
  mg_context* context_ = nullptr;
  int port_ = 0;
  mutable std::mutex mutex_;  // guards clients_ and every write
  std::set<const mg_connection*> clients_;
};

}  // namespace arm::viewer
