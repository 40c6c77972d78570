// Patch networks (docs/network.md): the counts program alone and the whole route (JSON in,
// counts, fill, weld, JSON out) on generated tilings of about 100, 1,000 and 10,000 patches
// and on cage files given on the command line (bench/network_cages.py writes Blender's);
// GLPK on the same integer programs; valences against Catmull-Clark; the regularity weight.
//   qp_network_bench [--table=timing|cc|regularity] [CAGE.obj ...]
// A plain program: it prints tables (bench/README.md keeps the figures).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "network_cages.h"
#include "qp/api/handlers.h"
#include "qp/core/network/cage_io.h"
#include "qp/core/network/counts.h"
#include "qp/core/network/network.h"
#include "qp/core/select/ilp.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Cage {
  std::string name;
  qp::NetworkRequest request;
};

// A third of the mean curve length: about three edges a curve.
double default_edge_length(const qp::NetworkRequest& r) {
  double sum = 0;
  long long n = 0;
  for (const auto& p : r.patches) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto& a = r.vertices[p[i]];
      const auto& b = r.vertices[p[(i + 1) % p.size()]];
      sum += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                       (a[2] - b[2]) * (a[2] - b[2]));
      ++n;
    }
  }
  return sum / static_cast<double>(n) / 3.0;
}

