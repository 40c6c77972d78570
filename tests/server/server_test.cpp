// A real server on a loopback port: the wire contract cpp-httplib and our adapters give.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "qp/server/http_server.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using qp::server::HttpServer;
using qp::server::ServerConfig;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Starts a server on a free loopback port in a thread; stops and joins it on scope exit.
class RunningServer {
 public:
  explicit RunningServer(ServerConfig config,
                         std::function<void(HttpServer&)> before_listen = nullptr) {
    config.host = "127.0.0.1";
    config.port = 0;
    server_ = std::make_unique<HttpServer>(std::move(config));
    if (before_listen) before_listen(*server_);
    port_ = server_->bind();
    EXPECT_GT(port_, 0);
    thread_ = std::thread([this] { server_->listen(); });
    const auto start = Clock::now();
    while (!server_->is_running() && seconds_since(start) < 5) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    EXPECT_TRUE(server_->is_running());
  }
  ~RunningServer() {
    server_->stop();
    thread_.join();
  }
  int port() const { return port_; }
  HttpServer& server() { return *server_; }
  // A client whose read timeout only ends a broken run: requests here wait for cores behind
  // other work, or compute for seconds under a sanitizer on a busy machine.
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(120, 0);
    return c;
  }

 private:
  std::unique_ptr<HttpServer> server_;
  std::thread thread_;
  int port_ = -1;
};

// A compute route that holds each request until the test opens it: a test fills cores with
// work that lasts exactly as long as it needs, instead of guessing how long real work takes
// on this machine. POST /v1/hold is admitted like the geometry routes (priced from its body's
// "sides"), so it waits for cores, holds them, and answers 200 with an empty object.
class Gate {
 public:
  void add_to(HttpServer& server) {
    server.add_route("POST", "/v1/hold", [this](const qp::api::HttpRequest&) {
      std::unique_lock lock(mutex_);
      ++entered_;
      changed_.notify_all();
      changed_.wait(lock, [this] { return open_; });
      qp::api::Response r;
      r.body = "{}";
      return r;
    });
  }
  void open() {
    std::lock_guard lock(mutex_);
    open_ = true;
    changed_.notify_all();
  }
  /// Waits until `n` requests hold their cores; false after `limit` (something is broken).
  bool wait_entered(int n, std::chrono::seconds limit = std::chrono::seconds(120)) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, limit, [&] { return entered_ >= n; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int entered_ = 0;
  bool open_ = false;
};

// Opens the gate when the scope ends, so that an early return of a failed check cannot leave
// held requests (and the threads and server waiting for them) behind.
struct OpenOnExit {
  Gate& gate;
  ~OpenOnExit() { gate.open(); }
};

// Polls `done` every few milliseconds until it holds; false after `limit`. For states the
// server reaches on its own (a request queued); the limit only ends a broken run.
bool wait_for(const std::function<bool()>& done,
              std::chrono::seconds limit = std::chrono::seconds(120)) {
  const auto start = Clock::now();
  while (!done()) {
    if (Clock::now() - start > limit) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// A raw TCP exchange, for what an HTTP client library would not send.
struct RawReply {
  std::string text;
  double seconds = 0;
  int status() const {
    if (text.rfind("HTTP/1.1 ", 0) != 0) return 0;
    return std::stoi(text.substr(9, 3));
  }
  json body() const {
    const auto pos = text.find("\r\n\r\n");
    return pos == std::string::npos ? json() : json::parse(text.substr(pos + 4), nullptr, false);
  }
};

// Sends `parts` with `pause` between them, then reads until the server closes, the reply is
// complete (Content-Length reached), or `limit` seconds pass.
RawReply raw(int port, const std::vector<std::string>& parts, double limit = 5,
             std::chrono::milliseconds pause = std::chrono::milliseconds(0)) {
  RawReply reply;
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return reply;
  }
  const auto start = Clock::now();
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i) std::this_thread::sleep_for(pause);
    ::send(fd, parts[i].data(), parts[i].size(), MSG_NOSIGNAL);
  }
  char buf[4096];
  while (seconds_since(start) < limit) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.text.append(buf, static_cast<size_t>(n));
    const auto head = reply.text.find("\r\n\r\n");
    const auto cl = reply.text.find("Content-Length: ");
    if (head != std::string::npos && cl != std::string::npos && cl < head) {
      const size_t len = std::stoul(reply.text.substr(cl + 16));
      if (reply.text.size() >= head + 4 + len) break;
    }
  }
  reply.seconds = seconds_since(start);
  ::close(fd);
  return reply;
}

// Whether a TCP connection to the port is accepted (false once the server stopped listening).
bool connects(int port) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

std::string gunzip(const std::string& data) {
  z_stream z{};
  if (inflateInit2(&z, 15 + 16) != Z_OK) return {};
  std::string out;
  char buf[65536];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
  }
  inflateEnd(&z);
  return rc == Z_STREAM_END ? out : std::string();
}

// The value of one unlabelled or labelled sample in a Prometheus text, -1 when absent.
double sample(const std::string& text, const std::string& name) {
  const std::string key = "\n" + name + " ";
  const auto pos = text.find(key);
  if (pos == std::string::npos) return -1;
  return std::stod(text.substr(pos + key.size()));
}

// One sample of the server's /metrics now (which never waits for a core), -1 when absent.
double metric(const RunningServer& s, const std::string& name) {
  auto res = s.client().Get("/metrics");
  return res ? sample(res->body, name) : -1;
}

