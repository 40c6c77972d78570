// cpp-httplib adapted to the socket-free router of qp::api. Everything HTTP-specific lives
// here: limits and timeouts, the JSON bodies of the errors cpp-httplib raises itself, CORS,
// request ids, the access log and the metrics.
#include "qp/server/http_server.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "qp/api/errors.h"
#include "qp/api/router.h"
#include "qp/server/admission.h"
#include "qp/server/compression.h"
#include "qp/server/static_files.h"

namespace qp::server {
namespace {

using Clock = std::chrono::steady_clock;

// What one request carries from the pre-routing hook to the logger. cpp-httplib serves a
// connection on one worker thread from start to end, so a thread_local is per request.
struct RequestContext {
  bool started = false;
  Clock::time_point start;
  std::string id;
  bool counted = false;  // metrics recorded (before the answer is written)
  double seconds = 0;
  std::string content_type;  // the request's, as sent (see take_headers_from_library)
  bool accepts_gzip = false;
  std::string origin;  // the request's Origin header, empty when it has none
};
thread_local RequestContext t_request;

bool valid_client_id(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (unsigned char c : id) {
    if (!std::isalnum(c) && c != '-' && c != '_' && c != '.') return false;
  }
  return true;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

bool method_takes_body(const std::string& method) {
  return method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
}

bool known_method(const std::string& method) {
  return method_takes_body(method) || method == "GET" || method == "HEAD" || method == "OPTIONS";
}

// The JSON body for a status cpp-httplib set on its own (before or instead of our router).
api::Response transport_error(int status, bool headers_read, const std::string& method) {
  switch (status) {
    case 413:
      return api::error_response(ErrorCode::kPayloadTooLarge,
                                 "the request body is over the server's byte limit");
    case 414:
      return api::error_response(ErrorCode::kInvalidField, "the request URI is too long", "uri");
    case 404:
      return api::error_response(ErrorCode::kNotFound, "no such route");
    case 400:
      if (!method.empty() && !known_method(method)) {
        return api::error_response(ErrorCode::kMethodNotAllowed, method + " is not supported");
      }
      if (headers_read) {
        return api::error_response(
            ErrorCode::kMalformedJson,
            "the request body could not be read (bad framing, or the client stalled)");
      }
      return api::error_response(ErrorCode::kInvalidField,
                                 "the request line or headers could not be read", "headers");
    default:
      break;
  }
  return api::error_response(ErrorCode::kInternal, "internal error");
}

// The backlog bind() listens with: cpp-httplib's own is 5, which a burst of new connections
// overflows (the kernel caps this at net.core.somaxconn).
constexpr int kListenBacklog = 1024;

// Whether `name` is `lower` (lower case ASCII) but for case.
bool is_header(const std::string& name, std::string_view lower) {
  if (name.size() != lower.size()) return false;
  for (size_t i = 0; i < lower.size(); ++i) {
    char c = name[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != lower[i]) return false;
  }
  return true;
}

// What the server reads of a request's headers, found in one pass over them (the first value
// of each, as get_header_value gives; every Accept-Encoding value).
struct RequestHeaders {
  std::string client_id, content_type, accept_encoding, origin;
  bool content_length = false, transfer_encoding = false;
};

// cpp-httplib acts on two request headers by itself, both against this service: it parses a
// multipart/form-data body with its own parser (a body that is no valid multipart then reads
// as a framing error, 400 malformed_json, where the route answers 415), and it compresses
// answers with Brotli at quality 11 for a client that accepts br (seconds for a large mesh).
// The server keeps both headers (RequestContext) and takes them from the library's view: the
// body is read as bytes, the router refuses the type, and compression is ours (set_body).
// The Request is a non-const local of the library's connection loop, handed to the hooks as
// const; nothing but these hooks reads the two headers. Equal names (case aside) sit next to
// each other in the library's map, so each name's entries are one range.
RequestHeaders take_headers_from_library(const httplib::Request& req) {
  auto& headers = const_cast<httplib::Headers&>(req.headers);
  RequestHeaders out;
  bool has_content_type = false, has_client_id = false, has_origin = false;
  auto type_begin = headers.end(), type_end = headers.end();
  auto encoding_begin = headers.end(), encoding_end = headers.end();
  for (auto it = headers.begin(); it != headers.end(); ++it) {
    const std::string& name = it->first;
    if (is_header(name, "content-type")) {
      if (!has_content_type) {
        out.content_type = it->second;
        has_content_type = true;
        type_begin = it;
      }
      type_end = std::next(it);
    } else if (is_header(name, "accept-encoding")) {
      if (encoding_begin == headers.end()) encoding_begin = it;
      encoding_end = std::next(it);
      out.accept_encoding += (out.accept_encoding.empty() ? "" : ",") + it->second;
    } else if (is_header(name, "x-request-id")) {
      if (!has_client_id) out.client_id = it->second;
      has_client_id = true;
    } else if (is_header(name, "origin")) {
      if (!has_origin) out.origin = it->second;
      has_origin = true;
    } else if (is_header(name, "content-length")) {
      out.content_length = true;
    } else if (is_header(name, "transfer-encoding")) {
      out.transfer_encoding = true;
    }
  }
  const bool multipart = out.content_type.rfind("multipart/form-data", 0) == 0;
  // Erased last, encoding first: the ranges are apart, and erasing one leaves the other valid.
  if (encoding_begin != headers.end()) headers.erase(encoding_begin, encoding_end);
  if (multipart) headers.erase(type_begin, type_end);
  return out;
}

}  // namespace

AdmissionConfig admission_config(const ServerConfig& c) {
  AdmissionConfig a;
  a.cores = c.max_compute;
  a.small_reserved = c.small_reserve;
  a.small_cost_us = c.small_cost_us;
  a.heavy_wait = c.heavy_wait;
  return a;
}

api::RouteLimits route_limits(const ServerConfig& c) {
  api::RouteLimits limits = c.routes;
  limits.max_body_bytes = c.max_body_bytes;
  limits.max_network_body_bytes = c.max_network_body_bytes;
  limits.deadline_seconds = std::chrono::duration<double>(c.deadline).count();
  return limits;
}

struct HttpServer::Impl {
  ServerConfig config;
  api::Router router;
  Metrics metrics;
  Admission admission;
  httplib::Server svr;
  std::string id_prefix;
  std::atomic<std::uint64_t> next_id{0};
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> in_listen{false};
  socket_t listen_socket = INVALID_SOCKET;

