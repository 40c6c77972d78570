// Decomposition search with interior structure. Three steps:
//  1. Templates. The N-gon is drawn as a convex polygon inscribed in a circle with side lengths
//     proportional to the edge counts (the regular N-gon when none exists). It is split
//     recursively by straight chords between points inside the sides of a cell (original sides
//     or earlier chords, which gives interior T-junctions; two T-junctions at the same chord
//     vertex from both sides are a crossing) until every cell has at most six corners. A cell
//     with m corners splits into k + 2 and m - k + 2 corners, so the sum of (corners - 4) over
//     the cells stays N - 4 (the index theorem: chord ends inside sides are regular). Splits
//     are scored by how far the chord is from perpendicular where it lands, by balance, and by
//     whether the nominal side lengths of a finished cell fit its minimal pattern. The best few
//     first splits, each completed greedily (hexagons kept, or split into two pentagons), are
//     the templates.
//  2. One integer program per template (GLPK through ilp.h): the positions of the chord ends
//     along their sides, the chord edge counts and the junction positions along chords are the
//     variables, every cell's minimal pattern equations are constraints (4_0: opposite sides
//     equal; 5_0 in separatrix form l_k = r_{k-1} + r_{k+1}, r >= 0; 6_0 with one binary per
//     axis of its x strip), and the objective keeps singularities off the original boundary
//     (r_k = 0 puts the cell's singular vertex on side k), then off chords, then the counts
//     close to the drawn geometry (L1).
//  3. The solved templates are built (layout.cpp) and returned; decompose.cpp ranks them.
#include "decompose/chord_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <tuple>

#include "decompose/distinct_meshes.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/explore/explore.h"
#include "qp/core/quality/rank.h"
#include "qp/core/select/ilp.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"