// Requests waiting for cores in both lanes.
double queued(const RunningServer& s) {
  return metric(s, R"(qp_admission_queue_depth{lane="small"})") +
         metric(s, R"(qp_admission_queue_depth{lane="heavy"})");
}

std::string code_of(const std::string& body) {
  const json j = json::parse(body, nullptr, false);
  return j.is_discarded() || !j.contains("error") ? "" : j["error"]["code"].get<std::string>();
}

class Server : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { spdlog::set_level(spdlog::level::warn); }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("qp_server_web_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "web" / "css");
    std::ofstream(dir_ / "web" / "index.html") << "<!doctype html><title>quadpatch</title>";
    std::ofstream(dir_ / "web" / "app.js") << "export const x = 1;";
    std::ofstream(dir_ / "web" / "css" / "style.css") << "body{}";
    std::ofstream(dir_ / "web" / "logo.svg") << "<svg xmlns='http://www.w3.org/2000/svg'/>";
    std::ofstream(dir_ / "web" / "logo.png", std::ios::binary) << "\x89PNG\r\n";
    std::ofstream(dir_ / "secret.txt") << "TOP-SECRET-CONTENT";
  }
  void TearDown() override { fs::remove_all(dir_); }
  ServerConfig config() const {
    ServerConfig c;
    c.threads = 4;
    c.static_dir = (dir_ / "web").string();
    c.read_timeout = std::chrono::milliseconds(400);
    c.max_body_bytes = 64 * 1024;
    c.max_network_body_bytes = 128 * 1024;
    return c;
  }
  fs::path dir_;
};

const char* kJson = "application/json";
const std::string kChoice =
    R"("pattern":{"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":3}})";

TEST_F(Server, answers_health_with_a_request_id) {
  RunningServer s(config());
  auto res = s.client().Get("/healthz");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  const json health = json::parse(res->body);
  EXPECT_EQ(health["status"], "ok");
  EXPECT_EQ(health["limits"]["max_body_bytes"], 64 * 1024);  // the config of this fixture
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json; charset=utf-8");
  const std::string id = res->get_header_value("X-Request-Id");
  EXPECT_FALSE(id.empty());
  auto again = s.client().Get("/healthz");
  EXPECT_NE(again->get_header_value("X-Request-Id"), id);
  // A sane client id is kept; anything else is replaced.
  auto kept = s.client().Get("/healthz", {{"X-Request-Id", "trace-42.a_b"}});
  EXPECT_EQ(kept->get_header_value("X-Request-Id"), "trace-42.a_b");
  auto replaced = s.client().Get("/healthz", {{"X-Request-Id", "bad id with spaces"}});
  EXPECT_NE(replaced->get_header_value("X-Request-Id"), "bad id with spaces");
}

TEST_F(Server, every_openapi_route_answers) {
  RunningServer s(config());
  auto doc_res = s.client().Get("/openapi.json");
  ASSERT_TRUE(doc_res);
  const json doc = json::parse(doc_res->body);
  int checked = 0;
  for (const auto& [path, ops] : doc["paths"].items()) {
    for (const auto& [method, op] : ops.items()) {
      SCOPED_TRACE(method + " " + path);
      auto send = [&]() -> httplib::Result {
        if (method == "get") return s.client().Get(path.c_str());
        std::string body = R"({"sides":[8,6,4,10]})";
        if (path == "/v1/adjust") {
          body =
              R"({"sides":[8,6,4,10],)" + kChoice + R"(,"variable":"p0","direction":"increase"})";
        } else if (path == "/v1/transfer") {
          body = R"({"sides":[8,6,4,10],)" + kChoice + R"(,"from":"p0","to":"p2"})";
        } else if (path == "/v1/batch") {
          body = R"({"requests":[{"sides":[8,6,4,10]},{"sides":[3,5,2,4]}]})";
        } else if (path == "/v1/network") {
          body = R"({"vertices":[[0,0],[1,0],[1,1],[0,1]],"patches":[[0,1,2,3]],)"
                 R"("edge_length":0.25})";
        }
        return s.client().Post(path.c_str(), body, kJson);
      };
      httplib::Result res = send();
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, 200) << res->body.substr(0, 200);
      ++checked;
    }
  }
  EXPECT_GE(checked, 10);
}

TEST_F(Server, renders_results_in_three_formats) {
  RunningServer s(config());
  const std::string body = R"({"sides":[8,6,4,10]})";
  auto j = s.client().Post("/v1/quadrangulate", body, kJson);
  ASSERT_EQ(j->status, 200);
  const json result = json::parse(j->body);
  EXPECT_EQ(result["sides"], json({8, 6, 4, 10}));
  auto obj = s.client().Post("/v1/quadrangulate?format=obj", body, kJson);
  EXPECT_EQ(obj->status, 200);
  EXPECT_EQ(obj->get_header_value("Content-Type").rfind("text/plain", 0), 0u);
  EXPECT_NE(obj->body.find("\nf "), std::string::npos);
  auto svg = s.client().Post(
      "/v1/adjust?format=svg",
      R"({"sides":[8,6,4,10],)" + kChoice + R"(,"variable":"p0","direction":"increase"})", kJson);
  EXPECT_EQ(svg->status, 200);
  EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml; charset=utf-8");
  auto bad = s.client().Post("/v1/quadrangulate?format=stl", body, kJson);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(code_of(bad->body), "invalid_field");
}

