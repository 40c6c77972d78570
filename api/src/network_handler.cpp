// POST /v1/network: a patch network's JSON in, one welded mesh (JSON or OBJ) out. Decoding
// builds a NetworkRequest field by field (a typed error names the first bad field); the
// answer is written straight into one string (the mesh of a large network is megabytes).
#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "qp/api/errors.h"
#include "qp/api/formats.h"
#include "qp/api/handlers.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/network/network.h"
#include "request_params.h"

namespace qp::api {
namespace {

using nlohmann::json;

Error field_error(const std::string& field, const std::string& what) {
  return make_error(ErrorCode::kInvalidField, field + " " + what, field);
}

std::string indexed(const std::string& name, std::size_t i) {
  return name + "[" + std::to_string(i) + "]";
}

Result<long long> read_integer(const json& v, const std::string& field) {
  if (v.is_number_unsigned()) {
    if (v.get<unsigned long long>() > static_cast<unsigned long long>(1LL << 40)) {
      return field_error(field, "is out of range");
    }
    return static_cast<long long>(v.get<unsigned long long>());
  }
  if (v.is_number_integer()) {
    const long long x = v.get<long long>();
    if (x < -(1LL << 40)) return field_error(field, "is out of range");
    return x;
  }
  return field_error(field, "must be an integer");
}

Result<double> read_number(const json& v, const std::string& field) {
  if (!v.is_number()) return field_error(field, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) return field_error(field, "must be finite");
  return x;
}

Result<Vec3> read_point(const json& v, const std::string& field) {
  if (!v.is_array() || v.size() < 2 || v.size() > 3) {
    return field_error(field, "must be [x, y] or [x, y, z]");
  }
  Vec3 p{0, 0, 0};
  for (std::size_t d = 0; d < v.size(); ++d) {
    if (!v[d].is_number()) return field_error(field, "must hold numbers");
    p[d] = v[d].get<double>();
    if (!std::isfinite(p[d])) return field_error(field, "must hold finite numbers");
  }
  return p;
}

Result<std::vector<int>> read_indices(const json& v, const std::string& field) {
  if (!v.is_array()) return field_error(field, "must be an array of vertex indices");
  std::vector<int> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    auto x = read_integer(v[i], indexed(field, i));
    if (!x) return x.error();
    if (*x < -1 || *x > std::numeric_limits<int>::max()) {
      return field_error(indexed(field, i), "is out of range");
    }
    out.push_back(static_cast<int>(*x));
  }
  return out;
}

std::optional<Error> only_fields(const json& obj, std::initializer_list<const char*> allowed,
                                 const std::string& where) {
  for (const auto& item : obj.items()) {
    if (std::none_of(allowed.begin(), allowed.end(),
                     [&](const char* a) { return item.key() == a; })) {
      const std::string name = where.empty() ? item.key() : where + "." + item.key();
      return make_error(ErrorCode::kInvalidField, "unknown field " + name, name);
    }
  }
  return std::nullopt;
}

const json* find(const json& obj, const char* name) {
  auto it = obj.find(name);
  return it == obj.end() || it->is_null() ? nullptr : &*it;
}

// [{"ends": [a, b] | "curve": i, "count": n}, ...] for fixed and previous.
std::optional<Error> read_counts(const json& body, const char* name, std::vector<CurveCount>& out) {
  const json* v = find(body, name);
  if (!v) return std::nullopt;
  if (!v->is_array()) return field_error(name, "must be an array of {ends, count}");
  for (std::size_t i = 0; i < v->size(); ++i) {
    const json& e = (*v)[i];
    const std::string field = indexed(name, i);
    if (!e.is_object()) return field_error(field, "must be {\"ends\": [a, b], \"count\": n}");
    if (auto err = only_fields(e, {"ends", "curve", "count", "target", "patches", "first_vertex"},
                               field)) {
      return err;
    }
    CurveCount cc;
    if (const json* c = find(e, "curve")) {
      auto x = read_integer(*c, field + ".curve");
      if (!x) return x.error();
      if (*x < 0 || *x > std::numeric_limits<int>::max())
        return field_error(field + ".curve", "must be a curve index");
      cc.curve = static_cast<int>(*x);
    } else {
      const json* ends = find(e, "ends");
      if (!ends) return field_error(field + ".ends", "is required (or curve)");
      auto list = read_indices(*ends, field + ".ends");
      if (!list) return list.error();
      if (list->size() != 2) return field_error(field + ".ends", "must be two vertex indices");
      cc.ends = {(*list)[0], (*list)[1]};
    }
    const json* count = find(e, "count");
    if (!count) return field_error(field + ".count", "is required");
    auto n = read_integer(*count, field + ".count");
    if (!n) return n.error();
    if (*n < 1) return field_error(field + ".count", "must be at least 1");
    if (*n > std::numeric_limits<int>::max())
      return field_error(field + ".count", "is out of range");
    cc.count = static_cast<int>(*n);
    out.push_back(cc);
  }
  return std::nullopt;
}

struct NetworkParams {
  NetworkRequest request;
  std::optional<long long> deadline_ms;
};

// vertices: required, [x, y(, z)] points.
std::optional<Error> read_vertices(const json& body, NetworkRequest& r) {
  const json* vertices = find(body, "vertices");
  if (!vertices || !vertices->is_array()) {
    return field_error("vertices", "is required: an array of [x, y, z] points");
  }
  r.vertices.reserve(vertices->size());
  for (std::size_t i = 0; i < vertices->size(); ++i) {
    auto p = read_point((*vertices)[i], indexed("vertices", i));
    if (!p) return p.error();
    r.vertices.push_back(*p);
  }
  return std::nullopt;
}

// One patch: its corner list, or {"corners": [...], "curves": [...]} naming the curves of its
// sides (parallel curves). `named` tells whether the patch names its curves, `curves` holds
// the names.
std::optional<Error> read_patch(const json& p, const std::string& field, NetworkRequest& r,
                                bool& named, std::vector<int>& curves) {
  if (!p.is_object()) {
    auto list = read_indices(p, field);
    if (!list) return list.error();
    r.patches.push_back(std::move(*list));
    return std::nullopt;
  }
  if (auto err = only_fields(p, {"corners", "curves"}, field)) return *err;
  const json* corners = find(p, "corners");
  if (!corners) return field_error(field + ".corners", "is required");
  auto list = read_indices(*corners, field + ".corners");
  if (!list) return list.error();
  r.patches.push_back(std::move(*list));
  if (const json* c = find(p, "curves")) {
    auto n = read_indices(*c, field + ".curves");
    if (!n) return n.error();
    curves = std::move(*n);
    named = true;
  }
  return std::nullopt;
}

// patches: required, at most `max_patches`; the patches' named curves when any patch names
// them (-1 for a side by its ends).
std::optional<Error> read_patches(const json& body, int max_patches, NetworkRequest& r) {
  const json* patches = find(body, "patches");
  if (!patches || !patches->is_array()) {
    return field_error("patches", "is required: an array of patches (corner index lists)");
  }
  if (patches->size() > static_cast<std::size_t>(max_patches)) {
    return make_error(ErrorCode::kTooLarge,
                      "the network has " + std::to_string(patches->size()) +
                          " patches; the limit is " + std::to_string(max_patches),
                      "patches");
  }
  r.patches.reserve(patches->size());
  bool named_curves = false;
  std::vector<std::vector<int>> patch_curves;
  for (std::size_t i = 0; i < patches->size(); ++i) {
    std::vector<int> names;
    if (auto err = read_patch((*patches)[i], indexed("patches", i), r, named_curves, names)) {
      return err;
    }
    if (names.empty()) names.assign(r.patches.back().size(), -1);
    patch_curves.push_back(std::move(names));
  }
  if (named_curves) r.patch_curves = std::move(patch_curves);
  return std::nullopt;
}

// One curve that is not straight: {"ends": [a, b], "points": [...]}.
Result<NetworkCurve> read_curve(const json& c, const std::string& field) {
  if (!c.is_object()) return field_error(field, "must be {\"ends\": [a, b], \"points\": [...]}");
  if (auto err = only_fields(c, {"ends", "points"}, field)) return *err;
  const json* ends = find(c, "ends");
  if (!ends) return field_error(field + ".ends", "is required");
  auto list = read_indices(*ends, field + ".ends");
  if (!list) return list.error();
  if (list->size() != 2) return field_error(field + ".ends", "must be two vertex indices");
  NetworkCurve curve;
  curve.ends = {(*list)[0], (*list)[1]};
  if (const json* pts = find(c, "points")) {
    if (!pts->is_array()) return field_error(field + ".points", "must be an array of points");
    for (std::size_t k = 0; k < pts->size(); ++k) {
      auto q = read_point((*pts)[k], indexed(field + ".points", k));
      if (!q) return q.error();
      curve.points.push_back(*q);
    }
  }
  return curve;
}

// curves: optional, the polylines of the curves that are not straight.
std::optional<Error> read_curves(const json& body, NetworkRequest& r) {
  const json* curves = find(body, "curves");
  if (!curves) return std::nullopt;
  if (!curves->is_array()) return field_error("curves", "must be an array of {ends, points}");
  for (std::size_t i = 0; i < curves->size(); ++i) {
    auto curve = read_curve((*curves)[i], indexed("curves", i));
    if (!curve) return curve.error();
    r.curves.push_back(std::move(*curve));
  }
  return std::nullopt;
}

// edge_length: required, > 0.
std::optional<Error> read_edge_length(const json& body, NetworkRequest& r) {
  const json* edge_length = find(body, "edge_length");
  if (!edge_length) return field_error("edge_length", "is required: the target length of an edge");
  auto el = read_number(*edge_length, "edge_length");
  if (!el) return el.error();
  if (*el <= 0) return field_error("edge_length", "must be positive");
  r.edge_length = *el;
  return std::nullopt;
}

// regularity: optional, the weight of the counts' regularity term, 0 to 1000.
std::optional<Error> read_regularity(const json& body, NetworkRequest& r) {
  const json* reg = find(body, "regularity");
  if (!reg) return std::nullopt;
  auto w = read_number(*reg, "regularity");
  if (!w) return w.error();
  if (*w < 0 || *w > 1000) return field_error("regularity", "must be between 0 and 1000");
  r.regularity = *w;
  return std::nullopt;
}

// geometry and prefer: optional, how every patch is filled.
std::optional<Error> read_patch_options(const json& body, NetworkRequest& r) {
  if (const json* g = find(body, "geometry")) {
    if (!g->is_string() || (*g != "smooth" && *g != "laplacian"))
      return field_error("geometry", "must be \"smooth\" or \"laplacian\"");
    r.context.geometry = *g == "laplacian" ? Geometry::kLaplacian : Geometry::kSmooth;
  }
  if (const json* pr = find(body, "prefer")) {
    if (!pr->is_string() || (*pr != "paper" && *pr != "fewest_singularities" && *pr != "quality")) {
      return field_error("prefer", "must be \"paper\", \"fewest_singularities\" or \"quality\"");
    }
    r.prefer = *pr == "paper"                  ? Prefer::kPaper
               : *pr == "fewest_singularities" ? Prefer::kFewestSingularities
                                               : Prefer::kQuality;
  }
  return std::nullopt;
}

// deadline_ms and fill: optional, when the answer is due and whether it holds the mesh.
std::optional<Error> read_answer_options(const json& body, NetworkParams& out) {
  if (const json* d = find(body, "deadline_ms")) {
    auto ms = read_integer(*d, "deadline_ms");
    if (!ms) return ms.error();
    if (*ms < 1) return field_error("deadline_ms", "must be a positive number of milliseconds");
    out.deadline_ms = *ms;
  }
  if (const json* f = find(body, "fill")) {
    if (!f->is_boolean()) return field_error("fill", "must be true or false");
    out.request.fill = f->get<bool>();
  }
  return std::nullopt;
}

// The request's fields in a fixed order, so the first bad one is the one named.
Result<NetworkParams> parse_network(const json& body, const ApiConfig& config) {
  NetworkParams out;
  NetworkRequest& r = out.request;
  if (auto err = only_fields(body,
                             {"vertices", "patches", "curves", "edge_length", "fixed", "previous",
                              "regularity", "geometry", "prefer", "deadline_ms", "fill"},
                             "")) {
    return *err;
  }
  if (auto err = read_vertices(body, r)) return *err;
  if (auto err = read_patches(body, config.max_patches, r)) return *err;
  if (auto err = read_curves(body, r)) return *err;
  if (auto err = read_edge_length(body, r)) return *err;
  if (auto err = read_counts(body, "fixed", r.fixed)) return *err;
  if (auto err = read_counts(body, "previous", r.previous)) return *err;
  if (auto err = read_regularity(body, r)) return *err;
  if (auto err = read_patch_options(body, r)) return *err;
  if (auto err = read_answer_options(body, out)) return *err;
  return out;
}

// Writers (numbers as nlohmann's dump() writes them).
void put_int(std::string& out, long long v) {
  char buf[24];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

void put_double(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[64];
  out.append(buf, nlohmann::detail::to_chars(buf, buf + sizeof buf, v));
}

void put_ints(std::string& out, const int* v, std::size_t n) {
  out += '[';
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out += ',';
    put_int(out, v[i]);
  }
  out += ']';
}

void put_layout(std::string& out, const PatchFill& p) {
  const int n = static_cast<int>(p.sides.size());
  if (p.layout.decomposed) {
    out += dump(layout_json(n, p.layout, p.parts));
    return;
  }
  const PatternChoice& c = p.layout.pattern;
  const Pattern* pattern = find_pattern(n, c.id);
  out += "{\"kind\":\"pattern\",\"id\":";
  put_int(out, c.id);
  out += ",\"permutation\":";
  put_int(out, c.permutation);
  out += ",\"variables\":{";
  for (int j = 0; j < pattern->num_params; ++j) {
    if (j) out += ',';
    out += '"';
    out += pattern->data.parameters[j];
    out += "\":";
    put_int(out, c.variables[j]);
  }
  out += "}}";
}

// "counts": one entry per curve.
void put_counts(std::string& out, const std::vector<NetworkCurveInfo>& curves) {
  out += "\"counts\":[";
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const NetworkCurveInfo& k = curves[c];
    if (c) out += ',';
    out += "{\"ends\":";
    put_ints(out, k.ends.data(), 2);
    out += ",\"count\":";
    put_int(out, k.count);
    out += ",\"target\":";
    put_double(out, k.target);
    out += ",\"patches\":";
    put_ints(out, k.patches.data(), k.patches[1] >= 0 ? 2 : 1);
    out += ",\"first_vertex\":";
    put_int(out, k.first_vertex);
    out += '}';
  }
  out += ']';
}

