// quadpatch command-line front end.
//   quadpatch 3 5 2 4 [--obj FILE] [--svg FILE] [--odd triangle] [--geometry laplacian]
//   quadpatch batch                                side lists on stdin, one JSON line each
//   quadpatch alternatives 3 5 2 4                 feasible layouts
//   quadpatch quadrangulate|adjust|transfer        JSON request on stdin
//   quadpatch loop [--corners 0,8] [--num-sides 4] a closed loop's points on stdin; the
//                                                  server chooses the corners
//   quadpatch network [CAGE] [--edge-length L]     a patch network (JSON on stdin, or a cage file)
// Invalid input: the JSON error on stderr and exit status 2.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "qp/api/errors.h"
#include "qp/api/handlers.h"
#include "qp/api/worker_pool.h"
#include "qp/core/network/cage_io.h"
#include "qp/core/select/ilp.h"

namespace {

using qp::api::Response;

constexpr const char* kUsage = R"(usage:
  quadpatch L0 L1 ... [--obj FILE] [--svg FILE]   fill a patch with these side counts
  quadpatch batch                                 side lists on stdin (one per line)
  quadpatch alternatives L0 L1 ...                list the feasible layouts
  quadpatch quadrangulate [--obj F] [--svg F]     JSON request on stdin (docs/http-api.md)
  quadpatch adjust                                JSON request on stdin
  quadpatch transfer                              JSON request on stdin
  quadpatch loop [--obj F] [--svg F]              a closed loop on stdin (one point a line,
                                                  "x y" or "x y z", or a JSON array of
                                                  points): the corners are chosen for it
  quadpatch network [--obj F]                     a patch network, JSON request on stdin
  quadpatch network CAGE --edge-length L [--obj F] [--regularity W]
                                                  the faces of an .obj/.off/.ply cage as patches
options:
  --corners I,J,..  loop: these loop indices are the corners (with --num-sides: among them)
  --num-sides N,..  loop: the allowed numbers of sides
  --max-total N   cap on the sum of the sides (default 2000)
  --odd MODE      an odd total: error (default, odd_total) or triangle (quads and one
                  triangle on the longest side); for the side-count, batch and loop forms
  --geometry G    positions: smooth (default; fold-free, equal-edge default boundary) or
                  laplacian (the paper's Eq. 1-2 on the regular N-gon); every form (a JSON
                  body's own "geometry" wins)
  --prefer P      paper (default), fewest_singularities or quality (positional, batch, loop)
  --threads N     threads filling a batch's lines (default: the machine's, at most 8); the
                  output is the same, in input order
  --ilp M         integer programs: exact (default; an exact solver first, GLPK for every
                  program it cannot certify) or glpk (GLPK for every one): the same answers
  --edge-length L target edge length of a cage's mesh (network with a cage file)
  --regularity W  weight of the regularity term of a cage's counts (default 0.5; 0: exact L1)
a JSON request may hold "layout" (from a result or an alternative) to rebuild that mesh
)";

int emit(const Response& r) {
  if (r.status >= 400) {
    std::cerr << r.body << "\n";
    return 2;
  }
  std::cout << r.body << "\n";
  return 0;
}

int usage_error(const std::string& message) {
  std::cerr << qp::api::error_body(
                   qp::make_error(qp::ErrorCode::kInvalidField, message, "arguments"))
            << "\n";
  return 2;
}

// Turns "3 5 2 4" (spaces or commas) into a sides array; nullopt when a token is not an integer.
std::optional<nlohmann::json> parse_side_tokens(const std::vector<std::string>& tokens) {
  nlohmann::json sides = nlohmann::json::array();
  for (const auto& t : tokens) {
    auto parsed = nlohmann::json::parse(t, nullptr, false);
    if (parsed.is_discarded() || !parsed.is_number_integer()) return std::nullopt;
    sides.push_back(parsed);
  }
  return sides;
}

std::vector<std::string> split_line(const std::string& line) {
  std::string cleaned = line;
  for (char& c : cleaned) {
    if (c == ',' || c == '\t' || c == '[' || c == ']' || c == '(' || c == ')') c = ' ';
  }
  std::istringstream in(cleaned);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

std::string read_stdin() {
  return {std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()};
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return static_cast<bool>(out);
}

// {"sides": [...]} plus "odd", "prefer" and "geometry" when the flags gave them.
std::string request_body(const nlohmann::json& sides, const std::string& odd,
                         const std::string& prefer, const std::string& geometry) {
  nlohmann::json body{{"sides", sides}};
  if (!odd.empty()) body["odd"] = odd;
  if (!prefer.empty()) body["prefer"] = prefer;
  if (!geometry.empty()) body["geometry"] = geometry;
  return body.dump();
}

// A JSON request from stdin with "geometry" added when the flag gave one and the body has none
// (anything that is not a JSON object goes through unchanged, to get its usual error).
std::string with_geometry(std::string body, const std::string& geometry) {
  if (geometry.empty()) return body;
  auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.contains("geometry")) return body;
  j["geometry"] = geometry;
  return j.dump();
}

