// qp_quality_bench: how good the positions are, per mode, over fixed input sets.
//
//   qp_quality_bench [--modes smooth,laplacian] [--sets random5000,random200,large20,sweep,
//                    nonconvex,3d] [--list] [--svg DIR [--only NAME]]
//
// Sets: slivers ((1,10,3), (3,3,3,1,10), (2,4,10,2,4), (20,1,1) and (8,6,4,10)), random5000
// (N 3..6, sides 1..12, even total, std::mt19937 seed 11), random200 and large20
// (bench_inputs.txt), sweep (the exhaustive sweep's box where it places positions: N = 2..6 up
// to 40/20/12/8/6 per side, total <= 40), nonconvex (the three notched shapes, seven more, 120
// random star-shaped and 120 random-walk polygons with N 3..6 and counts 1..12, 40 random-walk
// polygons with N 7..10), 3d (every nonconvex shape lifted by a bump and a random rotation,
// saddles, loops on a sphere, a strip wrapped round a cylinder).
// A mode is a geometry ("smooth" or "laplacian"), optionally with how the layout is chosen
// (the request's prefer: "smooth/quality", "smooth/fewest_singularities"; default paper). The
// layout is the one the service answers with for that shape and prefer.
// Per set and mode: the share of inputs with a poor quad (corner scaled Jacobian < 0.2) that a
// straight corner or another boundary-set corner does not explain (free_poor_quads > 0), with
// a straight corner, inverted quads (and inputs with one), forced non-convex quads, min and
// mean scaled Jacobian, and the time of the positions step (boundary + place_vertices) per
// patch. --list prints the inputs with a fold or a free poor quad; --svg writes one picture
// per input and mode (poor quads orange, folds red); --only NAME runs one input.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "boundary_shapes.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/geometry/place_vertices.h"
#include "qp/core/quality/quality.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "solve_patch.h"

namespace {

using qp::testing::Shape;

// A column of the table: a geometry and how the layout is chosen (the request's `prefer`:
// paper, fewest_singularities or quality).
struct Mode {
  std::string name;
  qp::Geometry geometry;
  std::string prefer = "paper";
};

struct Case {
  Shape shape;
  std::map<std::string, qp::Topology> topology;  // per prefer
};

qp::Prefer prefer_of(const std::string& name) {
  if (name == "fewest_singularities") return qp::Prefer::kFewestSingularities;
  if (name == "quality") return qp::Prefer::kQuality;
  return qp::Prefer::kPaper;
}

std::string label(const std::vector<int>& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out;
}

// The layout the service answers with for this shape by default (quadrangulate with the
// shape's boundary: the paper's selection, the ranked decomposition above six sides, and a
// fold-free layout instead where that one folds on the boundary); both modes place positions
// on it.
bool topology_for(const Shape& shape, const std::string& prefer, qp::Topology& out) {
  qp::PatchRequest opts;
  opts.context.boundary = shape.boundary;
  opts.prefer = prefer_of(prefer);
  auto q = qp::testing::solve_patch(shape.sides, opts);
  if (!q) return false;
  out = qp::Topology{static_cast<int>(q->mesh.vertices.size()), q->mesh.faces, q->mesh.corners,
                     q->mesh.sides, q->singularities};
  return true;
}

Shape plain(const std::vector<int>& sides) { return Shape{label(sides), sides, {}}; }

std::vector<Shape> random_set(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Shape> out;
  while (static_cast<int>(out.size()) < count) {
    const int n = qp::testing::uniform_int(rng, 3, 6);
    out.push_back(plain(qp::testing::random_counts(rng, n, 12)));
  }
  return out;
}

std::map<std::string, std::vector<std::vector<int>>> read_inputs(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, std::vector<std::vector<int>>> sets;
  std::string line, current = "unnamed";
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::string name = line.substr(1);
      name.erase(0, name.find_first_not_of(' '));
      current = name.substr(0, name.find_first_of(": "));
      continue;
    }
    std::istringstream fields(line);
    std::vector<int> s;
    for (int v; fields >> v;) s.push_back(v);
    if (!s.empty()) sets[current].push_back(s);
  }
  return sets;
}