// How good the counts are: deviation, optimal, and with previous counts how many changed.
void put_count_summary(std::string& out, const CountsResult& counts,
                       const NetworkRequest& request) {
  out += ",\"deviation\":";
  put_double(out, counts.deviation);
  out += ",\"optimal\":";
  out += counts.optimal ? "true" : "false";
  if (!request.previous.empty()) {
    out += ",\"changed\":";
    put_int(out, counts.changed);
  }
}

// "regularity": how the counts' regularity term was solved.
void put_regularity(std::string& out, const CountsResult& counts, const NetworkRequest& request) {
  out += ",\"regularity\":{\"weight\":";
  put_double(out, request.regularity);
  out += ",\"irregularity\":";
  put_double(out, counts.irregularity);
  out += ",\"start_irregularity\":";
  put_double(out, counts.irregularity_start);
  out += ",\"lower_bound\":";
  put_double(out, counts.lower_bound);
  out += ",\"gap\":";
  put_double(out, counts.gap);
  out += ",\"time_limit_ms\":";
  put_int(out, request.count_options.time_limit_ms);
  out += ",\"stopped\":";
  out += counts.stopped ? "true" : "false";
  out += '}';
}

// "mesh": the welded mesh's vertices and faces.
void put_mesh(std::string& out, const QuadMesh& mesh) {
  out += ",\"mesh\":{\"vertices\":[";
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (i) out += ',';
    const Vec3& v = mesh.vertices[i];
    out += '[';
    put_double(out, v[0]);
    out += ',';
    put_double(out, v[1]);
    out += ',';
    put_double(out, v[2]);
    out += ']';
  }
  out += "],\"faces\":[";
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    if (i) out += ',';
    put_ints(out, mesh.faces[i].data(), static_cast<std::size_t>(face_size(mesh.faces[i])));
  }
  out += "]}";
}