// The points of a loop from `text`: a JSON array of points, or one point a line ("x y" or
// "x y z", spaces or commas; blank lines and lines starting with # skipped). nullopt and
// `why` set when a line is not a point.
std::optional<nlohmann::json> parse_loop(const std::string& text, std::string& why) {
  const auto start = text.find_first_not_of(" \t\r\n");
  if (start != std::string::npos && text[start] == '[') {
    auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) {
      why = "the loop is not a valid JSON array of points";
      return std::nullopt;
    }
    return j;  // its points are checked by the request decoding
  }
  nlohmann::json points = nlohmann::json::array();
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto tokens = split_line(line);
    if (tokens.empty() || tokens[0].rfind("#", 0) == 0) continue;
    nlohmann::json point = nlohmann::json::array();
    for (const auto& t : tokens) {
      auto v = nlohmann::json::parse(t, nullptr, false);
      if (v.is_discarded() || !v.is_number()) {
        why = "line " + std::to_string(number) + " is not a point (x y or x y z)";
        return std::nullopt;
      }
      point.push_back(v);
    }
    points.push_back(point);
  }
  return points;
}

// Writes the OBJ and SVG renderings of a successful result when asked; false when a file
// cannot be written.
template <class Handler>
bool write_renderings(const Handler& handler, const std::string& obj_path,
                      const std::string& svg_path) {
  if (!obj_path.empty() && !write_file(obj_path, handler(qp::api::Format::kObj).body)) return false;
  if (!svg_path.empty() && !write_file(svg_path, handler(qp::api::Format::kSvg).body)) return false;
  return true;
}

// `quadpatch network`: a JSON network on stdin, or the faces of a cage file as its patches.
int run_network(const std::vector<std::string>& positional, const qp::api::ApiConfig& config,
                const std::string& obj_path, std::optional<double> edge_length,
                std::optional<double> regularity, const std::string& geometry,
                const std::string& prefer) {
  if (positional.size() > 2) return usage_error("network takes at most one cage file");
  const auto write_obj = [&](const Response& r) {
    return obj_path.empty() || r.status >= 400 || write_file(obj_path, r.body);
  };
  if (positional.size() == 1) {
    if (edge_length || regularity) {
      return usage_error(
          "--edge-length and --regularity are for a cage file; a JSON network "
          "gives edge_length and regularity itself");
    }
    std::string body = with_geometry(read_stdin(), geometry);
    Response r = qp::api::handle_network(body, config);
    if (r.status < 400 && !obj_path.empty() &&
        !write_obj(qp::api::handle_network(body, config, qp::api::Format::kObj))) {
      return usage_error("cannot write " + obj_path);
    }
    return emit(r);
  }
  if (!edge_length) return usage_error("a cage file needs --edge-length");
  auto cage = qp::read_cage(positional[1]);
  if (!cage)
    return emit(
        qp::api::error_response(cage.error().code, cage.error().message, cage.error().field));
  qp::NetworkRequest request;
  request.vertices = std::move(cage->vertices);
  request.patches = std::move(cage->faces);
  request.edge_length = *edge_length;
  if (regularity) request.regularity = *regularity;
  if (geometry == "laplacian") request.context.geometry = qp::Geometry::kLaplacian;
  if (prefer == "fewest_singularities") request.prefer = qp::Prefer::kFewestSingularities;
  if (prefer == "quality") request.prefer = qp::Prefer::kQuality;
  if (!prefer.empty() && prefer != "paper" && prefer != "fewest_singularities" &&
      prefer != "quality") {
    return usage_error("--prefer must be paper, fewest_singularities or quality");
  }
  if (!obj_path.empty()) {
    Response obj = qp::api::solve_network_request(request, config, qp::api::Format::kObj, {});
    if (obj.status >= 400) return emit(obj);
    if (!write_file(obj_path, obj.body)) return usage_error("cannot write " + obj_path);
  }
  return emit(
      qp::api::solve_network_request(std::move(request), config, qp::api::Format::kJson, {}));
}

