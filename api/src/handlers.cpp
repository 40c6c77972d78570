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
#include "qp/core/solve.h"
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
                      Result<Params> (*parse)(const json&)) {
  auto j = parse_body(body, config);
  if (!j) return j.error();
  return parse(*j);
}

// The request's deadline: the transport's, shortened by the body's deadline_ms.
Deadline effective_deadline(const RequestContext& context, const std::optional<long long>& ms) {
  if (!ms) return context.deadline;
  return context.deadline.earliest(Deadline(context.received + std::chrono::milliseconds(*ms)));
}

// What every stage of the core reads: the configured limits and cache, the request's deadline,
// and the threads a positions solve may use (the core's default, at most the granted cores).
Context core_context(const ApiConfig& config, const RequestContext& context,
                     const std::optional<long long>& deadline_ms) {
  Context c;
  c.limits = config.limits;
  c.deadline = effective_deadline(context, deadline_ms);
  if (context.cores > 0) c.threads = std::min<int>(c.threads, static_cast<int>(context.cores));
  c.selection_cache = config.selection_cache.get();
  return c;
}

// Every alternative, best first, each with its layout.
ojson alternatives_json(int num_sides, const std::vector<RankedLayout>& ranked) {
  ojson list = ojson::array();
  for (const auto& r : ranked) list.push_back(ranked_alternative_json(num_sides, r));
  return list;
}

// The core request of a decoded result body.
PatchRequest patch_request(const ResultParams& p, const ApiConfig& config,
                           const RequestContext& context) {
  PatchRequest req;
  req.sides = p.sides;
  req.loop = p.loop;
  req.odd = p.odd;
  req.named_layout = p.layout;
  req.context = core_context(config, context, p.deadline_ms);
  req.context.boundary = p.boundary;
  req.context.geometry = p.geometry;
  req.prefer = p.prefer;
  req.alternatives = p.alternatives;
  req.controls = p.controls;
  return req;
}

// The result body of a solved request: the mesh plus the alternatives and controls asked for.
Response respond(const PatchSolution& s, Format format) {
  const Quadrangulation& q = s.patch;
  ojson extra = ojson::object();
  const int n = static_cast<int>(q.sides.size());
  if (s.side_singularities) {
    extra["side_singularities"] = {{"count", s.side_singularities->count}};
    if (s.side_singularities->forced) {
      extra["side_singularities"]["forced"] = *s.side_singularities->forced;
    }
  }
  if (s.corners) extra["loop"] = corner_choice_json(*s.corners, q.mesh);
  if (s.alternatives) extra["alternatives"] = alternatives_json(n, *s.alternatives);
  if (s.layout_controls) extra["controls"] = layout_controls_json(*s.layout_controls);
  if (s.pattern_controls) extra["controls"] = controls_json(n, q.choice, *s.pattern_controls);
  return render(q, format, extra.empty() ? nullptr : &extra);
}

// Solves the request of `p` and renders the answer; a choice sent as `pattern` has its
// errors named "pattern..." (the core names the explicit layout "layout...").
Response solve_and_respond(const PatchRequest& request, const ResultParams& p, Format format) {
  auto s = solve(request);
  if (s) return respond(*s, format);
  Error e = s.error();
  if (p.layout_as_pattern && e.field.rfind("layout", 0) == 0) {
    e.field = "pattern" + e.field.substr(6);
  }
  return from_error(e);
}

Response quadrangulate_json(const json& body, const ApiConfig& config, Format format,
                            const RequestContext& context) {
  auto p = parse_quadrangulate(body);
  if (!p) return from_error(p.error());
  return solve_and_respond(patch_request(*p, config, context), *p, format);
}

// The answer to one entry of a batch (already serialised): a quadrangulate body, on this
// thread; a bug is reported for this entry without taking the batch down.
std::string batch_entry(const json& entry, size_t i, const ApiConfig& config,
                        const RequestContext& context) {
  try {
    if (!entry.is_object()) {
      const std::string field = "requests[" + std::to_string(i) + "]";
      return error_body(make_error(ErrorCode::kInvalidField, field + " must be an object", field));
    }
    return quadrangulate_json(entry, config, Format::kJson, context).body;
  } catch (const std::exception&) {
    return error_body(make_error(ErrorCode::kInternal, "internal error"));
  }
}

// The batch body: the entries' answers, already serialised, spliced in order.
std::string splice_results(const std::vector<std::string>& parts) {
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
  return out;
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
  if (auto sides = plain_sides_body(body, config)) {  // the common body, read without a tree
    ResultParams p;
    p.sides = std::move(*sides);
    return solve_and_respond(patch_request(p, config, context), p, format);
  }
  auto j = parse_body(body, config);
  if (!j) return from_error(j.error());
  return quadrangulate_json(*j, config, format, context);
}

Response handle_alternatives(std::string_view body, const ApiConfig& config,
                             const RequestContext& context) {
  auto p = decode(body, config, &parse_alternatives);
  if (!p) return from_error(p.error());
  auto ranked = rank_alternatives(p->sides, core_context(config, context, p->deadline_ms));
  if (!ranked) return from_error(ranked.error());
  Response r;
  r.body =
      dump(ojson{{"sides", p->sides},
                 {"alternatives", alternatives_json(static_cast<int>(p->sides.size()), *ranked)}});
  return r;
}

Response handle_adjust(std::string_view body, const ApiConfig& config, Format format,
                       const RequestContext& context) {
  auto p = decode(body, config, &parse_adjust);
  if (!p) return from_error(p.error());
  PatchRequest req = patch_request(p->result, config, context);
  req.edit.kind = Edit::Kind::kAdjust;
  req.edit.variable = p->variable;
  req.edit.direction = p->direction;
  return solve_and_respond(req, p->result, format);
}

Response handle_transfer(std::string_view body, const ApiConfig& config, Format format,
                         const RequestContext& context) {
  auto p = decode(body, config, &parse_transfer);
  if (!p) return from_error(p.error());
  PatchRequest req = patch_request(p->result, config, context);
  req.edit.kind = Edit::Kind::kTransfer;
  req.edit.from = p->from;
  req.edit.to = p->to;
  return solve_and_respond(req, p->result, format);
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
      parts[i] = batch_entry(reqs[i], i, config, entry_context);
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
  Response r;
  r.body = splice_results(parts);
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