  explicit Impl(ServerConfig c)
      : config(std::move(c)),
        router(api::make_api_router(config.api, route_limits(config))),
        admission(admission_config(config)) {
    std::random_device rd;
    std::ostringstream prefix;
    prefix << std::hex << (rd() & 0xffffffu);
    id_prefix = prefix.str();
    add_server_routes();
    configure();
  }

  bool origin_allowed(const std::string& origin) const {
    for (const auto& o : config.cors_origins) {
      if (o == "*" || o == origin) return true;
    }
    return false;
  }
  bool any_origin() const {
    for (const auto& o : config.cors_origins) {
      if (o == "*") return true;
    }
    return false;
  }

  void add_server_routes() {
    router.add("GET", "/metrics", [this](const api::HttpRequest&) {
      api::Response r;
      r.body = metrics.render() + render_admission_metrics(admission.snapshot()) +
               render_cache_metrics(config.api.selection_cache.get());
      r.content_type = "text/plain; version=0.0.4; charset=utf-8";
      return r;
    });
    router.set_fallback([this](const api::HttpRequest& request) {
      auto file = resolve_static(config.static_dir, request.path);
      if (!file) {
        return api::error_response(ErrorCode::kNotFound, "no route or file " + request.path);
      }
      std::ifstream in(*file, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      if (!in) return api::error_response(ErrorCode::kNotFound, "cannot read " + request.path);
      api::Response r;
      r.body = text.str();
      r.content_type = content_type_for(*file);
      return r;
    });
  }

  // An answer, the Retry-After it needs (0 = none), and the cores of a compute request, held
  // until its body is compressed too.
  struct Answer {
    api::Response response;
    int retry_after = 0;
    std::optional<Admission::Ticket> cores;
  };

  // A compute request: priced, admitted in its lane within its deadline, then run.
  void compute(api::HttpRequest& request, Answer& out) {
    const api::RequestCost cost = api::request_cost(request.path, request.body, config.api);
    // The deadline runs from the request's arrival: reading the body and waiting count.
    const auto server_budget = std::chrono::duration_cast<Clock::duration>(config.deadline);
    auto budget = server_budget;
    if (cost.deadline_ms > 0 &&
        cost.deadline_ms < std::chrono::duration<double, std::milli>(budget).count()) {
      budget = std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double, std::milli>(cost.deadline_ms));
    }
    const Deadline deadline(t_request.start + budget);
    const Lane lane = admission.lane_for(cost.work_us);
    Admission::Outcome admitted = admission.acquire(lane, cost.threads, cost.work_us, deadline);
    metrics.admission_waited(lane, admitted.waited_seconds, admitted.ticket.has_value());
    if (!admitted.ticket) {
      metrics.deadline_exceeded("queue");
      out.response = api::error_response(ErrorCode::kDeadlineExceeded,
                                         deadline_error("the wait for free cores").message);
    } else {
      // The handler applies the body's deadline_ms itself (from the same arrival time) and
      // runs no more threads than the cores granted.
      request.context.received = t_request.start;
      request.context.deadline = Deadline(t_request.start + server_budget);
      request.context.cores = admitted.ticket->cores();
      const auto started = Clock::now();
      out.response = router.dispatch(request);
      // Complete answers tell how long work takes now; one stopped at its deadline took at
      // least this long (a low estimate, so it never makes refusals more eager).
      if (out.response.status == 200 || out.response.status == 503) {
        admission.observe(lane, cost.work_us,
                          std::chrono::duration<double>(Clock::now() - started).count());
      }
      out.cores.emplace(std::move(*admitted.ticket));
      if (out.response.status == 503) metrics.deadline_exceeded("compute");
    }
    if (out.response.status == 503) out.retry_after = admission.retry_after_seconds(lane);
  }