TEST_F(Server, routing_errors_are_json) {
  RunningServer s(config());
  auto nf = s.client().Get("/v9/nothing");
  EXPECT_EQ(nf->status, 404);
  EXPECT_EQ(code_of(nf->body), "not_found");
  auto na = s.client().Get("/v1/quadrangulate");
  EXPECT_EQ(na->status, 405);
  EXPECT_EQ(code_of(na->body), "method_not_allowed");
  EXPECT_EQ(na->get_header_value("Allow"), "POST, OPTIONS");
  auto del = s.client().Delete("/healthz");
  EXPECT_EQ(del->status, 405);
  auto mt = s.client().Post("/v1/quadrangulate", R"({"sides":[2,2]})", "text/plain");
  EXPECT_EQ(mt->status, 415);
  EXPECT_EQ(code_of(mt->body), "unsupported_media_type");
  auto domain = s.client().Post("/v1/quadrangulate", R"({"sides":[3,5,2,3]})", kJson);
  EXPECT_EQ(domain->status, 422);
  EXPECT_EQ(code_of(domain->body), "odd_total");
  // A method cpp-httplib does not know.
  RawReply r = raw(s.port(), {"BREW /healthz HTTP/1.1\r\nHost: x\r\n\r\n"});
  EXPECT_EQ(r.status(), 405) << r.text;
  EXPECT_EQ(r.body()["error"]["code"], "method_not_allowed");
  // Garbage instead of a request line.
  RawReply g = raw(s.port(), {"\x01\x02 garbage\r\n\r\n"});
  EXPECT_TRUE(g.status() == 400 || g.status() == 405 || g.text.empty()) << g.text;
  EXPECT_LT(g.seconds, 2);
}

TEST_F(Server, oversized_bodies_get_413_before_parsing) {
  RunningServer s(config());
  const std::string big(200 * 1024, ' ');
  const auto start = Clock::now();
  auto res = s.client().Post("/v1/quadrangulate", big, kJson);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(code_of(res->body), "payload_too_large");
  EXPECT_LT(seconds_since(start), 2);
  // Declared too large: answered without sending the body at all.
  RawReply r = raw(s.port(), {"POST /v1/batch HTTP/1.1\r\nHost: x\r\nContent-Type: "
                              "application/json\r\nContent-Length: 99999999999\r\n\r\n"});
  EXPECT_EQ(r.status(), 413) << r.text;
  EXPECT_EQ(r.body()["error"]["code"], "payload_too_large");
  EXPECT_LT(r.seconds, 2);
  // Chunked framing is counted too.
  std::string chunked =
      "POST /v1/batch HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
      "Transfer-Encoding: chunked\r\n\r\n";
  std::string chunk(32 * 1024, ' ');
  char size[16];
  std::snprintf(size, sizeof size, "%zx\r\n", chunk.size());
  for (int i = 0; i < 3; ++i) chunked += size + chunk + "\r\n";
  chunked += "0\r\n\r\n";
  RawReply c = raw(s.port(), {chunked});
  EXPECT_EQ(c.status(), 413) << c.text.substr(0, 200);
  // A network body has a limit of its own: 100 KiB is read (and refused as no JSON), 200 KiB
  // is refused unparsed.
  const std::string network(100 * 1024, ' ');
  auto read = s.client().Post("/v1/network", network, kJson);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->status, 400);
  EXPECT_EQ(code_of(read->body), "malformed_json");
  auto refused = s.client().Post("/v1/network", big, kJson);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 413);
  EXPECT_EQ(code_of(refused->body), "payload_too_large");
}

// These tests tell "answered" from "waited for a timeout": the bounds are far from the
// typical times and well below the timeouts, not speed measurements.
TEST_F(Server, empty_and_bodiless_posts_are_answered_at_once) {
  ServerConfig c = config();
  c.read_timeout = std::chrono::seconds(6);
  RunningServer s(c);
  // No Content-Length and no chunking: the body is empty by definition; no waiting for it.
  RawReply r = raw(s.port(), {"POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Type: "
                              "application/json\r\n\r\n"});
  EXPECT_EQ(r.status(), 400) << r.text;
  EXPECT_EQ(r.body()["error"]["code"], "malformed_json");
  EXPECT_LT(r.seconds, 3) << "waited for a body that cannot come";
  auto empty = s.client().Post("/v1/quadrangulate", "", kJson);
  EXPECT_EQ(empty->status, 400);
  EXPECT_EQ(code_of(empty->body), "malformed_json");
}

TEST_F(Server, hostile_bodies_get_quick_4xx) {
  RunningServer s(config());
  const std::vector<std::pair<std::string, int>> cases = {
      {std::string(60000, '['), 400},
      {R"({"sides":[1e400,2]})", 400},
      {R"({"sides":[123456789012345678901234567890,2]})", 400},
      {R"({"sides":"eight"})", 400},
      {R"({"sides":[8,6,4,10],"alternatives":1})", 400},
      {R"({"sides":[100000,100000]})", 413},
      {"\xff\xfe\xfd", 400},
  };
  for (const auto& [body, status] : cases) {
    SCOPED_TRACE(body.substr(0, 40));
    const auto start = Clock::now();
    auto res = s.client().Post("/v1/quadrangulate", body, kJson);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, status) << res->body;
    EXPECT_FALSE(code_of(res->body).empty()) << res->body;
    EXPECT_LT(seconds_since(start), 2);
  }
}