// The characters split_line separates tokens by.
bool is_separator(char c) {
  return c == ' ' || c == ',' || c == '\t' || c == '[' || c == ']' || c == '(' || c == ')' ||
         c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Whether a line holds any token (split_line(line) is not empty).
bool has_token(std::string_view line) {
  return std::any_of(line.begin(), line.end(), [](char c) { return !is_separator(c); });
}

// The tokens of a batch line joined by commas ("3,5,2,4": the JSON text of its sides array)
// when each is a plain decimal integer of at most nine digits (no leading zero, no plus sign),
// as side lists are; nullopt for any other line, which goes through parse_side_tokens.
std::optional<std::string> plain_side_list(std::string_view line) {
  std::string out;
  size_t i = 0;
  while (i < line.size()) {
    if (is_separator(line[i])) {
      ++i;
      continue;
    }
    size_t end = i;
    while (end < line.size() && !is_separator(line[end])) ++end;
    std::string_view token = line.substr(i, end - i);
    const std::string_view digits = token[0] == '-' ? token.substr(1) : token;
    if (digits.empty() || digits.size() > 9 || (digits[0] == '0' && token.size() > 1) ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return std::nullopt;
    }
    if (!out.empty()) out += ',';
    out += token;
    i = end;
  }
  return out;
}

// One JSON line per input line, in input order. Lines are read in blocks (what stdin has ready,
// at least one line, at most kBlock), each block filled on `threads` threads (this one and
// helpers of a WorkerPool) and then written out in one piece: a line typed at a terminal is
// answered at once.
int run_batch(const qp::api::ApiConfig& config, const std::string& odd, const std::string& prefer,
              const std::string& geometry, unsigned threads) {
  constexpr size_t kBlock = 512;
  std::ios::sync_with_stdio(false);  // buffered stdin: in_avail() tells what is ready
  qp::api::WorkerPool pool(threads > 1 ? threads - 1 : 0);
  // The fields after "sides" of every line's request body (the same for each line).
  std::string options;
  for (const auto& [name, value] :
       {std::pair{"odd", &odd}, std::pair{"prefer", &prefer}, std::pair{"geometry", &geometry}}) {
    if (!value->empty())
      options += std::string(",\"") + name + "\":" + nlohmann::json(*value).dump();
  }
  std::vector<std::string> lines, bodies;
  std::vector<char> failed;
  std::string block;
  int status = 0;
  bool more = true;
  while (more) {
    lines.clear();
    std::string line;
    while (lines.size() < kBlock && (more = static_cast<bool>(std::getline(std::cin, line)))) {
      if (has_token(line)) lines.push_back(std::move(line));
      if (!lines.empty() && std::cin.rdbuf()->in_avail() <= 0) break;
    }
    bodies.assign(lines.size(), {});
    failed.assign(lines.size(), 0);
    std::atomic<size_t> next{0};
    pool.run(
        [&] {
          for (size_t i; (i = next.fetch_add(1)) < lines.size();) {
            std::string body;
            if (auto plain = plain_side_list(lines[i])) {
              body = "{\"sides\":[" + *plain + "]" + options + "}";
            } else if (auto sides = parse_side_tokens(split_line(lines[i]))) {
              body = request_body(*sides, odd, prefer, geometry);
            }
            Response r = !body.empty()
                             ? qp::api::handle_quadrangulate(body, config)
                             : qp::api::error_response(
                                   qp::ErrorCode::kInvalidField,
                                   "a line must hold integers (the side counts)", "sides");
            failed[i] = r.status >= 400;
            bodies[i] = std::move(r.body);
          }
        },
        pool.capacity());
    size_t size = 0;
    for (const auto& b : bodies) size += b.size() + 1;
    block.clear();
    block.reserve(size);
    for (size_t i = 0; i < lines.size(); ++i) {
      if (failed[i]) status = 2;
      block += bodies[i];
      block += '\n';
    }
    std::cout.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
  std::cout.flush();
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  qp::api::ApiConfig config;
  std::string obj_path, svg_path, odd, prefer, geometry, corners, num_sides;
  std::optional<double> edge_length, regularity;
  unsigned threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::string> positional;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if ((a == "--obj" || a == "--svg" || a == "--max-total" || a == "--odd" || a == "--prefer" ||
         a == "--geometry" || a == "--ilp" || a == "--edge-length" || a == "--regularity" ||
         a == "--corners" || a == "--num-sides" || a == "--threads") &&
        i + 1 < args.size()) {
      const std::string value = args[++i];
      if (a == "--corners") corners = value;
      if (a == "--num-sides") num_sides = value;
      if (a == "--obj") obj_path = value;
      if (a == "--svg") svg_path = value;
      if (a == "--prefer") prefer = value;
      if (a == "--odd") {
        if (value != "error" && value != "triangle")
          return usage_error("--odd must be error or triangle");
        odd = value;
      }
      if (a == "--geometry") {
        if (value != "smooth" && value != "laplacian")
          return usage_error("--geometry must be smooth or laplacian");
        geometry = value;
      }
      if (a == "--edge-length" || a == "--regularity") {
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0' || !std::isfinite(v)) {
          return usage_error(a + " needs a number");
        }
        (a == "--edge-length" ? edge_length : regularity) = v;
      }
      if (a == "--ilp") {
        if (value != "exact" && value != "glpk") return usage_error("--ilp must be exact or glpk");
        qp::set_ilp_method(value == "glpk" ? qp::IlpMethod::kGlpk : qp::IlpMethod::kExact);
      }
      if (a == "--threads") {
        char* end = nullptr;
        const long n = std::strtol(value.c_str(), &end, 10);
        if (end == value.c_str() || *end != '\0' || n < 1 || n > 64)
          return usage_error("--threads needs an integer from 1 to 64");
        threads = static_cast<unsigned>(n);
      }
      if (a == "--max-total") {
        try {
          config.limits.max_total = std::stoll(value);
        } catch (const std::exception&) {
          return usage_error("--max-total needs an integer");
        }
      }
    } else if (a.rfind("--", 0) == 0) {
      return usage_error("unknown option " + a + " (see --help)");
    } else {
      positional.push_back(a);
    }
  }
  if (positional.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string command = positional[0];
  if (command == "quadrangulate") {
    const std::string body = with_geometry(read_stdin(), geometry);
    Response r = qp::api::handle_quadrangulate(body, config);
    const auto render = [&](qp::api::Format f) {
      return qp::api::handle_quadrangulate(body, config, f);
    };
    if (r.status < 400 && !write_renderings(render, obj_path, svg_path))
      return usage_error("cannot write " + (obj_path.empty() ? svg_path : obj_path));
    return emit(r);
  }
  if (command == "loop") {
    std::string why;
    auto points = parse_loop(read_stdin(), why);
    if (!points) return usage_error(why);
    nlohmann::json body{{"boundary", {{"loop", *points}}}};
    if (!odd.empty()) body["odd"] = odd;
    if (!prefer.empty()) body["prefer"] = prefer;
    if (!geometry.empty()) body["geometry"] = geometry;
    for (const auto& [flag, text, field] : {std::tuple{"--corners", corners, "corners"},
                                            std::tuple{"--num-sides", num_sides, "num_sides"}}) {
      if (text.empty()) continue;
      auto values = parse_side_tokens(split_line(text));
      if (!values) return usage_error(std::string(flag) + " needs integers, e.g. 0,8,16");
      body[field] = *values;
    }
    const std::string text = body.dump();
    Response r = qp::api::handle_quadrangulate(text, config);
    const auto render = [&](qp::api::Format f) {
      return qp::api::handle_quadrangulate(text, config, f);
    };
    if (r.status < 400 && !write_renderings(render, obj_path, svg_path))
      return usage_error("cannot write " + (obj_path.empty() ? svg_path : obj_path));
    return emit(r);
  }
  if (command == "network")
    return run_network(positional, config, obj_path, edge_length, regularity, geometry, prefer);
  if (command == "adjust")
    return emit(qp::api::handle_adjust(with_geometry(read_stdin(), geometry), config));
  if (command == "transfer")
    return emit(qp::api::handle_transfer(with_geometry(read_stdin(), geometry), config));
  if (command == "batch") return run_batch(config, odd, prefer, geometry, threads);
  if (command == "alternatives") {
    auto sides = parse_side_tokens({positional.begin() + 1, positional.end()});
    if (!sides) return usage_error("side counts must be integers");
    return emit(qp::api::handle_alternatives(nlohmann::json{{"sides", *sides}}.dump(), config));
  }
  auto sides = parse_side_tokens(positional);
  if (!sides) return usage_error("unknown command " + command + " (see --help)");
  const std::string body = request_body(*sides, odd, prefer, geometry);
  Response r = qp::api::handle_quadrangulate(body, config);
  const auto render = [&](qp::api::Format f) {
    return qp::api::handle_quadrangulate(body, config, f);
  };
  if (r.status < 400 && !write_renderings(render, obj_path, svg_path))
    return usage_error("cannot write " + (obj_path.empty() ? svg_path : obj_path));
  return emit(r);
}