// The opening of a quality block: `,"quality":{` and the fields a patch's and the whole
// mesh's share (scaled Jacobians, poor and inverted quads).
template <class Quality>
void put_quality_head(std::string& out, const Quality& q) {
  out += ",\"quality\":{\"min_scaled_jacobian\":";
  put_double(out, q.min_scaled_jacobian);
  out += ",\"mean_scaled_jacobian\":";
  put_double(out, q.mean_scaled_jacobian);
  out += ",\"poor_quads\":";
  put_int(out, q.poor_quads);
  out += ",\"inverted_quads\":";
  put_int(out, q.inverted_quads);
}

// One patch's quality.
void put_patch_quality(std::string& out, const QualityReport& q) {
  put_quality_head(out, q);
  out += ",\"max_valence\":";
  put_int(out, q.max_valence);
  out += '}';
}

// "patches": per patch its sides, layout, irregular count, faces and quality.
void put_patches(std::string& out, const std::vector<PatchFill>& patches) {
  out += ",\"patches\":[";
  for (std::size_t p = 0; p < patches.size(); ++p) {
    const PatchFill& f = patches[p];
    if (p) out += ',';
    out += "{\"sides\":";
    put_ints(out, f.sides.data(), f.sides.size());
    out += ",\"layout\":";
    put_layout(out, f);
    out += ",\"irregular_vertices\":";
    put_int(out, f.irregular_count);
    out += ",\"faces\":[";
    put_int(out, f.first_face);
    out += ',';
    put_int(out, f.face_count);
    out += ']';
    if (f.quality) put_patch_quality(out, *f.quality);
    out += '}';
  }
  out += ']';
}

