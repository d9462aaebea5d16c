// The HTTP layer: the only code that knows cpp-httplib. Connections are held and request heads
// checked by the front (connection_front.h, http_framing.h); cpp-httplib parses the checked
// request and routes it. This layer reads bodies with our own limit (Content-Length, chunked and
// compressed bodies alike), checks the API key, logs one line per request and hands plain
// ApiRequests to the Api.
#pragma once

#include <chrono>
#include <memory>

#include "api.h"
#include "config.h"
#include "metrics.h"

namespace mds {

class HttpServer {
 public:
  HttpServer(const ServerConfig& config, Api& api, Metrics& metrics);
  ~HttpServer();
  bool bind();       // binds host:port; false (logged) on failure
  int port() const;  // the bound port (useful with --port 0)
  void listen();     // serves until stop()
  // Stops accepting, closes idle connections, and gives requests in progress until `deadline`.
  void stop(std::chrono::steady_clock::time_point deadline);
  static std::string route_list();  // "METHOD /openapi/path" per line, every registered route

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mds
