// The handlers: each route's body is decoded once into its parameter struct
// (request_params.h), then the route's work runs on that struct. A Result from decoding or
// from the core becomes the error response of its code.
#include "qp/api/handlers.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "qp/api/errors.h"
#include "qp/api/formats.h"
#include "qp/core/catalogue.h"
#include "qp/core/decompose.h"
#include "qp/core/explore.h"
#include "qp/core/quadrangulate.h"
#include "qp/core/select_pattern.h"
#include "request_params.h"

namespace qp::api {
namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;  // output keeps field order
using namespace detail;

Response render(const Quadrangulation& q, Format format, const ojson* extra_fields) {
  Response r;
  switch (format) {
    case Format::kObj:
      r.body = to_obj(q.mesh);
      r.content_type = "text/plain; charset=utf-8";
      return r;
    case Format::kSvg:
      r.body = to_svg(q);
      r.content_type = "image/svg+xml";
      return r;
    case Format::kJson:
      break;
  }
  r.body = result_json_text(q, extra_fields);
  return r;
}

Response from_error(const Error& e) {
  Response r;
  r.status = error_info(e.code).http_status;
  r.body = error_body(e);
  return r;
}

// The body decoded by a route's parser, or the error of the body or of its fields.
template <class Params>
Result<Params> decode(std::string_view body, const ApiConfig& config,
                      Result<Params> (*parse)(const json&, const ApiConfig&)) {
  auto j = parse_body(body, config);
  if (!j) return j.error();
  return parse(*j, config);
}

// The request's deadline: the transport's, shortened by the body's deadline_ms.
Deadline effective_deadline(const RequestContext& context, const std::optional<long long>& ms) {
  if (!ms) return context.deadline;
  return context.deadline.earliest(Deadline(context.received + std::chrono::milliseconds(*ms)));
}

// Threads a positions solve may use: the core's default, or at most the granted cores.
int position_threads(const RequestContext& context) {
  const int fallback = QuadrangulateOptions{}.position_threads;
  return context.cores == 0 ? fallback : std::min<int>(fallback, static_cast<int>(context.cores));
}

QuadrangulateOptions options_for(const ResultParams& p, const ApiConfig& config,
                                 const Deadline& deadline, int threads) {
  QuadrangulateOptions opts;
  opts.limits = config.limits;
  opts.boundary = p.boundary;
  opts.selection_cache = config.selection_cache.get();
  opts.deadline = deadline;
  opts.position_threads = threads;
  opts.odd_fill = p.odd_fill;
  return opts;
}

// Every alternative for the sides: the catalogue layouts, then decompositions. For N <= 6 a
// decomposition is listed only when it has strictly fewer irregular vertices than every
// single pattern; above six sides the decompositions are all there is.
Result<ojson> alternatives_list(const std::vector<int>& sides, const ApiConfig& config,
                                const Deadline& deadline) {
  const int n = static_cast<int>(sides.size());
  auto alts = list_alternatives(sides, config.limits);
  if (!alts) return alts.error();
  if (deadline.expired()) return deadline_error("the alternatives list");
  ojson list = ojson::array();
  int fewest = std::numeric_limits<int>::max();
  for (const auto& a : *alts) {
    list.push_back(alternative_json(n, a));
    fewest = std::min(fewest, a.irregular_count);
  }
  DecomposeOptions decompose_options;
  decompose_options.deadline = deadline;
  for (const auto& d : decomposition_candidates(sides, decompose_options)) {
    if (d.irregular_count < fewest) list.push_back(decomposition_alternative_json(d));
  }
  if (deadline.expired()) return deadline_error("the alternatives list");
  return list;
}

// The result body of a built mesh plus the requested extras: alternatives, and controls
// (`choice` null for a decomposition, which has none to adjust).
Response respond(const Quadrangulation& q, const ResultParams& p, const PatternChoice* choice,
                 const std::vector<Decomposition>* decomposition_alternatives,
                 const ApiConfig& config, const Deadline& deadline, Format format) {
  ojson extra = ojson::object();
  const int n = static_cast<int>(p.sides.size());
  if (p.alternatives) {
    if (decomposition_alternatives) {
      ojson list = ojson::array();
      for (const auto& d : *decomposition_alternatives)
        list.push_back(decomposition_alternative_json(d));
      extra["alternatives"] = std::move(list);
    } else {
      auto list = alternatives_list(p.sides, config, deadline);
      if (!list) return from_error(list.error());
      extra["alternatives"] = std::move(*list);
    }
  }
  if (p.controls) {
    extra["controls"] = choice
                            ? controls_json(n, *choice, controls(p.sides, *choice))
                            : ojson{{"variables", ojson::object()}, {"transfers", ojson::array()}};
  }
  if (deadline.expired()) return from_error(deadline_error("the result"));
  return render(q, format, &extra);
}

// The mesh of a checked choice and its extras.
Response respond_with_choice(const ResultParams& p, const PatternChoice& choice,
                             const ApiConfig& config, const Deadline& deadline, int threads,
                             Format format) {
  auto q = realise(p.sides, choice, options_for(p, config, deadline, threads));
  if (!q) return from_error(q.error());
  return respond(*q, p, &choice, nullptr, config, deadline, format);
}

// /v1/quadrangulate (and each batch entry): an explicit pattern, else the default selection,
// else (above six sides) the best decomposition.
Response compute_result(const ResultParams& p, const ApiConfig& config, const Deadline& deadline,
                        int threads, Format format) {
  if (deadline.expired()) return from_error(deadline_error("the queue"));
  if (p.pattern) return respond_with_choice(p, *p.pattern, config, deadline, threads, format);
  if (patterns_for(static_cast<int>(p.sides.size())).empty()) {
    DecomposeOptions decompose_options;
    decompose_options.deadline = deadline;
    auto candidates = decomposition_candidates(p.sides, decompose_options);
    if (deadline.expired()) return from_error(deadline_error("the decomposition search"));
    if (candidates.empty()) {
      return from_error(
          make_error(ErrorCode::kNoPattern, "no decomposition found for these sides", "sides"));
    }
    auto q = realise(p.sides, candidates.front(), options_for(p, config, deadline, threads));
    if (!q) return from_error(q.error());
    return respond(*q, p, nullptr, &candidates, config, deadline, format);
  }
  auto selected = select_default(p.sides, config.limits, config.selection_cache.get());
  if (!selected) return from_error(selected.error());
  return respond_with_choice(p, *selected, config, deadline, threads, format);
}

Response quadrangulate_json(const json& body, const ApiConfig& config, Format format,
                            const RequestContext& context) {
  auto p = parse_quadrangulate(body, config);
  if (!p) return from_error(p.error());
  return compute_result(*p, config, effective_deadline(context, p->deadline_ms),
                        position_threads(context), format);
}

}  // namespace

