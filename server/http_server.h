// The HTTP layer: the only code that knows cpp-httplib. It reads bodies with our own limit
// (Content-Length, chunked and compressed bodies alike), checks the API key, logs one line per
// request and hands plain ApiRequests to the Api.
#pragma once

#include <memory>

#include "api.h"
#include "config.h"
#include "metrics.h"

namespace mds {

class HttpServer {
 public:
  HttpServer(const ServerConfig& config, Api& api, Metrics& metrics);
  ~HttpServer();
  bool bind();      // binds host:port; false (logged) on failure
  int port() const; // the bound port (useful with --port 0)
  void listen();    // serves until stop()
  void stop();
  static std::string route_list();  // "METHOD /openapi/path" per line, every registered route

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mds