TEST_F(Server, slow_clients_are_cut_off_without_blocking_others) {
  ServerConfig c = config();
  c.read_timeout = std::chrono::seconds(3);
  RunningServer s(c);
  std::thread slow_headers([&] {
    RawReply r = raw(s.port(), {"POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Ty"}, 12);
    EXPECT_LT(r.seconds, 8) << r.text;
    if (!r.text.empty()) {
      EXPECT_EQ(r.status(), 400) << r.text;
    }
  });
  std::thread slow_body([&] {
    RawReply r = raw(s.port(),
                     {"POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Type: "
                      "application/json\r\nContent-Length: 100\r\n\r\n{\"sides\":"},
                     12);
    EXPECT_EQ(r.status(), 400) << r.text;
    EXPECT_EQ(r.body()["error"]["code"], "malformed_json");
    EXPECT_GT(r.seconds, 2.5);  // held for the read timeout, not longer
    EXPECT_LT(r.seconds, 8);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto start = Clock::now();
  auto res = s.client().Get("/healthz");
  EXPECT_EQ(res->status, 200);
  EXPECT_LT(seconds_since(start), 2) << "blocked behind the slow clients";
  slow_headers.join();
  slow_body.join();
}

// A request cut short by a stalled client (in its headers or its body) leaves the stream out of
// step: the server answers 400 and ends the connection, so that nothing sent later on it is
// read as a request.
TEST_F(Server, a_request_that_cannot_be_read_ends_its_connection) {
  RunningServer s(config());  // read timeout 400 ms
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Ty", "invalid_field"},
      {"POST /v1/quadrangulate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
       "Content-Length: 100\r\n\r\n{\"sides\":",
       "malformed_json"},
  };
  for (const auto& [stalled, code] : cases) {
    SCOPED_TRACE(code);
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(s.port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::send(fd, stalled.data(), stalled.size(), MSG_NOSIGNAL);
    std::string text;
    char buf[4096];
    auto read_some = [&] {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 120'000) <= 0) return false;  // only a broken server is this slow
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) return false;
      text.append(buf, static_cast<size_t>(n));
      return true;
    };
    // The 400, read to the end of its Content-Length.
    auto complete = [&] {
      const auto head = text.find("\r\n\r\n");
      const auto cl = text.find("Content-Length: ");
      return head != std::string::npos && cl != std::string::npos && cl < head &&
             text.size() >= head + 4 + std::stoul(text.substr(cl + 16));
    };
    while (!complete() && read_some()) {
    }
    RawReply first{text, 0};
    EXPECT_EQ(first.status(), 400) << text;
    EXPECT_EQ(first.body()["error"]["code"], code) << text;
    // Then a whole request on the same connection: a closed one answers nothing.
    const size_t answered = text.size();
    const std::string again = "\r\n\r\nGET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    ::send(fd, again.data(), again.size(), MSG_NOSIGNAL);
    while (read_some()) {
    }
    ::close(fd);
    EXPECT_EQ(text.substr(answered), "") << "the connection answered after its request broke";
  }
}

TEST_F(Server, cors_is_off_by_default) {
  RunningServer s(config());
  auto res = s.client().Get("/healthz", {{"Origin", "http://evil.example"}});
  EXPECT_FALSE(res->has_header("Access-Control-Allow-Origin"));
  auto pre = s.client().Options("/v1/quadrangulate", {{"Origin", "http://evil.example"},
                                                      {"Access-Control-Request-Method", "POST"}});
  EXPECT_EQ(pre->status, 204);
  EXPECT_FALSE(pre->has_header("Access-Control-Allow-Origin"));
}

TEST_F(Server, cors_allows_configured_origins_with_preflight) {
  ServerConfig c = config();
  c.cors_origins = {"http://editor.example"};
  RunningServer s(c);
  auto pre =
      s.client().Options("/v1/quadrangulate", {{"Origin", "http://editor.example"},
                                               {"Access-Control-Request-Method", "POST"},
                                               {"Access-Control-Request-Headers", "content-type"}});
  EXPECT_EQ(pre->status, 204);
  EXPECT_EQ(pre->get_header_value("Access-Control-Allow-Origin"), "http://editor.example");
  EXPECT_NE(pre->get_header_value("Access-Control-Allow-Methods").find("POST"), std::string::npos);
  EXPECT_NE(pre->get_header_value("Access-Control-Allow-Headers").find("Content-Type"),
            std::string::npos);
  auto res = s.client().Post("/v1/quadrangulate", {{"Origin", "http://editor.example"}},
                             R"({"sides":[2,2]})", kJson);
  EXPECT_EQ(res->get_header_value("Access-Control-Allow-Origin"), "http://editor.example");
  EXPECT_EQ(res->get_header_value("Vary"), "Origin");
  auto other = s.client().Get("/healthz", {{"Origin", "http://other.example"}});
  EXPECT_FALSE(other->has_header("Access-Control-Allow-Origin"));
  // Errors carry CORS headers too, so a browser can read them.
  auto err = s.client().Get("/nope", {{"Origin", "http://editor.example"}});
  EXPECT_EQ(err->status, 404);
  EXPECT_EQ(err->get_header_value("Access-Control-Allow-Origin"), "http://editor.example");
}

TEST_F(Server, serves_static_files_with_types) {
  RunningServer s(config());
  const std::vector<std::pair<std::string, std::string>> files = {
      {"/", "text/html; charset=utf-8"},
      {"/index.html", "text/html; charset=utf-8"},
      {"/app.js", "text/javascript; charset=utf-8"},
      {"/css/style.css", "text/css; charset=utf-8"},
      {"/logo.svg", "image/svg+xml; charset=utf-8"},
      {"/logo.png", "image/png"}};
  for (const auto& [path, type] : files) {
    auto res = s.client().Get(path.c_str());
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 200) << path;
    EXPECT_EQ(res->get_header_value("Content-Type"), type) << path;
  }
  EXPECT_EQ(s.client().Get("/")->body, "<!doctype html><title>quadpatch</title>");
  EXPECT_EQ(s.client().Get("/missing.js")->status, 404);
}

