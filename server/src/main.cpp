// quadpatch-server: the HTTP JSON service. See --help, docs/http-api.md and docs/operations.md.
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "qp/core/select/ilp.h"
#include "qp/server/config.h"
#include "qp/server/http_server.h"

int main(int argc, char** argv) {
  auto outcome = qp::server::parse_config({argv + 1, argv + argc},
                                          [](const char* name) { return std::getenv(name); });
  if (outcome.help) {
    std::cout << qp::server::usage();
    return 0;
  }
  if (!outcome.error.empty()) {
    std::cerr << "quadpatch-server: " << outcome.error << "\n\n" << qp::server::usage();
    return 2;
  }
  const auto& config = outcome.config;
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  qp::set_ilp_method(config.ilp_glpk ? qp::IlpMethod::kGlpk : qp::IlpMethod::kExact);

  // SIGTERM/SIGINT are taken by sigwait on a normal thread, which stops the server; the
  // mask is set before any thread starts so that every thread inherits it.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  qp::server::HttpServer server(config);
  const int port = server.bind();
  if (port < 0) {
    spdlog::critical("cannot listen on {}:{}", config.host, config.port);
    return 1;
  }
  std::atomic<bool> done{false};
  std::thread waiter([&] {
    // Polls so that it also ends when listen() returns on its own; no signal is ever sent.
    const timespec tick{0, 100'000'000};
    while (!done) {
      const int sig = sigtimedwait(&signals, nullptr, &tick);
      if (sig > 0) {
        spdlog::info("signal {}: draining and stopping", sig);
        server.stop();
        return;
      }
    }
  });
  spdlog::info("quadpatch-server listening on http://{}:{} ({} threads, static {})", config.host,
               port, config.threads, config.static_dir.empty() ? "off" : config.static_dir);
  const bool ok = server.listen();
  done = true;
  waiter.join();
  spdlog::info("stopped");
  return ok ? 0 : 1;
}