  void handle(const httplib::Request& req, httplib::Response& res, std::string_view body) {
    api::HttpRequest request;
    request.method = req.method;
    request.path = req.path;
    for (const auto& [k, v] : req.params) request.query.emplace(k, v);
    request.content_type = t_request.content_type;
    request.body = body;
    // The geometry routes are admitted (admission.h); health, metrics and files never wait.
    // Routing errors (404, 405, 415) are answered without pricing or waiting.
    Answer answer;
    if (auto early = router.precheck(request)) {
      answer.response = std::move(*early);
    } else if (req.method == "POST" && req.path.rfind("/v1/", 0) == 0) {
      compute(request, answer);
    } else {
      answer.response = router.dispatch(request);
    }
    api::Response& out = answer.response;
    res.status = out.status;
    if (out.status != 204) set_body(res, out);
    answer.cores.reset();
    if (answer.retry_after > 0) res.set_header("Retry-After", std::to_string(answer.retry_after));
    if (out.status == 405 || req.method == "OPTIONS") {
      res.set_header("Allow", join(router.allowed_methods(req.path)));
    }
    const std::string& origin = t_request.origin;
    if (req.method == "OPTIONS" && out.status == 204 && !origin.empty() && origin_allowed(origin)) {
      auto methods = router.allowed_methods(req.path);
      res.set_header("Access-Control-Allow-Methods", join(methods));
      res.set_header("Access-Control-Allow-Headers", "Content-Type, X-Request-Id");
      res.set_header("Access-Control-Max-Age", "600");
    }
  }

  static void reply(httplib::Response& res, api::Response out) {
    res.status = out.status;
    set_body(res, out);
  }

  // Answers `out` and then closes the connection: after a body that could not be read to its
  // end the stream is out of step, so nothing more may be read from it as a request.
  // cpp-httplib keeps a connection open whatever the answer's Connection header says (it reads
  // only the request's); a body written by a content provider that then reports failure makes
  // it close the connection as soon as the answer is sent.
  static void reply_and_close(httplib::Response& res, api::Response out) {
    res.status = out.status;
    res.set_header("Connection", "close");
    auto body = std::make_shared<const std::string>(std::move(out.body));
    res.set_content_provider(body->size(), out.content_type + "; charset=utf-8",
                             [body](size_t offset, size_t length, httplib::DataSink& sink) {
                               sink.write(body->data() + offset, length);
                               return false;  // the answer is out: end the connection
                             });
  }