TEST_F(Server, refuses_static_traversal) {
  RunningServer s(config());
  for (const char* path :
       {"/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E/secret.txt",
        "/css/%2e%2e/%2e%2e/secret.txt", "/..%2fsecret.txt", "/%2e%2e%2fsecret.txt",
        "/..%5csecret.txt", "/css/..%2f..%2fsecret.txt", "/%252e%252e/secret.txt",
        "/index.html%00.png", "/./../secret.txt", "/%ff%fe/../secret.txt"}) {
    RawReply r = raw(s.port(), {std::string("GET ") + path + " HTTP/1.1\r\nHost: x\r\n\r\n"});
    EXPECT_TRUE(r.status() == 404 || r.status() == 400) << path << "\n" << r.text;
    EXPECT_EQ(r.text.find("TOP-SECRET"), std::string::npos) << path;
  }
}

TEST_F(Server, missing_static_folder_is_a_json_404) {
  ServerConfig c = config();
  c.static_dir = (dir_ / "no-such-folder").string();
  RunningServer s(c);
  auto res = s.client().Get("/");
  EXPECT_EQ(res->status, 404);
  EXPECT_EQ(code_of(res->body), "not_found");
  EXPECT_EQ(s.client().Get("/healthz")->status, 200);
}

TEST_F(Server, metrics_count_routes_and_statuses) {
  RunningServer s(config());
  s.client().Get("/healthz");
  s.client().Get("/healthz");
  s.client().Post("/v1/quadrangulate", R"({"sides":[3,5,2,3]})", kJson);
  s.client().Get("/some/random/path");
  // cpp-httplib runs the logger (which counts) after the answer is written, and every
  // client() call is a new connection on another worker: wait until the last request is in.
  auto all_counted = [](const std::string& t) {
    return t.find(R"(route="/healthz",method="GET",status="200"} 2)") != std::string::npos &&
           t.find(R"(route="/v1/quadrangulate",method="POST",status="422"} 1)") !=
               std::string::npos &&
           t.find(R"(route="static",method="GET",status="404"} 1)") != std::string::npos;
  };
  auto m = s.client().Get("/metrics");
  for (int i = 0; i < 100 && m && !all_counted(m->body); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    m = s.client().Get("/metrics");
  }
  ASSERT_TRUE(m);
  ASSERT_EQ(m->status, 200);
  EXPECT_EQ(m->get_header_value("Content-Type").rfind("text/plain; version=0.0.4", 0), 0u);
  const std::string& t = m->body;
  EXPECT_NE(t.find(R"(qp_http_requests_total{route="/healthz",method="GET",status="200"} 2)"),
            std::string::npos)
      << t;
  EXPECT_NE(
      t.find(R"(qp_http_requests_total{route="/v1/quadrangulate",method="POST",status="422"} 1)"),
      std::string::npos);
  EXPECT_NE(t.find(R"(qp_http_requests_total{route="static",method="GET",status="404"} 1)"),
            std::string::npos);
  EXPECT_NE(t.find(R"(qp_http_request_duration_seconds_count{route="/healthz"} 2)"),
            std::string::npos);
  // The /metrics request itself is in flight while it renders.
  EXPECT_NE(t.find("qp_http_requests_in_flight 1"), std::string::npos);
  EXPECT_NE(t.find("qp_http_internal_errors_total 0"), std::string::npos);
}

TEST_F(Server, last_resort_handler_answers_500_and_counts) {
  RunningServer s(config(), [](HttpServer& server) {
    server.add_route("GET", "/boom", [](const qp::api::HttpRequest&) -> qp::api::Response {
      throw std::runtime_error("deliberate");
    });
  });
  auto res = s.client().Get("/boom");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 500);
  EXPECT_EQ(code_of(res->body), "internal");
  EXPECT_EQ(s.server().metrics().internal_errors(), 1u);
  EXPECT_EQ(s.client().Get("/healthz")->status, 200);  // still serving
}

// stop() returns only once the requests in progress are answered: one held at the gate, and a
// real batch waiting for the core it holds.
TEST_F(Server, stop_drains_requests_in_progress) {
  ServerConfig c = config();
  c.max_compute = 1;
  c.deadline = std::chrono::minutes(10);
  Gate gate;
  RunningServer s(c, [&](HttpServer& server) { gate.add_to(server); });
  json requests = json::array();
  for (int i = 0; i < 8; ++i) requests.push_back({{"sides", {40 + i % 7, 36, 44, 30 + i % 7}}});
  const std::string body = json{{"requests", requests}}.dump();
  int held_status = 0, batch_status = 0;
  size_t results = 0;
  std::atomic<bool> stopped{false};
  {
    std::vector<std::jthread> threads;
    OpenOnExit release{gate};
    threads.emplace_back([&] {
      auto res = s.client().Post("/v1/hold", R"({"sides":[8,6,4,10]})", kJson);
      held_status = res ? res->status : -1;
    });
    ASSERT_TRUE(gate.wait_entered(1));
    threads.emplace_back([&] {
      auto res = s.client().Post("/v1/batch", body, kJson);
      batch_status = res ? res->status : -1;
      if (res && res->status == 200) results = json::parse(res->body)["results"].size();
    });
    ASSERT_TRUE(wait_for([&] { return queued(s) == 1; })) << "the batch never queued";
    threads.emplace_back([&] {
      s.server().stop();  // returns once both requests are answered
      stopped = true;
    });
    ASSERT_TRUE(wait_for([&] { return !connects(s.port()); })) << "stop() did not stop listening";
    // While the gate is shut the held request cannot be answered, so a stop() that drains
    // cannot have returned, however long this took.
    EXPECT_FALSE(stopped) << "stop() returned with a request in progress";
    gate.open();
  }
  EXPECT_TRUE(stopped);
  EXPECT_EQ(held_status, 200);
  EXPECT_EQ(batch_status, 200);
  EXPECT_EQ(results, 8u);
}