// "quality": the whole mesh's.
void put_network_quality(std::string& out, const NetworkQuality& q) {
  put_quality_head(out, q);
  out += ",\"irregular_vertices\":";
  put_int(out, q.irregular_vertices);
  out += ",\"max_valence\":";
  put_int(out, q.max_valence);
  out += ",\"valences\":";
  put_ints(out, q.valences.data(), q.valences.size());
  out += '}';
}

// The answer: the counts, then (with fill) the mesh, the patches and the quality.
std::string network_json(const NetworkSolution& s, const NetworkRequest& request) {
  std::string out;
  out.reserve(256 + s.curves.size() * 80 + s.mesh.vertices.size() * 60 + s.mesh.faces.size() * 28 +
              s.patches.size() * 200);
  out += '{';
  put_counts(out, s.curves);
  put_count_summary(out, s.counts, request);
  if (request.regularity > 0) put_regularity(out, s.counts, request);
  if (request.fill) {
    put_mesh(out, s.mesh);
    put_patches(out, s.patches);
    if (s.quality) put_network_quality(out, *s.quality);
  }
  out += '}';
  return out;
}

Response from_error(const Error& e) {
  Response r;
  r.status = error_info(e.code).http_status;
  r.body = error_body(e);
  return r;
}

}  // namespace