  // The body and its Content-Type, gzip-compressed (zlib's fastest level) when it is text of
  // at least kCompressMinBytes and the client accepts gzip. cpp-httplib's own compression
  // never runs (take_headers_from_library hides Accept-Encoding from it).
  // JSON and SVG carry their (standard) charset parameter.
  // The body is moved, not copied (this cpp-httplib has no set_content for an rvalue): a
  // batch answer is about a megabyte.
  static void set_body(httplib::Response& res, api::Response& out) {
    const std::string& type = out.content_type;
    auto old = res.headers.equal_range("Content-Type");
    res.headers.erase(old.first, old.second);
    if (type == "application/json" || type == "image/svg+xml") {
      res.set_header("Content-Type", type + "; charset=utf-8");
    } else {
      res.set_header("Content-Type", type);
    }
    if (out.body.size() >= kCompressMinBytes && compressible_type(type)) {
      res.set_header("Vary", "Accept-Encoding");
      if (t_request.accepts_gzip) {
        if (auto packed = gzip(out.body, 1)) {
          res.body = std::move(*packed);
          res.set_header("Content-Encoding", "gzip");
          return;
        }
      }
    }
    res.body = std::move(out.body);
  }

  void configure() {
    const unsigned threads = config.threads;
    svr.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    svr.set_payload_max_length(std::max(config.max_body_bytes, config.max_network_body_bytes));
    // cpp-httplib sends headers and body in separate writes; with Nagle on, each answer
    // waits for the client's delayed ACK (about 40 ms on Linux).
    svr.set_tcp_nodelay(true);
    svr.set_read_timeout(config.read_timeout);
    svr.set_write_timeout(config.write_timeout);
    svr.set_keep_alive_timeout(std::max<time_t>(
        1, std::chrono::duration_cast<std::chrono::seconds>(config.keep_alive_timeout).count()));
    svr.set_keep_alive_max_count(config.keep_alive_max);
    // The listening socket: SO_REUSEADDR (restart at once after a crash) but not the library
    // default SO_REUSEPORT, which would let a second server silently share the port. The
    // socket is remembered so that bind() can lift the library's listen backlog of 5.
    svr.set_socket_options([this](socket_t sock) {
      int yes = 1;
      setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
      listen_socket = sock;
    });

    svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      t_request.started = true;
      t_request.start = Clock::now();
      RequestHeaders headers = take_headers_from_library(req);
      t_request.id = valid_client_id(headers.client_id)
                         ? std::move(headers.client_id)
                         : id_prefix + "-" + std::to_string(++next_id);
      metrics.request_started();
      t_request.content_type = std::move(headers.content_type);
      t_request.accepts_gzip = accepts_gzip(headers.accept_encoding);
      t_request.origin = std::move(headers.origin);
      // Without Content-Length or chunked framing a request has no body (RFC 9112 6.3), but
      // cpp-httplib would wait for one until the read timeout: answer it now, bodiless.
      if (method_takes_body(req.method) && !headers.content_length && !headers.transfer_encoding) {
        handle(req, res, {});
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });

    httplib::Server::Handler handler = [this](const httplib::Request& req, httplib::Response& res) {
      handle(req, res, {});
    };
    svr.Get(".*", handler);
    svr.Options(".*", handler);
    // Bodies are read here rather than by cpp-httplib so that one byte limit covers both
    // Content-Length and chunked framing (cpp-httplib answers an over-long chunked body 400).
    httplib::Server::HandlerWithContentReader body_handler =
        [this](const httplib::Request& req, httplib::Response& res,
               const httplib::ContentReader& read) {
          std::string body;
          const std::size_t limit =
              req.path == "/v1/network" ? config.max_network_body_bytes : config.max_body_bytes;
          bool too_large = req.get_header_value<std::uint64_t>("Content-Length") > limit;
          if (!too_large) {
            const bool ok = read([&](const char* data, size_t length) {
              if (body.size() + length > limit) {
                too_large = true;
                return false;
              }
              body.append(data, length);
              return true;
            });
            if (!ok && !too_large) {
              reply_and_close(res, api::error_response(ErrorCode::kMalformedJson,
                                                       "the request body could not be read (bad "
                                                       "framing, or the client stalled)"));
              return;
            }
          }
          if (too_large) {
            // The unread rest of the body must not be taken for the next request.
            res.set_header("Connection", "close");
            reply(res, api::error_response(ErrorCode::kPayloadTooLarge,
                                           "the request body is over the limit of " +
                                               std::to_string(limit) + " bytes"));
            return;
          }
          handle(req, res, body);
        };
    svr.Post(".*", body_handler);
    svr.Put(".*", body_handler);
    svr.Patch(".*", body_handler);
    svr.Delete(".*", body_handler);