// The only compute core is held and a batch waits for it: health, metrics and the editor's
// files still answer, and the batch is computed once the core is free.
TEST_F(Server, compute_limit_leaves_health_and_files_free) {
  ServerConfig c = config();
  c.max_compute = 1;
  c.deadline = std::chrono::minutes(10);  // the batch waits as long as the core is held
  Gate gate;
  RunningServer s(c, [&](HttpServer& server) { gate.add_to(server); });
  json requests = json::array();
  for (int i = 0; i < 8; ++i) requests.push_back({{"sides", {40 + i % 7, 36, 44, 30 + i % 7}}});
  const std::string body = json{{"requests", requests}}.dump();
  std::vector<int> statuses(2, 0);
  size_t results = 0;
  {
    std::vector<std::jthread> clients;
    OpenOnExit release{gate};
    clients.emplace_back([&] {
      auto res = s.client().Post("/v1/hold", R"({"sides":[8,6,4,10]})", kJson);
      statuses[0] = res ? res->status : -1;
    });
    ASSERT_TRUE(gate.wait_entered(1));
    clients.emplace_back([&] {
      auto res = s.client().Post("/v1/batch", body, kJson);
      statuses[1] = res ? res->status : -1;
      if (res && res->status == 200) results = json::parse(res->body)["results"].size();
    });
    ASSERT_TRUE(wait_for([&] { return queued(s) == 1; })) << "the batch never queued";
    EXPECT_EQ(s.client().Get("/healthz")->status, 200);
    EXPECT_EQ(s.client().Get("/")->status, 200);
    EXPECT_EQ(queued(s), 1) << "the batch did not wait for the held core";
  }
  EXPECT_EQ(statuses, (std::vector<int>{200, 200}));
  EXPECT_EQ(results, 8u);
}

TEST_F(Server, non_json_types_get_415_on_every_post_route) {
  RunningServer s(config());
  const std::vector<std::string> routes = {"/v1/quadrangulate", "/v1/alternatives", "/v1/adjust",
                                           "/v1/transfer", "/v1/batch"};
  // cpp-httplib would parse multipart bodies itself (a JSON body under a multipart type read
  // as a framing error, 400 malformed_json): the router must see them and answer 415.
  const std::vector<std::string> types = {
      "multipart/form-data; boundary=x",   "multipart/form-data", "text/plain",
      "application/x-www-form-urlencoded", "application/xml",     "text/json"};
  auto client = s.client();
  client.set_keep_alive(true);
  client.set_tcp_nodelay(true);  // else each body write waits for a delayed ACK
  for (const auto& route : routes) {
    for (const auto& type : types) {
      SCOPED_TRACE(route + " " + type);
      auto res = client.Post(route.c_str(), R"({"sides":[8,6,4,10]})", type.c_str());
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, 415);
      EXPECT_EQ(code_of(res->body), "unsupported_media_type");
    }
    // A well-formed multipart upload, as a browser form sends it.
    httplib::MultipartFormDataItems items = {{"sides", "[8,6,4,10]", "", ""},
                                             {"file", R"({"sides":[8,6,4,10]})", "p.json", kJson}};
    auto form = client.Post(route.c_str(), items);
    ASSERT_TRUE(form);
    EXPECT_EQ(form->status, 415) << route;
    EXPECT_EQ(code_of(form->body), "unsupported_media_type");
    // The body was read as bytes: the same connection goes on with the next request.
    auto next = client.Post(route == "/v1/batch" ? "/v1/quadrangulate" : route.c_str(),
                            route == "/v1/alternatives" || route == "/v1/quadrangulate"
                                ? R"({"sides":[8,6,4,10]})"
                                : R"({"sides":[3,5,2,4]})",
                            kJson);
    ASSERT_TRUE(next);
    EXPECT_NE(next->status, 415);
  }
  EXPECT_EQ(s.server().metrics().internal_errors(), 0u);
}

TEST_F(Server, limits_route_states_the_configured_limits) {
  ServerConfig c = config();
  c.api.limits.max_total = 900;
  c.api.max_batch = 12;
  c.api.max_patches = 40;
  c.api.max_quads = 9000;
  c.routes.batch_budget = 3;
  c.deadline = std::chrono::milliseconds(2500);
  RunningServer s(c);
  auto res = s.client().Get("/v1/limits");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(json::parse(res->body), json({{"max_sides", 16},
                                          {"max_total", 900},
                                          {"max_batch", 12},
                                          {"max_patches", 40},
                                          {"max_quads", 9000},
                                          {"batch_budget", 3.0},
                                          {"max_body_bytes", 64 * 1024},
                                          {"max_network_body_bytes", 128 * 1024},
                                          {"deadline_seconds", 2.5}}));
  EXPECT_EQ(json::parse(s.client().Get("/healthz")->body)["limits"], json::parse(res->body));
  EXPECT_EQ(s.client().Get("/v1/limits?format=svg")->status, 400);
}