std::string body_of(const qp::NetworkRequest& r, double regularity = 0) {
  nlohmann::json j;
  j["vertices"] = nlohmann::json::array();
  for (const auto& v : r.vertices) j["vertices"].push_back({v[0], v[1], v[2]});
  j["patches"] = r.patches;
  j["edge_length"] = r.edge_length;
  if (regularity > 0) j["regularity"] = regularity;
  return j.dump();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The plain integer program in GLPK: x_c integer within 2 of its rounded target, d_c >= |x_c -
// t_c|, every patch total 2 k_p; the same optimum the exact program has.
qp::SparseOutcome glpk_counts(const qp::CountProblem& pb, int time_limit_ms) {
  using Rel = qp::LinearConstraint::Relation;
  qp::SparseProgram sp;
  const double inf = std::numeric_limits<double>::infinity();
  const int nc = static_cast<int>(pb.targets.size());
  for (int c = 0; c < nc; ++c) {
    const int r = std::max(1, static_cast<int>(std::lround(pb.targets[c])));
    sp.lower.push_back(std::max(1, r - 2));
    sp.upper.push_back(r + 2);
    sp.integer.push_back(1);
    sp.objective.push_back(0);
  }
  for (int c = 0; c < nc; ++c) {
    sp.lower.push_back(0);
    sp.upper.push_back(inf);
    sp.integer.push_back(0);
    sp.objective.push_back(1);
    sp.rows.push_back({{{c, 1}, {nc + c, -1}}, Rel::kLessEqual, pb.targets[c]});
    sp.rows.push_back({{{c, -1}, {nc + c, -1}}, Rel::kLessEqual, -pb.targets[c]});
  }
  for (const auto& list : pb.patch_curves) {
    const int k = static_cast<int>(sp.objective.size());
    sp.lower.push_back(0);
    sp.upper.push_back(inf);
    sp.integer.push_back(1);
    sp.objective.push_back(0);
    qp::SparseProgram::Row row;
    for (int c : list) row.terms.push_back({c, 1});
    row.terms.push_back({k, -2});
    row.relation = Rel::kEqual;
    sp.rows.push_back(row);
  }
  qp::SolveLimits limits;
  limits.time_limit_ms = time_limit_ms;
  return qp::solve_sparse_program(sp, limits);
}

// The welded mesh's curve vertices of valence 2 or above 5 (faces around them; on a border
// curve two more), and network vertices whose edges are not their curves (a patch corner
// with more than one quad).
struct WeldStats {
  int curve_two_or_six = 0;
  int corners_off = 0;
};
WeldStats weld_stats(const qp::NetworkRequest& r, const qp::NetworkSolution& s) {
  const std::size_t nv = s.mesh.vertices.size();
  std::vector<int> faces(nv, 0);
  std::vector<std::vector<int>> neighbours(r.vertices.size());
  for (const auto& f : s.mesh.faces) {
    for (int k = 0; k < 4; ++k) {
      ++faces[f[k]];
      for (int e : {f[(k + 1) % 4], f[(k + 3) % 4]}) {
        if (f[k] < static_cast<int>(r.vertices.size())) neighbours[f[k]].push_back(e);
      }
    }
  }
  std::vector<int> curves_at(r.vertices.size(), 0);
  WeldStats out;
  for (const auto& c : s.curves) {
    ++curves_at[c.ends[0]];
    ++curves_at[c.ends[1]];
    const int extra = c.patches[1] >= 0 ? 0 : 2;
    for (int k = 0; k < c.count - 1; ++k) {
      const int v = faces[c.first_vertex + k] + extra;
      if (v <= 2 || v >= 6) ++out.curve_two_or_six;
    }
  }
  for (std::size_t v = 0; v < r.vertices.size(); ++v) {
    auto& n = neighbours[v];
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    if (!n.empty() && static_cast<int>(n.size()) != curves_at[v]) ++out.corners_off;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Cage> cages;
  for (auto [nx, ny, name] : std::vector<std::tuple<int, int, const char*>>{
           {10, 10, "tiling_100"}, {32, 32, "tiling_1000"}, {100, 100, "tiling_10000"}}) {
    Cage c{name, qp::testing::grid_network(nx, ny, 0.25, 7, 0.15, 0.1)};
    c.request.edge_length = 0.3;
    cages.push_back(std::move(c));
  }
  cages.push_back({"cube_40", qp::testing::cube_network(13)});
  cages.back().request.edge_length = 0.3;
  std::string table;  // --table=timing|cc|regularity: that table alone
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--table=", 0) == 0) {
      table = arg.substr(8);
      continue;
    }
    auto cage = qp::read_cage(argv[i]);
    if (!cage) {
      std::fprintf(stderr, "%s: %s\n", argv[i], cage.error().message.c_str());
      return 1;
    }
    Cage c;
    c.name = argv[i];
    c.name = c.name.substr(c.name.find_last_of('/') + 1);
    c.request.vertices = cage->vertices;
    c.request.patches = cage->faces;
    c.request.edge_length = default_edge_length(c.request);
    cages.push_back(std::move(c));
  }

  qp::api::ApiConfig config;  // two threads: the calling one and one helper
  const auto wanted = [&](const char* name) { return table.empty() || table == name; };
  if (wanted("timing")) {
    std::printf("%-20s %7s %7s %9s %10s %10s %9s %9s %11s %8s\n", "cage", "patches", "curves",
                "counts_ms", "glpk", "all_in_ms", "faces", "MB_out", "irregular", "max_val");
    for (const Cage& c : cages) {
      auto graph = qp::build_network(c.request);
      if (!graph) {
        std::printf("%-20s %s\n", c.name.c_str(), graph.error().message.c_str());
        continue;
      }
      std::vector<double> times;
      qp::CountsResult counts;
      for (int rep = 0; rep < 5; ++rep) {
        const auto t = Clock::now();
        auto r = qp::solve_counts(graph->problem);
        times.push_back(seconds_since(t));
        counts = *r;
      }
      // GLPK on the same program, up to 10 s.
      char glpk[32] = "-";
      if (graph->problem.patch_curves.size() <= 1200) {
        const auto t = Clock::now();
        auto g = glpk_counts(graph->problem, 10'000);
        const double s = seconds_since(t);
        if (g.proven) {
          std::snprintf(glpk, sizeof glpk, "%.2fs%s", s,
                        std::abs(g.objective - counts.deviation) < 1e-5 ? "=" : "!=");
        } else {
          std::snprintf(glpk, sizeof glpk, ">10s");
        }
      }
      const std::string body = body_of(c.request);
      std::vector<double> all;
      std::size_t out_bytes = 0;
      nlohmann::json answer;
      for (int rep = 0; rep < 3; ++rep) {
        const auto t = Clock::now();
        auto r = qp::api::handle_network(body, config);
        all.push_back(seconds_since(t));
        out_bytes = r.body.size();
        if (rep == 0) answer = nlohmann::json::parse(r.body);
      }
      if (!answer.contains("mesh")) {
        std::printf("%-20s %s\n", c.name.c_str(), answer.dump().substr(0, 200).c_str());
        continue;
      }
      std::printf("%-20s %7zu %7zu %9.2f %10s %10.1f %9zu %9.2f %11d %8d\n", c.name.c_str(),
                  c.request.patches.size(), graph->curves.size(), 1e3 * median(times), glpk,
                  1e3 * median(all), answer["mesh"]["faces"].size(), out_bytes / 1e6,
                  answer["quality"]["irregular_vertices"].get<int>(),
                  answer["quality"]["max_valence"].get<int>());
    }
  }
  if (wanted("cc")) {
    std::printf(
        "\nvalences against Catmull-Clark (one step; its face points of N-gons have "
        "valence N)\n%-20s %12s %12s %12s %12s\n",
        "cage", "cc_irregular", "cc_max_val", "ours_irreg", "ours_max_val");
    for (const Cage& c : cages) {
      int cc_irregular = 0, cc_max = 4;
      for (const auto& p : c.request.patches) {
        const int n = static_cast<int>(p.size());
        if (n != 4) ++cc_irregular;
        cc_max = std::max(cc_max, n);
      }
      auto r = qp::api::handle_network(body_of(c.request), config);
      const auto a = nlohmann::json::parse(r.body);
      if (!a.contains("quality")) continue;
      std::printf("%-20s %12d %12d %12d %12d\n", c.name.c_str(), cc_irregular, cc_max,
                  a["quality"]["irregular_vertices"].get<int>(),
                  a["quality"]["max_valence"].get<int>());
    }
  }
  if (wanted("regularity")) {
    std::printf(
        "\nregularity weight (one thread): welded irregular vertices (curves and patch interiors), "
        "curve vertices of valence 2 or 6+, network vertices off their cage valence, the fills' "
        "irregularity, deviation, largest |count - target|, curves more than 1.5 edges off, mean "
        "scaled Jacobian, poor quads, "
        "gap to the lower bound, counts and all-in time\n");
    std::printf("%-20s %6s %7s %7s %6s %6s %8s %9s %6s %6s %6s %6s %7s %6s %9s %9s %4s\n", "cage",
                "w", "irreg", "curve26", "corner", "fills", "start", "deviation", "maxdev",
                "off1.5", "meanSJ", "poor", "gap", "moves", "counts_ms", "all_in_ms", "stop");
    for (const Cage& c : cages) {
      for (double w : {0.0, 0.1, 0.25, 0.5, 1.0, 2.0}) {
        qp::NetworkRequest r = c.request;
        r.regularity = w;
        auto graph = qp::build_network(r);
        if (!graph) continue;
        std::vector<double> count_times;
        qp::CountsResult counts;
        for (int rep = 0; rep < 3; ++rep) {
          qp::CountOptions options;
          options.irregularity = qp::fill_irregularity();
          const auto t = Clock::now();
          counts = *qp::solve_counts(graph->problem, options);
          count_times.push_back(seconds_since(t));
        }
        const auto t = Clock::now();
        auto s = qp::solve_network(r);
        const double all_in = seconds_since(t);
        if (!s) continue;
        const WeldStats ws = weld_stats(r, *s);
        double max_dev = 0;
        int far_off = 0;  // curves more than 1.5 edges off their target
        for (std::size_t k = 0; k < counts.counts.size(); ++k) {
          const double d = std::abs(counts.counts[k] - graph->problem.targets[k]);
          max_dev = std::max(max_dev, d);
          if (d > 1.5) ++far_off;
        }
        std::printf(
            "%-20s %6.2f %7d %7d %6d %6.0f %8.0f %9.2f %6.2f %6d %6.3f %6d %7.3f %6d %9.2f %9.1f "
            "%4d\n",
            c.name.c_str(), w, s->quality->irregular_vertices, ws.curve_two_or_six, ws.corners_off,
            counts.irregularity, counts.irregularity_start, counts.deviation, max_dev, far_off,
            s->quality->mean_scaled_jacobian, s->quality->poor_quads, counts.gap, counts.moves,
            1e3 * median(count_times), 1e3 * all_in, counts.stopped ? 1 : 0);
      }
    }
  }
  return 0;
}