    // cpp-httplib calls this for every status >= 400, ours included: only fill empty bodies.
    svr.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty() || res.content_provider_) return;
      // An answer of cpp-httplib's own: a request line, headers or framing it could not read.
      // The stream is out of step, so the connection ends with the answer.
      reply_and_close(res, transport_error(res.status, t_request.started, req.method));
    });

    // Last resort: no tested input reaches it (tests check qp_http_internal_errors_total).
    svr.set_exception_handler(
        [this](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
          std::string what = "unknown exception";
          try {
            if (ep) std::rethrow_exception(ep);
          } catch (const std::exception& e) {
            what = e.what();
          } catch (...) {
          }
          metrics.internal_error();
          spdlog::error("internal error on {} {} (id {}): {}", req.method, req.path, t_request.id,
                        what);
          api::Response out = api::error_response(ErrorCode::kInternal, "internal error");
          res.status = out.status;
          set_body(res, out);
        });

    svr.set_post_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (t_request.id.empty()) t_request.id = id_prefix + "-" + std::to_string(++next_id);
      res.set_header("X-Request-Id", t_request.id);
      // The pre-routing hook has read Origin, unless the library answered before it ran.
      const std::string origin =
          t_request.started ? t_request.origin : req.get_header_value("Origin");
      if (!origin.empty() && origin_allowed(origin)) {
        res.set_header("Access-Control-Allow-Origin", any_origin() ? "*" : origin);
        if (!any_origin()) res.set_header("Vary", "Origin");
        res.set_header("Access-Control-Expose-Headers", "X-Request-Id");
      }
      // Count here, before the answer is written, so that a client that has its answer
      // finds it in /metrics (the logger runs only after the write).
      count(req, res);
    });

    svr.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
      count(req, res);
      const std::string id = t_request.id.empty() ? "-" : t_request.id;
      spdlog::info("{} {} {} {:.3f}ms id={} remote={}", req.method, req.path, res.status,
                   t_request.seconds * 1e3, id, req.remote_addr);
      t_request = RequestContext{};
    });
  }

  // Records the request in the metrics once (latency up to now).
  void count(const httplib::Request& req, const httplib::Response& res) {
    if (t_request.counted) return;
    t_request.counted = true;
    t_request.seconds = t_request.started
                            ? std::chrono::duration<double>(Clock::now() - t_request.start).count()
                            : 0.0;
    metrics.request_finished(router.label(req.method, req.path), req.method, res.status,
                             t_request.seconds, t_request.started);
  }
};

HttpServer::HttpServer(ServerConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}

HttpServer::~HttpServer() { stop(); }

void HttpServer::add_route(std::string method, std::string path, api::RouteHandler handler) {
  impl_->router.add(std::move(method), std::move(path), std::move(handler));
}

int HttpServer::bind() {
  auto& c = impl_->config;
  const int port = c.port == 0 ? impl_->svr.bind_to_any_port(c.host)
                               : (impl_->svr.bind_to_port(c.host, c.port) ? c.port : -1);
  // cpp-httplib listens with a backlog of 5: a burst of new connections (clients opening
  // their pools, keep-alive connections recycled under load) overflows it and the dropped
  // handshakes are retried by the clients a second later. Listening again on the bound
  // socket only raises the backlog (the kernel caps it at net.core.somaxconn).
  if (port >= 0 && impl_->listen_socket != INVALID_SOCKET) {
    ::listen(impl_->listen_socket, kListenBacklog);
  }
  return port;
}

bool HttpServer::listen() {
  impl_->in_listen = true;
  if (impl_->stop_requested) {
    impl_->in_listen = false;
    return true;
  }
  const bool ok = impl_->svr.listen_after_bind();
  impl_->in_listen = false;
  return ok;
}

void HttpServer::stop() {
  impl_->stop_requested = true;
  // listen() may not have started its accept loop yet; keep asking until it has returned.
  while (impl_->in_listen) {
    impl_->svr.stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

bool HttpServer::is_running() const { return impl_->svr.is_running(); }
const Metrics& HttpServer::metrics() const { return impl_->metrics; }
const ServerConfig& HttpServer::config() const { return impl_->config; }

}  // namespace qp::server