TEST_F(Server, large_answers_are_gzipped_for_clients_that_take_gzip) {
  std::ofstream(dir_ / "web" / "big.js") << std::string(20000, 'x');
  RunningServer s(config());
  auto client = s.client();
  client.set_decompress(false);                               // see the bytes as sent
  const std::string body = R"({"sides":[100,100,100,100]})";  // 10,000 faces
  for (const char* format : {"obj", "json", "svg"}) {
    SCOPED_TRACE(format);
    const std::string path = std::string("/v1/quadrangulate?format=") + format;
    auto plain = client.Post(path.c_str(), body, kJson);
    ASSERT_TRUE(plain);
    ASSERT_EQ(plain->status, 200);
    EXPECT_FALSE(plain->has_header("Content-Encoding"));
    EXPECT_EQ(plain->get_header_value("Vary"), "Accept-Encoding");
    // What a browser sends: br first. The answer is gzip, never Brotli.
    auto packed = client.Post(path.c_str(), {{"Accept-Encoding", "br, gzip"}}, body, kJson);
    ASSERT_TRUE(packed);
    ASSERT_EQ(packed->status, 200);
    EXPECT_EQ(packed->get_header_value("Content-Encoding"), "gzip");
    EXPECT_EQ(packed->get_header_value("Content-Type"), plain->get_header_value("Content-Type"));
    EXPECT_LT(packed->body.size(), plain->body.size() / 3);
    EXPECT_EQ(gunzip(packed->body), plain->body);
    auto br_only = client.Post(path.c_str(), {{"Accept-Encoding", "br"}}, body, kJson);
    ASSERT_TRUE(br_only);
    EXPECT_FALSE(br_only->has_header("Content-Encoding"));
    EXPECT_EQ(br_only->body, plain->body);
  }
  auto obj =
      client.Post("/v1/quadrangulate?format=obj", {{"Accept-Encoding", "gzip"}}, body, kJson);
  const std::string text = gunzip(obj->body);
  size_t faces = 0;
  for (size_t pos = text.find("\nf "); pos != std::string::npos; pos = text.find("\nf ", pos + 1))
    ++faces;
  EXPECT_EQ(faces, 10000u);
  // Small answers go as they are; static files are compressed like the API's answers.
  auto small = client.Get("/healthz", {{"Accept-Encoding", "gzip"}});
  EXPECT_FALSE(small->has_header("Content-Encoding"));
  auto js = client.Get("/big.js", {{"Accept-Encoding", "gzip, deflate, br"}});
  EXPECT_EQ(js->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(gunzip(js->body), std::string(20000, 'x'));
  auto js_br = client.Get("/big.js", {{"Accept-Encoding", "br"}});
  EXPECT_FALSE(js_br->has_header("Content-Encoding"));
}

TEST_F(Server, a_request_that_gets_no_core_before_its_deadline_gets_503) {
  ServerConfig c = config();
  c.max_compute = 1;  // and so no reserve: the small request waits behind the held one
  Gate gate;
  RunningServer s(c, [&](HttpServer& server) { gate.add_to(server); });
  int held_status = 0;
  {
    std::vector<std::jthread> clients;
    OpenOnExit release{gate};
    clients.emplace_back([&] {
      auto res = s.client().Post("/v1/hold", R"({"sides":[300,300,300,300]})", kJson);
      held_status = res ? res->status : -1;
    });
    ASSERT_TRUE(gate.wait_entered(1));
    ASSERT_EQ(metric(s, R"(qp_admission_cores_in_use{lane="heavy"})"), 1);
    auto late =
        s.client().Post("/v1/quadrangulate", R"({"sides":[8,6,4,10],"deadline_ms":100})", kJson);
    ASSERT_TRUE(late);
    EXPECT_EQ(late->status, 503);
    EXPECT_EQ(code_of(late->body), "deadline_exceeded");
    ASSERT_TRUE(late->has_header("Retry-After"));
    EXPECT_GE(std::stoi(late->get_header_value("Retry-After")), 1);
  }
  EXPECT_EQ(held_status, 200);
  const std::string m = s.client().Get("/metrics")->body;
  EXPECT_EQ(sample(m, R"(qp_deadline_exceeded_total{stage="queue"})"), 1) << m;
  EXPECT_EQ(sample(m, R"(qp_admission_rejected_total{lane="small"})"), 1);
  EXPECT_EQ(sample(m, R"(qp_admission_queue_depth{lane="heavy"})"), 0);
  EXPECT_GE(sample(m, R"(qp_admission_wait_seconds_count{lane="small"})"), 1);
}

// The work stops at the deadline where the handlers check it (between stages; inside the
// decomposition search and the positions solve once those check it too): here after the
// positions of 40,000 faces, before the answer is rendered and sent.
TEST_F(Server, a_tiny_deadline_on_a_large_patch_stops_it_with_503) {
  RunningServer s(config());
  auto res = s.client().Post("/v1/quadrangulate?format=obj",
                             R"({"sides":[200,200,200,200],"deadline_ms":1})", kJson);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 503) << res->body.substr(0, 200);
  EXPECT_EQ(code_of(res->body), "deadline_exceeded");
  EXPECT_TRUE(res->has_header("Retry-After"));
  // A batch answers 200 with the error in the place of each entry that ran out of time.
  auto batch = s.client().Post(
      "/v1/batch",
      R"({"requests":[{"sides":[150,150,150,150]},{"sides":[8,6,4,10]}],"deadline_ms":1})", kJson);
  ASSERT_TRUE(batch);
  EXPECT_EQ(batch->status, 200);
  const json results = json::parse(batch->body)["results"];
  EXPECT_EQ(results[0]["error"]["code"], "deadline_exceeded");
  // The small entry may have been done within its millisecond, by another worker.
  EXPECT_TRUE(results[1].contains("mesh") || results[1]["error"]["code"] == "deadline_exceeded")
      << results[1].dump().substr(0, 200);
  const std::string m = s.client().Get("/metrics")->body;
  EXPECT_EQ(sample(m, R"(qp_deadline_exceeded_total{stage="compute"})"), 1) << m;
}