namespace qp::detail {
namespace {

struct P2 {
  double x = 0, y = 0;
};
P2 operator-(P2 a, P2 b) { return {a.x - b.x, a.y - b.y}; }
P2 operator+(P2 a, P2 b) { return {a.x + b.x, a.y + b.y}; }
P2 operator*(P2 a, double s) { return {a.x * s, a.y * s}; }
double cross(P2 a, P2 b) { return a.x * b.y - a.y * b.x; }
double norm(P2 a) { return std::hypot(a.x, a.y); }

// Corners of a convex polygon inscribed in a circle with side i of length l_i (unit edges);
// the regular N-gon with the mean side length when the largest side is not shorter than the
// others together.
std::vector<P2> reference_polygon(const std::vector<int>& l) {
  const int n = static_cast<int>(l.size());
  double sum = 0;
  int big = 0;
  for (int i = 0; i < n; ++i) {
    sum += l[i];
    if (l[i] > l[big]) big = i;
  }
  const double lmax = l[big];
  std::vector<double> arc(n, 2 * std::numbers::pi / n);
  if (lmax < sum - lmax) {
    auto half_angles = [&](double r, bool skip_big) {
      double s = 0;
      for (int i = 0; i < n; ++i) {
        if (skip_big && i == big) continue;
        s += 2 * std::asin(std::min(1.0, l[i] / (2 * r)));
      }
      return s;
    };
    const double r0 = lmax / 2;
    const bool centre_inside = half_angles(r0, false) >= 2 * std::numbers::pi;
    // Centre inside: sum of all arcs = 2 pi. Outside: the big side's arc is above pi, and the
    // other arcs add up to its supplement-side angle.
    auto g = [&](double r) {
      return centre_inside ? half_angles(r, false) - 2 * std::numbers::pi
                           : half_angles(r, true) - 2 * std::asin(std::min(1.0, lmax / (2 * r)));
    };
    double lo = r0, hi = std::max(r0 * 2, sum);
    if (!centre_inside) {
      while (g(hi) < 0 && hi < 1e9) hi *= 2;
    }
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      const bool below = centre_inside ? g(mid) > 0 : g(mid) < 0;
      (below ? lo : hi) = mid;
    }
    const double r = 0.5 * (lo + hi);
    double others = 0;
    for (int i = 0; i < n; ++i) {
      arc[i] = 2 * std::asin(std::min(1.0, l[i] / (2 * r)));
      if (i != big) others += arc[i];
    }
    if (!centre_inside) arc[big] = 2 * std::numbers::pi - others;
    std::vector<P2> out(n);
    double theta = -std::numbers::pi / 2 - arc[0] / 2;
    for (int i = 0; i < n; ++i) {
      out[i] = {r * std::cos(theta), r * std::sin(theta)};
      theta += arc[i];
    }
    return out;
  }
  const double r = (sum / n) / (2 * std::sin(std::numbers::pi / n));
  std::vector<P2> out(n);
  for (int i = 0; i < n; ++i) {
    const double theta = 2 * std::numbers::pi * i / n - std::numbers::pi / 2 - std::numbers::pi / n;
    out[i] = {r * std::cos(theta), r * std::sin(theta)};
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Templates.

enum class NodeKind { kCorner, kBoundary, kJunction };

struct Node {
  NodeKind kind = NodeKind::kCorner;
  int side = 0;        // corner: its index; boundary: the side it lies inside
  int chord = -1;      // junction: the chord it lies on
  bool left = true;    // junction: the new chord leaves on the left of that chord
  double nominal = 0;  // boundary: integer offset from the side's start; junction: fraction
  P2 pos;
};

struct TChord {
  int from = 0, to = 0;
  double length = 0;  // drawn length in edges
};

// A cell side from corners[k] to corners[k+1] runs along a boundary side or a chord.
struct Support {
  bool on_chord = false;
  int index = 0;     // side or chord
  bool left = true;  // on a chord: the cell lies on its left (walks it from -> to)
};

struct Cell {
  std::vector<int> corners;  // node ids, counter-clockwise
  std::vector<Support> sides;
};

struct Template {
  std::vector<Node> nodes;
  std::vector<TChord> chords;
  std::vector<Cell> cells;
  double score = 0;
};

class TemplateBuilder {
 public:
  explicit TemplateBuilder(const std::vector<int>& sides)
      : sides_(sides), n_(static_cast<int>(sides.size())), corners_(reference_polygon(sides)) {}

  Template root() const {
    Template t;
    Cell c;
    for (int i = 0; i < n_; ++i) {
      Node nd;
      nd.kind = NodeKind::kCorner;
      nd.side = i;
      nd.pos = corners_[i];
      t.nodes.push_back(nd);
      c.corners.push_back(i);
      c.sides.push_back({false, i, true});
    }
    t.cells.push_back(std::move(c));
    return t;
  }

  // One split of cell `ci` between its sides i and j at values vi, vj (integer offsets on
  // boundary sides, fractions on chords).
  struct Split {
    int i = 0, j = 0;
    double vi = 0, vj = 0;
    double score = 0;
  };

  // Candidate values on side k of cell c: integer offsets strictly inside on a boundary side,
  // fractions strictly inside on a chord (when the drawn chord leaves room for a vertex).
  std::vector<double> candidates(const Template& t, const Cell& c, int k) const {
    const int m = static_cast<int>(c.corners.size());
    const Support& s = c.sides[k];
    const int a = c.corners[k], b = c.corners[(k + 1) % m];
    std::vector<double> out;
    static constexpr double kFractions[] = {0.5, 1.0 / 3, 2.0 / 3};
    if (!s.on_chord) {
      const double oa = boundary_offset(t, a, s.index), ob = boundary_offset(t, b, s.index);
      if (ob - oa < 2) return out;
      for (double f : kFractions) {
        double v = std::round(oa + (ob - oa) * f);
        v = std::clamp(v, oa + 1, ob - 1);
        if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
      }
      return out;
    }
    const double fa = chord_fraction(t, a, s.index), fb = chord_fraction(t, b, s.index);
    if (std::abs(fb - fa) * t.chords[s.index].length < 1.5) return out;
    for (double f : kFractions) out.push_back(fa + (fb - fa) * f);
    return out;
  }

  // Score of a split (lower is better), +inf when it is not allowed.
  double split_score(const Template& t, const Cell& c, int i, int j, double vi, double vj) const {
    const int m = static_cast<int>(c.corners.size());
    const P2 p = point_on(t, c.sides[i], vi), q = point_on(t, c.sides[j], vj);
    const P2 chord = q - p;
    const double len = norm(chord);
    if (len < 1e-9) return std::numeric_limits<double>::infinity();
    auto angle_penalty = [&](const Support& s) {
      const P2 d = support_direction(t, s);
      const double sine = std::abs(cross(d, chord)) / (norm(d) * len);
      return 2 * (1 - sine);
    };
    double score = angle_penalty(c.sides[i]) + angle_penalty(c.sides[j]);
    // The two children's nominal sides.
    std::vector<double> one, two;
    one.push_back(support_length(t, c, i, vi, false));
    for (int k = i + 1; k < j; ++k) one.push_back(side_length(t, c, k));
    one.push_back(support_length(t, c, j, vj, true));
    one.push_back(len);
    two.push_back(support_length(t, c, j, vj, false));
    for (int k = j + 1; k < i + m; ++k) two.push_back(side_length(t, c, k % m));
    two.push_back(support_length(t, c, i, vi, true));
    two.push_back(len);
    score += 0.15 * std::abs(static_cast<double>(one.size()) - static_cast<double>(two.size()));
    score += fit_penalty(one) + fit_penalty(two);
    return score;
  }

  // How far nominal side lengths are from admitting the minimal pattern with the singular
  // vertices inside (0 when they do; large cells are split later, 0).
  static double fit_penalty(const std::vector<double>& l) {
    const int m = static_cast<int>(l.size());
    double sum = 0;
    for (double x : l) sum += x;
    if (m == 4) return 0.5 * (std::abs(l[0] - l[2]) + std::abs(l[1] - l[3]));
    if (m == 5) {
      double pen = 0;
      for (int k = 0; k < 5; ++k) {
        const double r = l[(k + 4) % 5] + l[k] + l[(k + 1) % 5] - sum / 2;
        pen += std::max(0.0, 1 - r);
      }
      return pen;
    }
    if (m == 6) {
      // Per axis the penalty is convex in the strip width x (a sum of hinges of affine
      // functions): a ternary search over the integers finds its minimum.
      double best = std::numeric_limits<double>::infinity();
      double top = 0;
      for (double x : l) top = std::max(top, x);
      for (int a = 0; a < 3; ++a) {
        auto pen = [&](int x) {
          double b[6];
          for (int s = 0; s < 6; ++s) b[s] = l[s] - 1 - ((s % 3 == a) ? x : 0);
          // Two triangles: b_s = p_{s-1} + p_{s+1} within each parity class.
          double sum = 0;
          for (int s = 0; s < 6; ++s) {
            const double p = (b[(s + 1) % 6] + b[(s + 5) % 6] - b[(s + 3) % 6]) / 2;
            sum += std::max(0.0, 1 - p);
          }
          return sum;
        };
        int lo = 0, hi = static_cast<int>(top);
        while (hi - lo > 2) {
          const int m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
          if (pen(m1) <= pen(m2)) {
            hi = m2;
          } else {
            lo = m1;
          }
        }
        for (int x = lo; x <= hi; ++x) best = std::min(best, pen(x));
      }
      return best;
    }
    return 0;
  }

  void apply(Template& t, int ci, const Split& s) const {
    const Cell c = t.cells[ci];
    const int m = static_cast<int>(c.corners.size());
    const int p = add_node(t, c.sides[s.i], s.vi);
    const int q = add_node(t, c.sides[s.j], s.vj);
    const int chord = static_cast<int>(t.chords.size());
    t.chords.push_back({p, q, norm(t.nodes[q].pos - t.nodes[p].pos)});
    Cell one, two;
    one.corners.push_back(p);
    one.sides.push_back(c.sides[s.i]);
    for (int k = s.i + 1; k <= s.j; ++k) {
      one.corners.push_back(c.corners[k]);
      one.sides.push_back(c.sides[k]);
    }
    // The last boundary piece (on side j) ends at q; then the chord back from q to p.
    one.corners.push_back(q);
    one.sides.back() = c.sides[s.j];
    one.sides.push_back({true, chord, false});
    two.corners.push_back(q);
    two.sides.push_back(c.sides[s.j]);
    for (int k = s.j + 1; k <= s.i + m; ++k) {
      two.corners.push_back(c.corners[k % m]);
      two.sides.push_back(c.sides[k % m]);
    }
    two.corners.push_back(p);
    two.sides.back() = c.sides[s.i];
    two.sides.push_back({true, chord, true});
    t.cells[ci] = std::move(one);
    t.cells.push_back(std::move(two));
    t.score += s.score;
  }

  // The best split of cell ci with children sizes allowed by `allow` (by k = j - i).
  template <class Allow>
  std::optional<Split> best_split(const Template& t, int ci, Allow allow) const {
    const Cell& c = t.cells[ci];
    const int m = static_cast<int>(c.corners.size());
    std::optional<Split> best;
    for (int i = 0; i < m; ++i) {
      const auto ci_values = candidates(t, c, i);
      if (ci_values.empty()) continue;
      for (int j = i + 2; j < m; ++j) {
        if (!allow(j - i, m)) continue;
        for (double vi : ci_values) {
          for (double vj : candidates(t, c, j)) {
            const double sc = split_score(t, c, i, j, vi, vj);
            if (!best || sc < best->score) best = Split{i, j, vi, vj, sc};
          }
        }
      }
    }
    return best;
  }

  // Every allowed split of cell ci, best first, the best one per pair of sides.
  template <class Allow>
  std::vector<Split> splits(const Template& t, int ci, Allow allow) const {
    const Cell& c = t.cells[ci];
    const int m = static_cast<int>(c.corners.size());
    std::vector<Split> out;
    for (int i = 0; i < m; ++i) {
      const auto ci_values = candidates(t, c, i);
      for (int j = i + 2; j < m && !ci_values.empty(); ++j) {
        if (!allow(j - i, m)) continue;
        std::optional<Split> best;
        for (double vi : ci_values) {
          for (double vj : candidates(t, c, j)) {
            const double sc = split_score(t, c, i, j, vi, vj);
            if (!best || sc < best->score) best = Split{i, j, vi, vj, sc};
          }
        }
        if (best && std::isfinite(best->score)) out.push_back(*best);
      }
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const Split& a, const Split& b) { return a.score < b.score; });
    return out;
  }

  // Splits every cell above six corners (and, with split_hexagons, every hexagon with room
  // into two pentagons) greedily. False when a cell above six corners has no room for a chord.
  bool complete(Template& t, bool split_hexagons) const {
    std::set<int> kept;  // hexagons without room for a pentagon split
    for (int guard = 0; guard < 128; ++guard) {
      int open = -1;
      for (size_t ci = 0; ci < t.cells.size() && open < 0; ++ci) {
        const int m = static_cast<int>(t.cells[ci].corners.size());
        if (m >= 7 || (m == 6 && split_hexagons && !kept.count(static_cast<int>(ci)))) {
          open = static_cast<int>(ci);
        }
      }
      if (open < 0) return true;
      const int m = static_cast<int>(t.cells[open].corners.size());
      std::optional<Split> s;
      if (m == 6) {
        s = best_split(t, open, [](int k, int) { return k == 3; });
        if (!s) {
          kept.insert(open);
          continue;
        }
      } else {
        s = best_split(t, open, [](int k, int mm) { return k >= 3 && mm - k >= 3; });
        if (!s) return false;
      }
      apply(t, open, *s);
    }
    return false;
  }

  // Final score: the splits' scores plus the fit of every finished cell.
  double final_score(const Template& t) const {
    double s = t.score;
    for (const auto& c : t.cells) {
      std::vector<double> l;
      for (size_t k = 0; k < c.corners.size(); ++k)
        l.push_back(side_length(t, c, static_cast<int>(k)));
      s += fit_penalty(l);
    }
    return s;
  }

  const std::vector<int>& sides() const { return sides_; }

 private:
  double boundary_offset(const Template& t, int node, int side) const {
    const Node& nd = t.nodes[node];
    if (nd.kind == NodeKind::kCorner) return nd.side == side ? 0.0 : sides_[side];
    return nd.nominal;
  }
  static double chord_fraction(const Template& t, int node, int chord) {
    if (node == t.chords[chord].from) return 0;
    if (node == t.chords[chord].to) return 1;
    return t.nodes[node].nominal;
  }
  P2 point_on(const Template& t, const Support& s, double v) const {
    if (!s.on_chord) {
      const P2 a = corners_[s.index], b = corners_[(s.index + 1) % n_];
      return a + (b - a) * (v / sides_[s.index]);
    }
    const TChord& c = t.chords[s.index];
    const P2 a = t.nodes[c.from].pos, b = t.nodes[c.to].pos;
    return a + (b - a) * v;
  }
  P2 support_direction(const Template& t, const Support& s) const {
    if (!s.on_chord) return corners_[(s.index + 1) % n_] - corners_[s.index];
    const TChord& c = t.chords[s.index];
    return t.nodes[c.to].pos - t.nodes[c.from].pos;
  }
  // Nominal length of cell side k.
  double side_length(const Template& t, const Cell& c, int k) const {
    const int m = static_cast<int>(c.corners.size());
    const Support& s = c.sides[k];
    const int a = c.corners[k], b = c.corners[(k + 1) % m];
    if (!s.on_chord) return boundary_offset(t, b, s.index) - boundary_offset(t, a, s.index);
    return std::abs(chord_fraction(t, b, s.index) - chord_fraction(t, a, s.index)) *
           t.chords[s.index].length;
  }
  // Length of the piece of cell side k from value v to its end (to_start false) or from its
  // start to v (to_start true).
  double support_length(const Template& t, const Cell& c, int k, double v, bool to_start) const {
    const int m = static_cast<int>(c.corners.size());
    const Support& s = c.sides[k];
    const int a = c.corners[k], b = c.corners[(k + 1) % m];
    if (!s.on_chord) {
      return to_start ? v - boundary_offset(t, a, s.index) : boundary_offset(t, b, s.index) - v;
    }
    const double fa = chord_fraction(t, a, s.index), fb = chord_fraction(t, b, s.index);
    return (to_start ? std::abs(v - fa) : std::abs(fb - v)) * t.chords[s.index].length;
  }
  int add_node(Template& t, const Support& s, double v) const {
    Node nd;
    if (!s.on_chord) {
      nd.kind = NodeKind::kBoundary;
      nd.side = s.index;
    } else {
      nd.kind = NodeKind::kJunction;
      nd.chord = s.index;
      nd.left = s.left;
    }
    nd.nominal = v;
    nd.pos = point_on(t, s, v);
    t.nodes.push_back(nd);
    return static_cast<int>(t.nodes.size()) - 1;
  }

  std::vector<int> sides_;
  int n_;
  std::vector<P2> corners_;
};

// Structural identity of a template (for de-duplication).
std::vector<double> signature(const Template& t) {
  std::vector<double> out;
  for (const auto& nd : t.nodes) {
    out.insert(out.end(), {static_cast<double>(nd.kind), static_cast<double>(nd.side),
                           static_cast<double>(nd.chord), nd.left ? 1.0 : 0.0, nd.nominal});
  }
  for (const auto& c : t.chords) out.insert(out.end(), {-1.0, double(c.from), double(c.to)});
  return out;
}

std::vector<Template> make_templates(const std::vector<int>& sides, int count) {
  const int n = static_cast<int>(sides.size());
  TemplateBuilder builder(sides);
  Template root = builder.root();
  // The first split: every pair of sides with room; above six corners both children must be
  // smaller than the patch, for N = 5 and 6 any cut into cells of at least four corners.
  auto allow_root = [n](int k, int m) {
    if (n >= 7) return k >= 3 && m - k >= 3;
    return k >= 2 && m - k >= 2;
  };
  const auto firsts = builder.splits(root, 0, allow_root);
  std::vector<Template> out;
  std::set<std::vector<double>> seen;
  const int roots = std::max(1, count / 2);
  for (size_t r = 0; r < firsts.size() && static_cast<int>(r) < roots; ++r) {
    for (bool split_hexagons : {false, true}) {
      Template t = root;
      builder.apply(t, 0, firsts[r]);
      if (!builder.complete(t, split_hexagons)) continue;
      t.score = builder.final_score(t);
      if (seen.insert(signature(t)).second) out.push_back(std::move(t));
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Template& a, const Template& b) { return a.score < b.score; });
  if (static_cast<int>(out.size()) > count) out.resize(count);
  return out;
}

// ---------------------------------------------------------------------------------------
// The integer program of a template.

// A linear expression: sum coeff * var + constant.
struct Expr {
  std::map<int, int> terms;
  long long constant = 0;
  Expr& add(int var, int coeff) {
    if ((terms[var] += coeff) == 0) terms.erase(var);
    return *this;
  }
  Expr& operator+=(const Expr& o) {
    for (const auto& [v, c] : o.terms) add(v, c);
    constant += o.constant;
    return *this;
  }
  Expr operator-() const {
    Expr e;
    for (const auto& [v, c] : terms) e.terms[v] = -c;
    e.constant = -constant;
    return e;
  }
};
Expr operator-(Expr a, const Expr& b) {
  a += -b;
  return a;
}
Expr operator+(Expr a, const Expr& b) {
  a += b;
  return a;
}
Expr var_expr(int v) {
  Expr e;
  e.terms[v] = 1;
  return e;
}
Expr const_expr(long long c) {
  Expr e;
  e.constant = c;
  return e;
}

class ProgramBuilder {
 public:
  int new_var(long long lo, long long hi, double cost) {
    lower_.push_back(lo);
    upper_.push_back(hi);
    cost_.push_back(cost);
    return static_cast<int>(lower_.size()) - 1;
  }
  // expr (relation) 0.
  void row(const Expr& e, LinearConstraint::Relation rel) { rows_.push_back({e, rel}); }
  void equal(const Expr& a, const Expr& b) { row(a - b, LinearConstraint::Relation::kEqual); }
  void at_least(const Expr& a, const Expr& b) {
    row(a - b, LinearConstraint::Relation::kGreaterEqual);
  }
  void at_most(const Expr& a, const Expr& b) { row(a - b, LinearConstraint::Relation::kLessEqual); }
  // A variable d >= |e| with objective weight `cost`.
  void absolute(const Expr& e, double cost, long long bound) {
    const int d = new_var(0, bound, cost);
    at_least(var_expr(d), e);
    at_least(var_expr(d), -e);
  }