Response handle_network(std::string_view body, const ApiConfig& config, Format format,
                        const RequestContext& context) {
  auto j = detail::parse_body(body, config);
  if (!j) return from_error(j.error());
  auto params = parse_network(*j, config);
  if (!params) return from_error(params.error());
  j->clear();  // the request's tree is not needed past decoding
  return solve_network_request(std::move(params->request), config, format, context,
                               params->deadline_ms);
}

Response solve_network_request(NetworkRequest request, const ApiConfig& config, Format format,
                               const RequestContext& context,
                               std::optional<long long> deadline_ms) {
  if (format == Format::kSvg) {
    return error_response(ErrorCode::kInvalidField,
                          "a network answers JSON or OBJ only (format=json or format=obj)",
                          "format");
  }
  Deadline deadline = context.deadline;
  if (deadline_ms) {
    deadline =
        deadline.earliest(Deadline(context.received + std::chrono::milliseconds(*deadline_ms)));
  }
  request.context.limits = config.limits;
  request.context.deadline = deadline;
  request.context.selection_cache = config.selection_cache.get();
  request.limits.max_patches = config.max_patches;
  request.limits.max_quads = config.max_quads;
  unsigned threads = config.batch_threads;
  if (context.cores > 0) threads = std::min(threads, context.cores);
  threads = std::max(1u, threads);
  if (config.workers && threads > 1) {
    WorkerPool* pool = config.workers.get();
    request.parallel = [pool, threads](std::size_t n,
                                       const std::function<void(std::size_t)>& body) {
      std::atomic<std::size_t> next{0};
      const std::function<void()> work = [&] {
        for (std::size_t i = next++; i < n; i = next++) body(i);
      };
      pool->run(work, threads - 1);
    };
  }
  if (format == Format::kObj) request.fill = true;
  auto solved = solve_network(request);
  if (!solved) return from_error(solved.error());
  Response r;
  if (format == Format::kObj) {
    r.body = to_obj(solved->mesh);
    r.content_type = "text/plain; charset=utf-8";
    return r;
  }
  r.body = network_json(*solved, request);
  return r;
}

}  // namespace qp::api