// The heavy lane's one core is held and three heavy requests wait for it: small requests still
// pass on the core reserved for them, and the heavy ones are computed once theirs is free.
TEST_F(Server, small_requests_pass_heavy_ones_waiting_for_cores) {
  ServerConfig c = config();
  c.max_compute = 2;
  c.small_reserve = 1;     // heavy requests get one core, small ones the other
  c.small_cost_us = 1000;  // (120,120,120,120) is heavy, (8,6,4,10) small
  c.threads = 16;          // a connection per HTTP worker: the heavy ones and the probes
  c.deadline = std::chrono::minutes(10);  // the heavy ones wait as long as the core is held
  Gate gate;
  RunningServer s(c, [&](HttpServer& server) { gate.add_to(server); });
  const std::string heavy_body = R"({"sides":[120,120,120,120]})";
  int held_status = 0;
  std::atomic<int> heavy_ok{0};
  {
    std::vector<std::jthread> clients;
    OpenOnExit release{gate};
    clients.emplace_back([&] {
      auto res = s.client().Post("/v1/hold", heavy_body, kJson);
      held_status = res ? res->status : -1;
    });
    ASSERT_TRUE(gate.wait_entered(1));
    EXPECT_EQ(metric(s, R"(qp_admission_cores_in_use{lane="heavy"})"), 1);
    for (int i = 0; i < 3; ++i) {
      clients.emplace_back([&] {
        auto res = s.client().Post("/v1/quadrangulate", heavy_body, kJson);
        if (res && res->status == 200) ++heavy_ok;
      });
    }
    auto heavy_queued = [&] { return metric(s, R"(qp_admission_queue_depth{lane="heavy"})"); };
    ASSERT_TRUE(wait_for([&] { return heavy_queued() == 3; })) << "the heavy ones never queued";
    for (int i = 0; i < 5; ++i) {
      auto small = s.client().Post("/v1/quadrangulate", R"({"sides":[8,6,4,10]})", kJson);
      ASSERT_TRUE(small);
      EXPECT_EQ(small->status, 200);
    }
    EXPECT_EQ(heavy_queued(), 3) << "a heavy request went before the held one";
    EXPECT_EQ(
        metric(s,
               R"(qp_http_requests_total{route="/v1/quadrangulate",method="POST",status="200"})"),
        5);
  }
  EXPECT_EQ(held_status, 200);
  EXPECT_EQ(heavy_ok.load(), 3);  // the heavy ones finish too
}

// Runs last in this file: every input above left the last-resort handler untouched except
// the deliberate /boom, which has its own server.
TEST_F(Server, no_tested_input_reaches_the_internal_handler) {
  RunningServer s(config());
  const std::vector<std::pair<std::string, std::string>> bodies = {
      {"/v1/quadrangulate", ""},
      {"/v1/quadrangulate", "{"},
      {"/v1/quadrangulate", std::string(100000, '[')},
      {"/v1/adjust", R"({"sides":[8,6,4,10],"pattern":{"id":1}})"},
      {"/v1/transfer", R"({"sides":[8,6,4,10],)" + kChoice + R"(,"from":"x","to":"x"})"},
      {"/v1/batch", R"({"requests":[1,"a",null,{},[],{"sides":[1,1]}]})"},
      {"/v1/alternatives", R"({"sides":[1000,1001]})"},
  };
  for (const auto& [path, body] : bodies) {
    auto res = s.client().Post(path.c_str(), body, kJson);
    ASSERT_TRUE(res);
    EXPECT_GE(res->status, 200);
    EXPECT_LT(res->status, 500) << path << " " << res->body;
  }
  EXPECT_EQ(s.server().metrics().internal_errors(), 0u);
}

}  // namespace

namespace {

TEST_F(Server, metrics_report_the_selection_cache) {
  ServerConfig c = config();
  c.api.selection_cache = std::make_shared<qp::SelectionCache>(8);
  RunningServer s(c);
  for (int i = 0; i < 3; ++i) {
    auto r = s.client().Post("/v1/quadrangulate", R"({"sides":[8,6,4,10]})", kJson);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
  }
  auto m = s.client().Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(m->body.find("qp_selection_cache_misses_total 1\n"), std::string::npos) << m->body;
  EXPECT_NE(m->body.find("qp_selection_cache_hits_total 2\n"), std::string::npos) << m->body;
  EXPECT_NE(m->body.find("qp_selection_cache_entries 1\n"), std::string::npos);
  EXPECT_NE(m->body.find("qp_selection_cache_capacity 8\n"), std::string::npos);

  ServerConfig off = config();
  off.api.selection_cache = nullptr;
  RunningServer s2(off);
  auto r = s2.client().Post("/v1/quadrangulate", R"({"sides":[8,6,4,10]})", kJson);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  auto m2 = s2.client().Get("/metrics");
  ASSERT_TRUE(m2);
  EXPECT_NE(m2->body.find("qp_selection_cache_capacity 0\n"), std::string::npos);
  EXPECT_NE(m2->body.find("qp_selection_cache_hits_total 0\n"), std::string::npos);
}

}  // namespace