  IntegerProgram program() const {
    IntegerProgram ip = IntegerProgram::with_vars(static_cast<int>(lower_.size()));
    ip.lower = lower_;
    ip.upper = upper_;
    ip.objective = cost_;
    ip.maximize = false;
    for (const auto& [e, rel] : rows_) {
      LinearConstraint r;
      r.relation = rel;
      r.coeffs.assign(ip.num_vars, 0);
      for (const auto& [v, c] : e.terms) r.coeffs[v] = c;
      r.rhs = static_cast<int>(-e.constant);
      ip.rows.push_back(std::move(r));
    }
    return ip;
  }

 private:
  std::vector<long long> lower_, upper_;
  std::vector<double> cost_;
  std::vector<std::pair<Expr, LinearConstraint::Relation>> rows_;
};

constexpr double kBoundarySingularityCost = 100;  // a singular vertex on an original side
constexpr double kChordSingularityCost = 25;      // on a chord (interior of the merged mesh)

struct Solved {
  std::vector<long long> node_value;  // boundary: offset; junction: position along its chord
  std::vector<long long> chord_edges;
  std::vector<int> hexagon_axis;  // per cell: axis of the 6_0 strip, -1 otherwise
  std::vector<long long> hexagon_x;
};

// `time_limit_ms` bounds GLPK's branch and bound (the best point found so far is used).
// Nodes of GLPK's default branching before a template's program is started again with the
// other rule (SolveLimits::switch_after_nodes).
// Most programs the default settles do so in far fewer (the largest seen on random inputs of
// up to 16 sides: about 1,000 nodes; most below 100).
constexpr int kSwitchAfterNodes = 200;

std::optional<Solved> solve_template(const Template& t, const std::vector<int>& sides,
                                     int time_limit_ms) {
  long long total = 0;
  for (int l : sides) total += l;
  const long long big = 4 * total + 8;
  ProgramBuilder pb;
  std::vector<int> node_var(t.nodes.size(), -1), chord_var(t.chords.size(), -1);
  for (size_t c = 0; c < t.chords.size(); ++c) chord_var[c] = pb.new_var(1, big, 0);
  for (size_t k = 0; k < t.nodes.size(); ++k) {
    const Node& nd = t.nodes[k];
    if (nd.kind == NodeKind::kBoundary) node_var[k] = pb.new_var(1, sides[nd.side] - 1, 0);
    if (nd.kind == NodeKind::kJunction) node_var[k] = pb.new_var(1, big, 0);
  }
  auto boundary_offset = [&](int node, int side) {
    const Node& nd = t.nodes[node];
    if (nd.kind == NodeKind::kCorner) return const_expr(nd.side == side ? 0 : sides[side]);
    return var_expr(node_var[node]);
  };
  auto chord_offset = [&](int node, int chord) {
    if (node == t.chords[chord].from) return const_expr(0);
    if (node == t.chords[chord].to) return var_expr(chord_var[chord]);
    return var_expr(node_var[node]);
  };
  // Order along every side and every side of every chord; keep near the drawing.
  std::map<int, std::vector<std::pair<double, int>>> on_side;
  std::map<std::pair<int, bool>, std::vector<std::pair<double, int>>> on_chord;
  for (size_t k = 0; k < t.nodes.size(); ++k) {
    const Node& nd = t.nodes[k];
    if (nd.kind == NodeKind::kBoundary)
      on_side[nd.side].push_back({nd.nominal, static_cast<int>(k)});
    if (nd.kind == NodeKind::kJunction) {
      on_chord[{nd.chord, nd.left}].push_back({nd.nominal, static_cast<int>(k)});
    }
  }
  for (auto& [s, list] : on_side) {
    std::sort(list.begin(), list.end());
    for (size_t k = 1; k < list.size(); ++k) {
      pb.at_least(var_expr(node_var[list[k].second]) - var_expr(node_var[list[k - 1].second]),
                  const_expr(1));
    }
    for (const auto& [nominal, node] : list) {
      pb.absolute(var_expr(node_var[node]) - const_expr(std::llround(nominal)), 1, big);
    }
  }
  for (auto& [key, list] : on_chord) {
    std::sort(list.begin(), list.end());
    const int len = chord_var[key.first];
    for (size_t k = 1; k < list.size(); ++k) {
      pb.at_least(var_expr(node_var[list[k].second]) - var_expr(node_var[list[k - 1].second]),
                  const_expr(1));
    }
    pb.at_least(var_expr(len) - var_expr(node_var[list.back().second]), const_expr(1));
    for (const auto& [nominal, node] : list) {
      // Near the drawn position: the fraction of the drawn chord length.
      const long long target = std::max(1LL, std::llround(nominal * t.chords[key.first].length));
      pb.absolute(var_expr(node_var[node]) - const_expr(target), 1, big);
    }
  }
  for (size_t c = 0; c < t.chords.size(); ++c) {
    pb.absolute(var_expr(chord_var[c]) - const_expr(std::max(1L, std::lround(t.chords[c].length))),
                1, big);
  }
  std::vector<std::array<int, 3>> axis_vars(t.cells.size(), {-1, -1, -1});
  std::vector<std::array<int, 3>> x_vars(t.cells.size(), {-1, -1, -1});
  for (size_t ci = 0; ci < t.cells.size(); ++ci) {
    const Cell& c = t.cells[ci];
    const int m = static_cast<int>(c.corners.size());
    std::vector<Expr> e(m);
    std::vector<double> cost(m);
    for (int k = 0; k < m; ++k) {
      const Support& s = c.sides[k];
      const int a = c.corners[k], b = c.corners[(k + 1) % m];
      if (!s.on_chord) {
        e[k] = boundary_offset(b, s.index) - boundary_offset(a, s.index);
        cost[k] = kBoundarySingularityCost;
      } else {
        e[k] = s.left ? chord_offset(b, s.index) - chord_offset(a, s.index)
                      : chord_offset(a, s.index) - chord_offset(b, s.index);
        cost[k] = kChordSingularityCost;
      }
    }
    if (m == 4) {
      pb.equal(e[0], e[2]);
      pb.equal(e[1], e[3]);
    } else if (m == 5) {
      std::array<int, 5> r;
      for (int k = 0; k < 5; ++k) r[k] = pb.new_var(0, big, 0);
      for (int k = 0; k < 5; ++k) {
        pb.equal(e[k], var_expr(r[(k + 4) % 5]) + var_expr(r[(k + 1) % 5]));
        const int y = pb.new_var(0, 1, cost[k]);
        pb.at_least(var_expr(r[k]) + var_expr(y), const_expr(1));
      }
    } else if (m == 6) {
      std::array<int, 6> p;
      for (int k = 0; k < 6; ++k) p[k] = pb.new_var(0, big, 0);
      Expr one_axis;
      for (int a = 0; a < 3; ++a) {
        x_vars[ci][a] = pb.new_var(0, big, 0);
        axis_vars[ci][a] = pb.new_var(0, 1, 0);
        one_axis.add(axis_vars[ci][a], 1);
        Expr cap;
        cap.add(axis_vars[ci][a], static_cast<int>(big));
        pb.at_most(var_expr(x_vars[ci][a]), cap);
      }
      pb.equal(one_axis, const_expr(1));
      for (int k = 0; k < 6; ++k) {
        Expr rhs = var_expr(p[(k + 5) % 6]);
        rhs.add(p[(k + 1) % 6], 1).add(x_vars[ci][k % 3], 1);
        rhs.constant = 1;
        pb.equal(e[k], rhs);
        // p_k = 0 leaves a singular corner on side k unless the strip runs along that axis.
        const int y = pb.new_var(0, 1, cost[k]);
        pb.at_least(var_expr(p[k]) + var_expr(y) + var_expr(axis_vars[ci][k % 3]), const_expr(1));
      }
    } else {
      return std::nullopt;
    }
  }
  SolveLimits limits;
  limits.relative_gap = 0.02;
  limits.time_limit_ms = time_limit_ms;
  limits.switch_after_nodes = kSwitchAfterNodes;
  auto sol = solve_integer_program_within(pb.program(), limits);
  if (!sol) return std::nullopt;
  Solved out;
  out.node_value.assign(t.nodes.size(), 0);
  for (size_t k = 0; k < t.nodes.size(); ++k) {
    if (node_var[k] >= 0) out.node_value[k] = (*sol)[node_var[k]];
  }
  for (size_t c = 0; c < t.chords.size(); ++c) out.chord_edges.push_back((*sol)[chord_var[c]]);
  out.hexagon_axis.assign(t.cells.size(), -1);
  out.hexagon_x.assign(t.cells.size(), 0);
  for (size_t ci = 0; ci < t.cells.size(); ++ci) {
    for (int a = 0; a < 3; ++a) {
      if (axis_vars[ci][a] >= 0 && (*sol)[axis_vars[ci][a]] == 1) {
        out.hexagon_axis[ci] = a;
        out.hexagon_x[ci] = (*sol)[x_vars[ci][a]];
      }
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Part choices.

// Any choice for the sides (the paper's default, or a lower-count pattern that fits).
PatternChoice fallback_choice(const std::vector<int>& sides) {
  auto def = select_default(sides);
  if (!def) throw std::logic_error("no catalogue pattern for a part: " + def.error().message);
  return *def;
}

std::optional<PatternChoice> minimal_choice(const std::vector<int>& l, int axis, long long x) {
  const int m = static_cast<int>(l.size());
  if (m == 4) {
    if (l[0] != l[2] || l[1] != l[3]) return std::nullopt;
    return PatternChoice{0, 0, {l[1] - 1, l[0] - 1}};
  }
  if (m == 5) {
    const Pattern* p = find_pattern(5, 0);
    for (int r = 0; r < 5; ++r) {
      const auto lp = permute_sides(l, r);
      long long b[5], sum = 0;
      for (int s = 0; s < 5; ++s) sum += b[s] = lp[s] - p->constant[s];
      if (sum % 2 != 0) return std::nullopt;
      // b_s = v_{s-1} + v_{s+1}: v_j = b_{j-1} + b_j + b_{j+1} - sum / 2.
      std::vector<long long> v(5);
      bool ok = true;
      for (int j = 0; j < 5; ++j) {
        v[j] = b[(j + 4) % 5] + b[j] + b[(j + 1) % 5] - sum / 2;
        ok = ok && v[j] >= 0;
      }
      if (ok && satisfies_equations(*p, lp, v)) return PatternChoice{0, r, v};
    }
    return std::nullopt;
  }
  if (m == 6 && axis >= 0) {
    const Pattern* p = find_pattern(6, 0);
    const auto lp = permute_sides(l, axis);
    long long b[6];
    for (int s = 0; s < 6; ++s) b[s] = lp[s] - 1 - ((s % 3 == 0) ? x : 0);
    std::vector<long long> v(7);
    for (int s = 0; s < 6; ++s) {
      const long long twice = b[(s + 1) % 6] + b[(s + 5) % 6] - b[(s + 3) % 6];
      if (twice < 0 || twice % 2 != 0) return std::nullopt;
      v[s] = twice / 2;
    }
    v[6] = x;
    if (!satisfies_equations(*p, lp, v)) return std::nullopt;
    return PatternChoice{0, axis, v};
  }
  return std::nullopt;
}

}  // namespace

Result<std::vector<Decomposition>> chord_search(const std::vector<int>& sides, const Limits& limits,
                                                const ChordSearchOptions& options) {
  const int n = static_cast<int>(sides.size());
  std::vector<Decomposition> out;
  if (n < 5) return out;
  std::vector<int> corner_pos(n);
  int total = 0;
  for (int i = 0; i < n; ++i) {
    corner_pos[i] = total;
    total += sides[i];
  }
  DistinctMeshes distinct;
  int at_bound = 0, off_sides = 0;
  // Solves template t and adds its layout; false when the deadline passed.
  auto run = [&](const Template& t) -> bool {
    if (options.deadline.expired()) return false;
    // At most 250 ms per program, and never past the deadline.
    int budget_ms = 250;
    if (options.deadline.is_set()) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            options.deadline.at() - Deadline::Clock::now())
                            .count();
      budget_ms = static_cast<int>(std::clamp<long long>(left, 1, budget_ms));
    }
    auto solved = solve_template(t, sides, budget_ms);
    if (!solved) return true;
    // The layout: chord ends and counts from the program.
    std::vector<int> base(t.chords.size() + 1, total);
    for (size_t c = 0; c < t.chords.size(); ++c) {
      base[c + 1] = base[c] + static_cast<int>(solved->chord_edges[c]) - 1;
    }
    auto end_of = [&](int node) {
      const Node& nd = t.nodes[node];
      switch (nd.kind) {
        case NodeKind::kCorner:
          return ChordEnd::boundary(corner_pos[nd.side]);
        case NodeKind::kBoundary:
          return ChordEnd::boundary(corner_pos[nd.side] +
                                    static_cast<int>(solved->node_value[node]));
        case NodeKind::kJunction:
          break;
      }
      return ChordEnd::on_chord(nd.chord, static_cast<int>(solved->node_value[node]), nd.left);
    };
    auto vertex_of = [&](int node) {
      const ChordEnd e = end_of(node);
      return e.kind == ChordEnd::Kind::kBoundary ? e.vertex : base[e.chord] + e.at - 1;
    };
    DecompositionLayout layout;
    for (size_t c = 0; c < t.chords.size(); ++c) {
      layout.chords.push_back({end_of(t.chords[c].from), end_of(t.chords[c].to),
                               static_cast<int>(solved->chord_edges[c])});
    }
    std::map<std::vector<int>, int> cell_of;  // sorted corner vertices -> cell
    for (size_t ci = 0; ci < t.cells.size(); ++ci) {
      std::vector<int> key;
      for (int node : t.cells[ci].corners) key.push_back(vertex_of(node));
      std::sort(key.begin(), key.end());
      cell_of[key] = static_cast<int>(ci);
    }
    PartChooser chooser = [&](const std::vector<int>& part_sides, const std::vector<int>& corners) {
      std::vector<int> key = corners;
      std::sort(key.begin(), key.end());
      auto it = cell_of.find(key);
      if (it != cell_of.end()) {
        const int ci = it->second;
        const Cell& c = t.cells[ci];
        // The part starts at template corner `shift`: part side i is cell side i + shift.
        int shift = 0;
        while (shift < static_cast<int>(c.corners.size()) &&
               vertex_of(c.corners[shift]) != corners[0]) {
          ++shift;
        }
        const int axis =
            solved->hexagon_axis[ci] < 0 ? -1 : ((solved->hexagon_axis[ci] - shift) % 3 + 3) % 3;
        if (auto choice = minimal_choice(part_sides, axis, solved->hexagon_x[ci])) return *choice;
      }
      return fallback_choice(part_sides);
    };
    auto built = build_layout(sides, layout, limits, &chooser);
    if (!built) return true;  // e.g. a mesh over the size cap
    const auto& topo = built->topology;
    if (!distinct.add(topo, static_cast<int>(out.size()),
                      [&](int id) -> const Topology& { return out[id].topology; })) {
      return true;
    }
    // At the index bound; off the sides too when no singularity lies on a side (rank.h ranks
    // those first).
    int max_valence = 4;
    for (const auto& s : topo.singularities) max_valence = std::max(max_valence, s.valence);
    if (max_valence <= 5 && built->irregular_count == n - 4) {
      ++at_bound;
      if (side_singularities(topo) == 0) ++off_sides;
    }
    out.push_back(std::move(*built));
    return true;
  };
  const auto templates = make_templates(sides, options.templates);
  if (!options.extra) {
    for (const Template& t : templates) {
      if (!run(t)) return deadline_error("decomposition search");
      if (at_bound >= options.wanted && off_sides > 0) break;
    }
    return out;
  }
  // More templates (other first splits), until the first that keeps every singularity off the
  // sides at the bound.
  std::set<std::vector<double>> tried;
  for (const Template& t : templates) tried.insert(signature(t));
  for (const Template& t : make_templates(sides, options.more_templates)) {
    if (tried.count(signature(t))) continue;
    if (!run(t)) return deadline_error("decomposition search");
    if (off_sides > 0) break;
  }
  return out;
}

}  // namespace qp::detail