std::vector<Shape> sweep_set() {
  std::vector<Shape> out;
  const int box[7] = {0, 0, 40, 20, 12, 8, 6};
  for (int n = 2; n <= 6; ++n) {
    std::vector<int> l(n, 1);
    while (true) {
      const int total = std::accumulate(l.begin(), l.end(), 0);
      if (total % 2 == 0 && total >= 4 && total <= 40) out.push_back(plain(l));
      int i = 0;
      while (i < n && l[i] == box[n]) l[i++] = 1;
      if (i == n) break;
      ++l[i];
    }
  }
  return out;
}

std::vector<Shape> nonconvex_set() {
  std::vector<Shape> out = qp::testing::notched_shapes();
  for (auto& s : qp::testing::more_nonconvex_shapes()) out.push_back(s);
  std::mt19937 rng(1101);
  for (auto& s : qp::testing::random_simple_shapes(rng, 120, 120, 40)) out.push_back(s);
  return out;
}

std::vector<Shape> three_d_set() {
  std::vector<Shape> out;
  std::mt19937 rng(1102);
  for (const auto& s : nonconvex_set()) out.push_back(qp::testing::lifted(s, rng, 0.25));
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{
           {4, 4, 4, 4}, {8, 6, 4, 10}, {2, 6, 2, 6}, {12, 12, 12, 12}, {3, 7, 5, 1}}) {
    out.push_back(qp::testing::saddle(sides));
  }
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{{6, 6, 6, 6},
                                                                     {5, 3, 6, 4, 2},
                                                                     {4, 4, 4, 4, 4, 4},
                                                                     {10, 10, 10},
                                                                     {3, 5, 2, 4, 6, 2, 4}}) {
    out.push_back(qp::testing::sphere_cap(sides));
  }
  out.push_back(qp::testing::wrapped_strip(20, 4));
  out.push_back(qp::testing::wrapped_strip(12, 2));
  return out;
}

// ---- SVG -------------------------------------------------------------------------------------

std::string svg(const qp::QuadMesh& m, const qp::QualityReport& r) {
  // View along the patch normal, tilted a little so heights show.
  const qp::Vec3 n = qp::patch_normal(m);
  qp::Vec3 e1 = std::abs(n[2]) < 0.9 ? qp::Vec3{-n[1], n[0], 0} : qp::Vec3{1, 0, 0};
  double l = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  for (double& c : e1) c /= l;
  const qp::Vec3 e2{n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2],
                    n[0] * e1[1] - n[1] * e1[0]};
  bool flat = true;
  for (const auto& v : m.vertices) flat = flat && v[2] == m.vertices[0][2];
  const double tilt = flat ? 0.0 : 0.5;
  std::vector<std::array<double, 2>> p;
  for (const auto& v : m.vertices) {
    const double a = v[0] * e1[0] + v[1] * e1[1] + v[2] * e1[2];
    const double b = v[0] * e2[0] + v[1] * e2[1] + v[2] * e2[2];
    const double h = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    p.push_back({a, -(b + tilt * h)});
  }
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& q : p) {
    for (int d = 0; d < 2; ++d) {
      lo[d] = std::min(lo[d], q[d]);
      hi[d] = std::max(hi[d], q[d]);
    }
  }
  const double size = 600, scale = size / std::max(hi[0] - lo[0], hi[1] - lo[1]);
  std::vector<char> poor(m.faces.size(), 0), bad(m.faces.size(), 0);
  for (int f : r.poor_faces) poor[f] = 1;
  for (int f : r.inverted_faces) bad[f] = 1;
  std::ostringstream out;
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << size + 20 << "' height='"
      << (hi[1] - lo[1]) * scale + 20 << "'><rect width='100%' height='100%' fill='white'/>\n";
  for (size_t f = 0; f < m.faces.size(); ++f) {
    out << "<polygon points='";
    for (int v : m.faces[f])
      out << 10 + (p[v][0] - lo[0]) * scale << "," << 10 + (p[v][1] - lo[1]) * scale << " ";
    const char* fill = bad[f] ? "#e04040" : poor[f] ? "#f0a040" : "#dde8f4";
    out << "' fill='" << fill << "' fill-opacity='0.85' stroke='#203040' stroke-width='1'/>\n";
  }
  out << "</svg>\n";
  return out.str();
}

