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
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/choose/choose_layout.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/quadrangulate.h"
#include "qp/core/select/select_pattern.h"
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
  opts.geometry = p.geometry;
  opts.selection_cache = config.selection_cache.get();
  opts.deadline = deadline;
  opts.prefer = p.prefer;
  opts.position_threads = threads;
  opts.odd_fill = p.odd_fill;
  return opts;
}

RankOptions rank_options(const BoundarySpec& boundary, const ApiConfig& config,
                         const Deadline& deadline, Geometry geometry = Geometry::kSmooth) {
  RankOptions ro;
  ro.limits = config.limits;
  ro.boundary = boundary;
  ro.deadline = deadline;
  ro.geometry = geometry;
  return ro;
}

// Every alternative, best first (core ranked_layouts): the catalogue layouts and, for N <= 6,
// the decompositions that rank strictly better by valences; above six sides the
// decompositions. Each entry carries its layout.
ojson alternatives_json(int num_sides, const std::vector<RankedLayout>& ranked) {
  ojson list = ojson::array();
  for (const auto& r : ranked) list.push_back(ranked_alternative_json(num_sides, r));
  return list;
}

Result<ojson> alternatives_list(const std::vector<int>& sides, const BoundarySpec& boundary,
                                const ApiConfig& config, const Deadline& deadline,
                                Geometry geometry = Geometry::kSmooth) {
  auto ranked = ranked_layouts(sides, rank_options(boundary, config, deadline, geometry));
  if (!ranked) return ranked.error();
  if (deadline.expired()) return deadline_error("the alternatives list");
  return alternatives_json(static_cast<int>(sides.size()), *ranked);
}

// The result body of a built mesh plus the requested extras: alternatives (computed here
// unless `alternatives` already holds them), and controls (of the pattern, or of every
// variable of a decomposition layout).
Response respond(const Quadrangulation& q, const ResultParams& p, const ojson* alternatives,
                 const ApiConfig& config, const Deadline& deadline, Format format) {
  ojson extra = ojson::object();
  const int n = static_cast<int>(p.sides.size());
  if (p.alternatives) {
    if (alternatives) {
      extra["alternatives"] = *alternatives;
    } else {
      auto list = alternatives_list(p.sides, p.boundary, config, deadline, p.geometry);
      if (!list) return from_error(list.error());
      extra["alternatives"] = std::move(*list);
    }
  }
  if (p.controls) {
    if (q.layout.decomposed) {
      extra["controls"] = layout_controls_json(controls(p.sides, q.layout.decomposition));
    } else {
      extra["controls"] = controls_json(n, q.choice, controls(p.sides, q.choice));
    }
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
  return respond(*q, p, nullptr, config, deadline, format);
}

// The mesh of a decomposition layout (checked by the core: fields "layout...") and its extras.
Response respond_with_layout(const ResultParams& p, const DecompositionLayout& layout,
                             const ApiConfig& config, const Deadline& deadline, int threads,
                             Format format) {
  auto q =
      quadrangulate(p.sides, Layout{true, {}, layout}, options_for(p, config, deadline, threads));
  if (!q) return from_error(q.error());
  return respond(*q, p, nullptr, config, deadline, format);
}

// /v1/quadrangulate (and each batch entry): an explicit pattern or layout; else, above six
// sides or with prefer fewest_singularities, the best-ranked layout; with prefer quality the
// quality search; else the paper's default selection.
Response compute_result(const ResultParams& p, const ApiConfig& config, const Deadline& deadline,
                        int threads, Format format) {
  if (deadline.expired()) return from_error(deadline_error("the queue"));
  if (p.layout) return respond_with_layout(p, *p.layout, config, deadline, threads, format);
  if (p.pattern) return respond_with_choice(p, *p.pattern, config, deadline, threads, format);
  const int n = static_cast<int>(p.sides.size());
  if (patterns_for(n).empty() || p.prefer == Prefer::kFewestSingularities) {
    auto ranked = ranked_layouts(p.sides, rank_options(p.boundary, config, deadline, p.geometry));
    if (!ranked) return from_error(ranked.error());
    if (deadline.expired()) return from_error(deadline_error("the decomposition search"));
    if (ranked->empty()) {
      return from_error(
          make_error(ErrorCode::kNoPattern, "no layout found for these sides", "sides"));
    }
    const RankedLayout& best = ranked->front();
    const auto opts = options_for(p, config, deadline, threads);
    auto q = best.decomposition ? realise(p.sides, *best.decomposition, opts)
                                : realise(p.sides, best.layout.pattern, opts);
    if (!q) return from_error(q.error());
    const ojson list = p.alternatives ? alternatives_json(n, *ranked) : ojson();
    return respond(*q, p, p.alternatives ? &list : nullptr, config, deadline, format);
  }
  if (p.prefer == Prefer::kQuality) {
    auto chosen = quality_layout(p.sides, options_for(p, config, deadline, threads));
    if (!chosen) return from_error(chosen.error());
    return respond_with_choice(p, *chosen, config, deadline, threads, format);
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
  auto list = alternatives_list(p->sides, BoundarySpec{}, config,
                                effective_deadline(context, p->deadline_ms));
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
  const Deadline deadline = effective_deadline(context, q.deadline_ms);
  if (q.layout) {
    auto next = adjust(q.sides, *q.layout, p->variable_name, p->direction);
    if (!next) return from_error(next.error());
    return respond_with_layout(q, *next, config, deadline, position_threads(context), format);
  }
  auto next = adjust(q.sides, *q.pattern, p->variable, p->direction);
  if (!next) return from_error(next.error());
  return respond_with_choice(q, *next, config, deadline, position_threads(context), format);
}

Response handle_transfer(std::string_view body, const ApiConfig& config, Format format,
                         const RequestContext& context) {
  auto p = decode(body, config, &parse_transfer);
  if (!p) return from_error(p.error());
  const ResultParams& q = p->result;
  const Deadline deadline = effective_deadline(context, q.deadline_ms);
  if (q.layout) {
    auto next = transfer(q.sides, *q.layout, p->from_name, p->to_name);
    if (!next) return from_error(next.error());
    return respond_with_layout(q, *next, config, deadline, position_threads(context), format);
  }
  auto next = transfer(q.sides, *q.pattern, p->from, p->to);
  if (!next) return from_error(next.error());
  return respond_with_choice(q, *next, config, deadline, position_threads(context), format);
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
