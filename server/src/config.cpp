#include "qp/server/config.h"

#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

namespace qp::server {
namespace {

std::optional<long long> parse_int(std::string_view text, long long lo, long long hi) {
  long long v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
    return std::nullopt;
  return v;
}

// Seconds, decimals allowed ("0.5"), between 1 ms and one hour.
std::optional<std::chrono::milliseconds> parse_seconds(const std::string& text) {
  try {
    size_t used = 0;
    const double s = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(s) || s < 0.001 || s > 3600) return std::nullopt;
    return std::chrono::milliseconds(static_cast<long long>(std::llround(s * 1000)));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

constexpr const char* kLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};

// One setting: its flag, environment variable, and how to apply a textual value.
struct Setting {
  const char* flag;
  const char* env;
  const char* help;
  // Applies the value; returns an error message or empty.
  std::string (*apply)(ServerConfig&, const std::string&);
};

// Parses an integer in [lo, hi] into `out` (any integer type the range fits); returns an
// error message or empty.
template <class T>
std::string set_int(T& out, const std::string& v, long long lo, long long hi, const char* what) {
  auto n = parse_int(v, lo, hi);
  if (!n) {
    return std::string(what) + " must be an integer between " + std::to_string(lo) + " and " +
           std::to_string(hi) + ", got '" + v + "'";
  }
  out = static_cast<T>(*n);
  return {};
}

// The same for a duration in seconds (see parse_seconds).
std::string set_seconds(std::chrono::milliseconds& out, const std::string& v, const char* what) {
  auto s = parse_seconds(v);
  if (!s) {
    return std::string(what) + " must be a number of seconds between 0.001 and 3600, got '" + v +
           "'";
  }
  out = *s;
  return {};
}

const Setting kSettings[] = {
    {"--host", "QP_HOST", "address to listen on (default 127.0.0.1)",
     [](ServerConfig& c, const std::string& v) -> std::string {
       if (v.empty()) return "host must not be empty";
       c.host = v;
       return {};
     }},
    {"--port", "PORT", "TCP port, 0 = any free port (default 8080)",
     [](ServerConfig& c, const std::string& v) { return set_int(c.port, v, 0, 65535, "port"); }},
    {"--threads", "QP_THREADS", "HTTP worker threads, one per open connection (default 128)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.threads, v, 1, 1024, "threads");
     }},
    {"--max-compute", "QP_MAX_COMPUTE",
     "cores /v1 requests compute on at once (a request takes one per thread it runs); others "
     "wait (default 4)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.max_compute, v, 1, 1024, "max-compute");
     }},
    {"--small-reserve", "QP_SMALL_RESERVE",
     "of those, cores only small requests may use (at most max-compute - 1; default 1)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.small_reserve, v, 0, 1023, "small-reserve");
     }},
    {"--small-cost", "QP_SMALL_COST",
     "expected work in microseconds up to which a request is small: it goes first and never "
     "waits behind a heavy one (default 25000)",
     [](ServerConfig& c, const std::string& v) -> std::string {
       try {
         size_t used = 0;
         const double us = std::stod(v, &used);
         if (used == v.size() && std::isfinite(us) && us >= 0 && us <= 1e12) {
           c.small_cost_us = us;
           return {};
         }
       } catch (const std::exception&) {
       }
       return "small-cost must be a number of microseconds between 0 and 1e12, got '" + v + "'";
     }},
    {"--heavy-wait", "QP_HEAVY_WAIT",
     "seconds after which a waiting heavy request goes before small ones (default 1)",
     [](ServerConfig& c, const std::string& v) {
       return set_seconds(c.heavy_wait, v, "heavy-wait");
     }},
    {"--deadline", "QP_DEADLINE",
     "seconds a /v1 request may take from its arrival, waiting included, else 503 "
     "deadline_exceeded; deadline_ms in a body may only shorten it (default 10)",
     [](ServerConfig& c, const std::string& v) { return set_seconds(c.deadline, v, "deadline"); }},
    {"--max-body-bytes", "QP_MAX_BODY_BYTES", "largest request body, else 413 (default 1048576)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.max_body_bytes, v, 64, 1LL << 30, "max-body-bytes");
     }},
    {"--max-network-body-bytes", "QP_MAX_NETWORK_BODY_BYTES",
     "largest /v1/network request body, else 413 (default 33554432)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.max_network_body_bytes, v, 64, 1LL << 31, "max-network-body-bytes");
     }},
    {"--max-total", "QP_MAX_TOTAL", "largest sum of the sides, else 413 too_large (default 2000)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.api.limits.max_total, v, 4, 1'000'000, "max-total");
     }},
    {"--max-sides", "QP_MAX_SIDES", "most sides of a patch (default 16)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.api.limits.max_sides, v, c.api.limits.min_sides, 64, "max-sides");
     }},
    {"--max-batch", "QP_MAX_BATCH", "most requests in one /v1/batch (default 256)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.api.max_batch, v, 1, 100000, "max-batch");
     }},
    {"--max-patches", "QP_MAX_PATCHES", "most patches in one /v1/network (default 20000)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.api.max_patches, v, 1, 10'000'000, "max-patches");
     }},
    {"--max-quads", "QP_MAX_QUADS",
     "most quads one /v1/network may build, estimated from its counts (default 2000000)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.api.max_quads, v, 1, 1'000'000'000, "max-quads");
     }},
    {"--cache-size", "QP_CACHE_SIZE",
     "entries of the default-selection cache, 0 turns it off (default 4096)",
     [](ServerConfig& c, const std::string& v) {
       long long n = 0;
       auto e = set_int(n, v, 0, 1 << 24, "cache-size");
       if (e.empty()) {
         c.api.selection_cache =
             n > 0 ? std::make_shared<SelectionCache>(static_cast<size_t>(n)) : nullptr;
       }
       return e;
     }},
    {"--ilp", "QP_ILP",
     "integer programs: exact (default: an exact solver first, GLPK for every program it "
     "cannot certify) or glpk (GLPK answers every one; the same answers, a slower selection)",
     [](ServerConfig& c, const std::string& v) -> std::string {
       if (v != "glpk" && v != "exact") return "ilp must be exact or glpk, got '" + v + "'";
       c.ilp_glpk = v == "glpk";
       return {};
     }},
    {"--batch-threads", "QP_BATCH_THREADS",
     "most threads computing one batch: its own and helpers from one pool of batch-threads - 1 "
     "shared by all batches (default 2)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.api.batch_threads, v, 1, 256, "batch-threads");
     }},
    {"--batch-budget", "QP_BATCH_BUDGET",
     "a batch may cost this many largest requests (cost ~ total^2; default 4)",
     [](ServerConfig& c, const std::string& v) -> std::string {
       try {
         size_t used = 0;
         const double b = std::stod(v, &used);
         if (used == v.size() && std::isfinite(b) && b >= 1 && b <= 1e6) {
           c.routes.batch_budget = b;
           return {};
         }
       } catch (const std::exception&) {
       }
       return "batch-budget must be a number between 1 and 1000000, got '" + v + "'";
     }},
    {"--read-timeout", "QP_READ_TIMEOUT",
     "seconds a client may stay silent while sending (default 5)",
     [](ServerConfig& c, const std::string& v) {
       return set_seconds(c.read_timeout, v, "read-timeout");
     }},
    {"--write-timeout", "QP_WRITE_TIMEOUT", "seconds a client may stall reading (default 5)",
     [](ServerConfig& c, const std::string& v) {
       return set_seconds(c.write_timeout, v, "write-timeout");
     }},
    {"--keep-alive-timeout", "QP_KEEP_ALIVE_TIMEOUT",
     "seconds an idle connection is kept (default 5)",
     [](ServerConfig& c, const std::string& v) {
       return set_seconds(c.keep_alive_timeout, v, "keep-alive-timeout");
     }},
    {"--keep-alive-max", "QP_KEEP_ALIVE_MAX", "requests per connection (default 100)",
     [](ServerConfig& c, const std::string& v) {
       return set_int(c.keep_alive_max, v, 1, 1'000'000, "keep-alive-max");
     }},
    {"--static-dir", "QP_STATIC_DIR", "folder served at / (default: the source tree's web/)",
     [](ServerConfig& c, const std::string& v) -> std::string {
       c.static_dir = v;
       return {};
     }},
    {"--cors-origins", "QP_CORS_ORIGINS", "comma-separated allowed origins, * = any (default none)",
     [](ServerConfig& c, const std::string& v) -> std::string {
       c.cors_origins = split_list(v);
       return {};
     }},
    {"--log-level", "SPDLOG_LEVEL",
     "trace, debug, info, warn, error, critical or off (default info)",
     [](ServerConfig& c, const std::string& v) -> std::string {
       for (const char* l : kLevels) {
         if (v == l) {
           c.log_level = v;
           return {};
         }
       }
       return "log-level must be one of trace, debug, info, warn, error, critical, off; got '" + v +
              "'";
     }},
};

}  // namespace

