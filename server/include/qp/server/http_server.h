#pragma once
// The HTTP server: cpp-httplib adapted to qp::api's router, plus limits, timeouts, CORS,
// request ids, the access log, /metrics and the static files. cpp-httplib stays behind this
// header (its <resolv.h> must not meet Eigen).

#include <memory>

#include "qp/api/router.h"
#include "qp/server/config.h"
#include "qp/server/metrics.h"

namespace qp::server {

class HttpServer {
 public:
  explicit HttpServer(ServerConfig config);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Adds (or replaces) a route before listen(), e.g. for tests of the last-resort handler.
  void add_route(std::string method, std::string path, api::RouteHandler handler);

  /// Binds config.host:config.port (port 0 = any free port). Returns the bound port, or -1.
  int bind();
  /// Serves until stop(); returns false when it could not serve. Call after bind().
  bool listen();
  /// Stops accepting, lets the requests in progress finish, and makes listen() return.
  /// Safe from any thread, not from a signal handler.
  void stop();
  bool is_running() const;

  const Metrics& metrics() const;
  const ServerConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace qp::server