std::optional<Format> parse_format(std::string_view name) {
  if (name.empty() || name == "json") return Format::kJson;
  if (name == "obj") return Format::kObj;
  if (name == "svg") return Format::kSvg;
  return std::nullopt;
}

Response error_response(ErrorCode code, std::string message, std::string field) {
  return from_error(make_error(code, std::move(message), std::move(field)));
}

Response handle_quadrangulate(std::string_view body, const ApiConfig& config, Format format,
                              const RequestContext& context) {
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  return quadrangulate_json(*j, config, format, context);
}

Response handle_alternatives(std::string_view body, const ApiConfig& config,
                             const RequestContext& context) {
  auto p = decode(body, config, &parse_alternatives);
  if (!p) return from_error(p.error());
  auto list = alternatives_list(p->sides, config, effective_deadline(context, p->deadline_ms));
  if (!list) return from_error(list.error());
  Response r;
  r.body = dump(ojson{{"sides", p->sides}, {"alternatives", *list}});
  return r;
}

Response handle_adjust(std::string_view body, const ApiConfig& config, Format format,
                       const RequestContext& context) {
  auto p = decode(body, config, &parse_adjust);
  if (!p) return from_error(p.error());
  const ResultParams& q = p->result;
  auto next = adjust(q.sides, *q.pattern, p->variable, p->direction);
  if (!next) return from_error(next.error());
  return respond_with_choice(q, *next, config, effective_deadline(context, q.deadline_ms),
                             position_threads(context), format);
}

Response handle_transfer(std::string_view body, const ApiConfig& config, Format format,
                         const RequestContext& context) {
  auto p = decode(body, config, &parse_transfer);
  if (!p) return from_error(p.error());
  const ResultParams& q = p->result;
  auto next = transfer(q.sides, *q.pattern, p->from, p->to);
  if (!next) return from_error(next.error());
  return respond_with_choice(q, *next, config, effective_deadline(context, q.deadline_ms),
                             position_threads(context), format);
}

Response handle_batch(std::string_view body, const ApiConfig& config,
                      const RequestContext& context) {
  // The entries point into the parsed body, so it stays here (not in decode()).
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  auto p = parse_batch(*j, config);
  if (!p) return from_error(p.error());
  const json& reqs = *p->requests;
  RequestContext entry_context = context;
  entry_context.deadline = effective_deadline(context, p->deadline_ms);
  entry_context.cores = 1;  // each worker solves its entries on its own thread
  std::vector<std::string> parts(reqs.size());
  std::atomic<size_t> next{0};
  const std::function<void()> work = [&] {
    for (size_t i = next++; i < reqs.size(); i = next++) {
      const json& r = reqs[i];
      try {
        Response res =
            r.is_object()
                ? quadrangulate_json(r, config, Format::kJson, entry_context)
                : from_error(make_error(ErrorCode::kInvalidField,
                                        "requests[" + std::to_string(i) + "] must be an object",
                                        "requests[" + std::to_string(i) + "]"));
        parts[i] = std::move(res.body);
      } catch (const std::exception&) {
        // A bug, not an input error: report it for this entry without taking the batch down.
        parts[i] = error_body(make_error(ErrorCode::kInternal, "internal error"));
      }
    }
  };
  // This thread plus helpers from the shared pool: at most batch_threads, the granted cores
  // and one per entry.
  unsigned threads = std::min<unsigned>(config.batch_threads, static_cast<unsigned>(reqs.size()));
  if (context.cores > 0) threads = std::min(threads, context.cores);
  threads = std::max(1u, threads);
  if (config.workers && threads > 1) {
    config.workers->run(work, threads - 1);
  } else {
    work();
  }
  // Results are already serialised; splice them instead of re-parsing.
  size_t size = 16;
  for (const auto& part : parts) size += part.size() + 1;
  std::string out;
  out.reserve(size);
  out += "{\"results\":[";
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i) out += ',';
    out += parts[i];
  }
  out += "]}";
  Response r;
  r.body = std::move(out);
  return r;
}

Response handle_patterns() {
  static const std::string body = [] {
    ojson list = ojson::array();
    for (const auto& p : patterns()) {
      list.push_back({{"key", p.key()},
                      {"sides", p.num_sides},
                      {"id", p.id()},
                      {"variables", p.data.parameters},
                      {"columns", p.columns},
                      {"constant", p.constant},
                      {"irregular_vertices", p.irregular_count()},
                      {"default_order",
                       p.data.default_order < 0 ? ojson(nullptr) : ojson(p.data.default_order)}});
    }
    return dump(ojson{{"patterns", list}});
  }();
  Response r;
  r.body = body;
  return r;
}

}  // namespace qp::api