std::string usage() {
  std::string out =
      "usage: quadpatch-server [options]\n"
      "HTTP JSON service for pattern-based quadrangulation. Options (environment variable in\n"
      "brackets; flags win over the environment):\n";
  // Help texts are wrapped at 100 columns, continued under their first line.
  constexpr size_t kIndent = 53, kWidth = 100;
  for (const auto& s : kSettings) {
    std::string line = std::string("  ") + s.flag + " VALUE [" + s.env + "]";
    if (line.size() < kIndent - 1) line.resize(kIndent - 1, ' ');
    std::stringstream words(s.help);
    std::string word;
    bool first = true;
    while (words >> word) {
      if (!first && line.size() + 1 + word.size() > kWidth) {
        out += line + "\n";
        line = std::string(kIndent - 1, ' ');
      }
      line += " " + word;
      first = false;
    }
    out += line + "\n";
  }
  out += "  -h, --help                                         this text\n";
  return out;
}

ConfigOutcome parse_config(const std::vector<std::string>& args,
                           const std::function<const char*(const char*)>& getenv) {
  ConfigOutcome out;
#ifdef QP_WEB_DIR
  out.config.static_dir = QP_WEB_DIR;
#endif
  out.config.api.max_batch = 256;
  for (const auto& s : kSettings) {
    const char* v = getenv(s.env);
    if (v == nullptr) continue;
    std::string e = s.apply(out.config, v);
    if (!e.empty()) {
      out.error = std::string(s.env) + ": " + e;
      return out;
    }
  }
  for (size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i], value;
    if (flag == "-h" || flag == "--help") {
      out.help = true;
      return out;
    }
    const auto eq = flag.find('=');
    const bool inline_value = flag.rfind("--", 0) == 0 && eq != std::string::npos;
    if (inline_value) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    }
    const Setting* setting = nullptr;
    for (const auto& s : kSettings) {
      if (flag == s.flag) setting = &s;
    }
    if (!setting) {
      out.error = "unknown option " + args[i];
      return out;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) {
        out.error = flag + " needs a value";
        return out;
      }
      value = args[++i];
    }
    std::string e = setting->apply(out.config, value);
    if (!e.empty()) {
      out.error = flag + ": " + e;
      return out;
    }
  }
  // One pool of batch helpers for the whole server, sized by the final --batch-threads.
  out.config.api.workers = std::make_shared<api::WorkerPool>(out.config.api.batch_threads - 1);
  return out;
}

}  // namespace qp::server