// ---- the run ---------------------------------------------------------------------------------

struct Row {
  int inputs = 0, with_free_poor = 0, with_straight = 0, with_inverted = 0, impossible = 0;
  long long inverted = 0, forced = 0;
  double min_sj = 1, mean_sj_sum = 0;
  std::vector<double> micros;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string t; std::getline(in, t, ',');) out.push_back(t);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> mode_names = {"smooth", "laplacian"};
  std::vector<std::string> set_names = {"random5000", "random200", "large20",
                                        "sweep",      "nonconvex", "3d"};
  bool list = false;
  std::string svg_dir, only;
  std::vector<std::vector<int>> extra_sides;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--modes" && i + 1 < argc) {
      mode_names = split(argv[++i]);
    } else if (a == "--sets" && i + 1 < argc) {
      set_names = split(argv[++i]);
    } else if (a == "--list") {
      list = true;
    } else if (a == "--svg" && i + 1 < argc) {
      svg_dir = argv[++i];
    } else if (a == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (a == "--sides" && i + 1 < argc) {
      std::vector<int> l;
      for (const auto& t : split(argv[++i])) l.push_back(std::stoi(t));
      extra_sides.push_back(l);
    } else {
      std::cerr << "usage: qp_quality_bench [--modes smooth,laplacian] [--sets "
                   "random5000,random200,large20,sweep,nonconvex,3d] [--list] [--svg DIR "
                   "[--only NAME]]\n";
      return 2;
    }
  }
  // A mode is GEOMETRY or GEOMETRY/PREFER ("smooth", "laplacian/paper").
  std::vector<Mode> modes;
  for (const auto& m : mode_names) {
    const auto slash = m.find('/');
    const std::string geometry = m.substr(0, slash);
    const std::string prefer = slash == std::string::npos ? "paper" : m.substr(slash + 1);
    if ((geometry != "smooth" && geometry != "laplacian") ||
        (prefer != "paper" && prefer != "fewest_singularities" && prefer != "quality")) {
      std::cerr << "unknown mode " << m
                << " (geometry smooth or laplacian; prefer paper, fewest_singularities or "
                   "quality)\n";
      return 2;
    }
    modes.push_back(
        {m, geometry == "smooth" ? qp::Geometry::kSmooth : qp::Geometry::kLaplacian, prefer});
  }
  const auto files = read_inputs(QP_BENCH_INPUTS);
  std::printf(
      "| set | mode | inputs | with a free poor quad | with a straight corner | inverted quads "
      "(inputs; of those, with no fold-free fill) | forced non-convex | min SJ | mean SJ | "
      "positions us/patch (mean, median) |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& set : set_names) {
    std::vector<Shape> shapes;
    if (set == "random5000") {
      shapes = random_set(5000, 11);
    } else if (set == "random200" || set == "large20") {
      for (const auto& s : files.at(set)) shapes.push_back(plain(s));
    } else if (set == "slivers") {
      for (const std::vector<int>& l : std::vector<std::vector<int>>{
               {1, 10, 3}, {3, 3, 3, 1, 10}, {2, 4, 10, 2, 4}, {20, 1, 1}, {8, 6, 4, 10}})
        shapes.push_back(plain(l));
    } else if (set == "sides") {
      // The side lists given after --sides, one per argument ("19,4,1").
      for (const auto& l : extra_sides) shapes.push_back(plain(l));
    } else if (set == "sweep") {
      shapes = sweep_set();
    } else if (set == "nonconvex") {
      shapes = nonconvex_set();
    } else if (set == "3d") {
      shapes = three_d_set();
    } else {
      std::cerr << "unknown set " << set << "\n";
      return 2;
    }
    std::vector<Case> cases;
    for (auto& s : shapes) {
      Case c{s, {}};
      for (const auto& mode : modes) {
        if (c.topology.count(mode.prefer)) continue;
        if (!topology_for(s, mode.prefer, c.topology[mode.prefer])) {
          std::cerr << "no topology for " << label(s.sides) << "\n";
          return 1;
        }
      }
      cases.push_back(std::move(c));
    }
    for (const auto& mode : modes) {
      Row row;
      for (const auto& c : cases) {
        if (!only.empty() && c.shape.name != only) continue;
        const qp::Topology& topology = c.topology.at(mode.prefer);
        const auto t0 = std::chrono::steady_clock::now();
        auto boundary = qp::boundary_positions(c.shape.sides, c.shape.boundary, mode.geometry);
        qp::PositionOptions po;  // as the fill stage sets them, on one thread
        po.context.geometry = mode.geometry;
        po.context.threads = 1;
        po.convex_boundary = c.shape.boundary.kind == qp::BoundarySpec::Kind::kDefault;
        auto pos = qp::place_vertices(topology, *boundary, po);
        const auto t1 = std::chrono::steady_clock::now();
        row.micros.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        qp::QuadMesh mesh{*pos, topology.faces, topology.corners, topology.sides};
        const auto r = qp::measure_quality(mesh);
        ++row.inputs;
        row.with_free_poor += r.free_poor_quads > 0;
        row.with_straight += r.straight_corners > 0;
        row.with_inverted += r.inverted_quads > 0;
        // Inputs no positions can fill without a fold (boundary_shapes.h's certificate).
        if (r.inverted_quads > 0 && qp::testing::no_fold_free_fill(topology, *boundary, r))
          ++row.impossible;
        row.inverted += r.inverted_quads;
        row.forced += r.forced_nonconvex_quads;
        row.min_sj = std::min(row.min_sj, r.min_scaled_jacobian);
        row.mean_sj_sum += r.mean_scaled_jacobian;
        const std::string name = c.shape.name + " [" + label(c.shape.sides) + "]";
        if (list && (r.inverted_quads > 0 || r.free_poor_quads > 0)) {
          const bool no_fold_free = qp::testing::no_fold_free_fill(topology, *boundary, r);
          std::fprintf(stderr, "%s %s: %s inverted %d free poor %d min %.3f%s\n", set.c_str(),
                       mode.name.c_str(), name.c_str(), r.inverted_quads, r.free_poor_quads,
                       r.min_scaled_jacobian, no_fold_free ? " (no fold-free fill exists)" : "");
        }
        if (!svg_dir.empty()) {
          std::string file = set + "_" + c.shape.name + "_" + label(c.shape.sides);
          for (char& ch : file) {
            if (ch == ' ' || ch == ',' || ch == '+') ch = '_';
          }
          std::ofstream(std::filesystem::path(svg_dir) / (file + "_" + mode.name + ".svg"))
              << svg(mesh, r);
        }
      }
      auto pct = [&](int k) { return 100.0 * k / std::max(1, row.inputs); };
      std::vector<double> t = row.micros;
      std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
      const double mean_t = std::accumulate(row.micros.begin(), row.micros.end(), 0.0) /
                            std::max<size_t>(1, row.micros.size());
      std::printf(
          "| %s | %s | %d | %.2f %% | %.1f %% | %lld (%d; %d) | %lld | %.3f | %.3f | %.1f, %.1f "
          "|\n",
          set.c_str(), mode.name.c_str(), row.inputs, pct(row.with_free_poor),
          pct(row.with_straight), row.inverted, row.with_inverted, row.impossible, row.forced,
          row.min_sj, row.mean_sj_sum / std::max(1, row.inputs), mean_t, t[t.size() / 2]);
      std::fflush(stdout);
    }
  }
  return 0;
}
