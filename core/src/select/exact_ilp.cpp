// Exact small integer programs (see exact_ilp.h).
//
// Standard form: every row i of the program gets one auxiliary column (a slack s >= 0 with
// coefficient +1 for <=, -1 for >=, or an artificial fixed at 0 for =), so the rows read
// A x = rhs with bounded columns; a basis is a set of m columns. For the objective (maximised;
// a minimisation is negated) a basis B is optimal when it is dual feasible - the reduced
// costs d = c - A^T B^-T c_B have the sign of the bound their column sits at - and primal
// feasible. Dual feasibility does not depend on the right-hand side or the bounds, so a
// basis proven once for a program's structure (matrix, relations, objective) serves every
// later query of that structure: only x_B = B^-1 (rhs - A_N x_N) is evaluated per query.
//
// Exactness: the float simplex only proposes a basis. Its adjugate adj = det(B) B^-1 and
// det(B) come from fraction-free Gauss-Jordan elimination in integers, and every check
// (reduced-cost signs, x_B within bounds, integrality, the objective bound, an infeasibility
// row) is done on integers: D d_j, D x_B with D = |det B|. The branch and bound on top prunes
// only by exact bounds; a unique optimum is proven by strict reduced costs (every other
// point of its node is worse) and exact bounds below the optimum everywhere else.
#include "select/exact_ilp.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace qp::detail {
namespace {

using i64 = long long;
__extension__ typedef __int128 i128;  // products of 64-bit minors

constexpr int kMaxRows = 12;
constexpr int kMaxCols = 40;  // structural + one auxiliary column per row
constexpr int kMaxNodes = 48;
constexpr int kSlots = 16;  // proven bases kept per structure
constexpr int kMaxStructures = 512;
constexpr double kBig = 1e7;  // artificial upper bound of an unbounded column at a cold start
constexpr double kTol = 1e-9;
constexpr i64 kMaxMagnitude = i64{1} << 24;   // of right-hand sides and bounds
constexpr i64 kMaxCoefficient = i64{1} << 8;  // of constraint coefficients
constexpr i64 kMaxObjective = i64{1} << 20;   // of objective coefficients

enum ColumnKind : signed char { kStructural, kSlack, kArtificial };

// What exactly one basis gives, computed once: adj[r * m + i] = D (B^-1)[r][i], D > 0, and
// dD[j] = D d_j for every column (0 for the basic ones).
struct BasisData {
  std::uint64_t mask = 0;
  std::array<signed char, kMaxRows> basic{};  // column basic in row r
  i64 D = 1;
  i64 adj_max = 0;  // largest |adj| entry
  std::array<i64, kMaxRows * kMaxRows> adj{};
  std::array<i64, kMaxCols> dD{};
};

// A program's structure (everything but right-hand sides and bounds) in standard form, with
// the bases proven for it. Slots are written once, under the mutex, and read without it.
struct Structure {
  std::vector<i64> key;
  int m = 0, n = 0, num_vars = 0;
  std::array<int, kMaxRows * kMaxCols> a{};  // a[j * m + i]: column-major
  std::array<i64, kMaxCols> c{};             // maximised objective
  std::array<signed char, kMaxCols> kind{};
  std::array<signed char, kMaxRows> aux_sign{};  // coefficient of row i's auxiliary column
  std::array<std::atomic<const BasisData*>, kSlots> slots{};
  std::atomic<int> used{0};
  std::mutex insert_mutex;

  int at(int i, int j) const { return a[static_cast<size_t>(j) * m + i]; }
};

// The process-wide structures, never freed (bounded by kMaxStructures, each with at most
// kSlots bases), so a pointer handed out stays valid in every thread.
struct Registry {
  std::mutex mutex;
  std::unordered_multimap<std::uint64_t, Structure*> by_hash;
  std::vector<std::unique_ptr<Structure>> owned;
  std::vector<std::unique_ptr<BasisData>> bases;
};

Registry& registry() {
  static Registry* r = new Registry;  // intentionally never destroyed (threads may outlive it)
  return *r;
}

std::uint64_t hash_key(const std::vector<i64>& key) {
  std::uint64_t h = 1469598103934665603ULL;
  for (i64 v : key) {
    h ^= static_cast<std::uint64_t>(v);
    h *= 1099511628211ULL;
    h ^= h >> 29;
  }
  return h;
}

// The structure key: sizes, sense, objective and every row's relation and coefficients.
bool structure_key(const IntegerProgram& ip, std::vector<i64>& key) {
  key.clear();
  key.push_back(ip.num_vars);
  key.push_back(ip.maximize ? 1 : 0);
  for (double v : ip.objective) {
    if (v != std::nearbyint(v) || std::abs(v) > static_cast<double>(kMaxObjective)) return false;
    key.push_back(static_cast<i64>(v));
  }
  key.push_back(static_cast<i64>(ip.rows.size()));
  for (const auto& row : ip.rows) {
    if (static_cast<int>(row.coeffs.size()) != ip.num_vars) return false;
    key.push_back(static_cast<i64>(row.relation));
    for (int v : row.coeffs) {
      if (v > kMaxCoefficient || v < -kMaxCoefficient) return false;
      key.push_back(v);
    }
  }
  return true;
}

std::unique_ptr<Structure> make_structure(const IntegerProgram& ip, std::vector<i64> key) {
  auto s = std::make_unique<Structure>();
  s->key = std::move(key);
  s->num_vars = ip.num_vars;
  s->m = static_cast<int>(ip.rows.size());
  s->n = ip.num_vars + s->m;
  for (int j = 0; j < ip.num_vars; ++j) {
    s->kind[j] = kStructural;
    const i64 cj = static_cast<i64>(ip.objective[j]);
    s->c[j] = ip.maximize ? cj : -cj;
    for (int i = 0; i < s->m; ++i) s->a[static_cast<size_t>(j) * s->m + i] = ip.rows[i].coeffs[j];
  }
  for (int i = 0; i < s->m; ++i) {
    const int j = ip.num_vars + i;
    const auto rel = ip.rows[i].relation;
    s->kind[j] = rel == LinearConstraint::Relation::kEqual ? kArtificial : kSlack;
    s->aux_sign[i] = rel == LinearConstraint::Relation::kGreaterEqual ? -1 : 1;
    s->c[j] = 0;
    s->a[static_cast<size_t>(j) * s->m + i] = s->aux_sign[i];
  }
  return s;
}

// The calling thread's recently used structures (pointers into the registry) and, per
// structure, the basis it last ended at (the warm start of its next query).
// Queries of one structure tend to branch alike, so the basis each node of the last search
// ended at (by the node's place in the search order) is the first guess for the same node.
constexpr int kRememberedNodes = 8;

struct FrontEntry {
  std::uint64_t hash = 0;
  Structure* s = nullptr;
  std::array<const BasisData*, kRememberedNodes> last{};
};

struct ThreadCache {
  std::array<FrontEntry, 24> entries{};
  int next = 0;
  std::vector<i64> key;
};

FrontEntry* find_structure(const IntegerProgram& ip, ThreadCache& tc) {
  if (!structure_key(ip, tc.key)) return nullptr;
  const std::uint64_t h = hash_key(tc.key);
  for (auto& e : tc.entries) {
    if (e.s && e.hash == h && e.s->key == tc.key) return &e;
  }
  Registry& reg = registry();
  Structure* found = nullptr;
  {
    std::lock_guard<std::mutex> lock(reg.mutex);
    auto [lo, hi] = reg.by_hash.equal_range(h);
    for (auto it = lo; it != hi; ++it) {
      if (it->second->key == tc.key) found = it->second;
    }
    if (!found) {
      if (static_cast<int>(reg.owned.size()) >= kMaxStructures) return nullptr;
      reg.owned.push_back(make_structure(ip, tc.key));
      found = reg.owned.back().get();
      reg.by_hash.emplace(h, found);
    }
  }
  FrontEntry& e = tc.entries[tc.next];
  tc.next = (tc.next + 1) % static_cast<int>(tc.entries.size());
  e = FrontEntry{};
  e.hash = h;
  e.s = found;
  return &e;
}

bool fits_i64(i128 v) {
  return v <= std::numeric_limits<i64>::max() && v >= std::numeric_limits<i64>::min();
}

// Fraction-free Gauss-Jordan on [B | I]: every intermediate entry is a minor, so every
// division is exact; at the end [B | I] is [p I | p B^-1] with p = +-det(B).
bool compute_basis_data(const Structure& s, const std::array<signed char, kMaxRows>& basic,
                        BasisData& out) {
  const int m = s.m;
  std::array<i128, kMaxRows * 2 * kMaxRows> t{};
  const int w = 2 * m;
  for (int i = 0; i < m; ++i) {
    for (int r = 0; r < m; ++r) t[i * w + r] = s.at(i, basic[r]);
    t[i * w + m + i] = 1;
  }
  i128 prev = 1;
  for (int k = 0; k < m; ++k) {
    int p = k;
    while (p < m && t[p * w + k] == 0) ++p;
    if (p == m) return false;  // singular
    if (p != k) {
      for (int j = 0; j < w; ++j) std::swap(t[p * w + j], t[k * w + j]);
    }
    const i128 pivot = t[k * w + k];
    for (int i = 0; i < m; ++i) {
      if (i == k) continue;
      const i128 f = t[i * w + k];
      for (int j = 0; j < w; ++j) {
        const i128 v = (pivot * t[i * w + j] - f * t[k * w + j]) / prev;
        if (!fits_i64(v)) return false;
        t[i * w + j] = v;
      }
    }
    prev = pivot;
  }
  const i128 det = prev;  // every diagonal entry now equals it
  const int sign = det < 0 ? -1 : 1;
  out.basic = basic;
  out.mask = 0;
  for (int r = 0; r < m; ++r) out.mask |= std::uint64_t{1} << basic[r];
  out.D = static_cast<i64>(det * sign);
  // Row r of B^-1 belongs to the variable basic in row r (column r of B).
  out.adj_max = 0;
  for (int r = 0; r < m; ++r) {
    for (int i = 0; i < m; ++i) {
      const i64 v = static_cast<i64>(t[r * w + m + i] * sign);
      out.adj[r * m + i] = v;
      out.adj_max = std::max(out.adj_max, v < 0 ? -v : v);
    }
  }
  // D y = adj^T c_B, D d_j = D c_j - (D y)^T a_j.
  std::array<i128, kMaxRows> yD{};
  for (int i = 0; i < m; ++i) {
    i128 v = 0;
    for (int r = 0; r < m; ++r) v += static_cast<i128>(s.c[basic[r]]) * out.adj[r * m + i];
    yD[i] = v;
  }
  for (int j = 0; j < s.n; ++j) {
    if (out.mask >> j & 1) {
      out.dD[j] = 0;
      continue;
    }
    i128 v = static_cast<i128>(out.D) * s.c[j];
    for (int i = 0; i < m; ++i) v -= yD[i] * s.at(i, j);
    if (!fits_i64(v)) return false;
    out.dD[j] = static_cast<i64>(v);
  }
  // The basic columns' reduced costs are zero by construction; check it exactly.
  for (int r = 0; r < m; ++r) {
    const int j = basic[r];
    i128 v = static_cast<i128>(out.D) * s.c[j];
    for (int i = 0; i < m; ++i) v -= yD[i] * s.at(i, j);
    if (v != 0) return false;
  }
  return true;
}

// The proven data of a basis: from the structure's slots, else computed (and kept while
// slots are free). `scratch` holds it when it cannot be kept.
const BasisData* basis_data(Structure& s, const std::array<signed char, kMaxRows>& basic,
                            BasisData& scratch) {
  std::uint64_t mask = 0;
  for (int r = 0; r < s.m; ++r) mask |= std::uint64_t{1} << basic[r];
  const int used = s.used.load(std::memory_order_acquire);
  for (int k = 0; k < used; ++k) {
    const BasisData* d = s.slots[k].load(std::memory_order_acquire);
    if (d && d->mask == mask) return d;
  }
  if (!compute_basis_data(s, basic, scratch)) return nullptr;
  if (used >= kSlots) return &scratch;
  std::lock_guard<std::mutex> lock(s.insert_mutex);
  const int now = s.used.load(std::memory_order_relaxed);
  for (int k = 0; k < now; ++k) {
    const BasisData* d = s.slots[k].load(std::memory_order_relaxed);
    if (d->mask == mask) return d;
  }
  if (now >= kSlots) return &scratch;
  Registry& reg = registry();
  std::unique_ptr<BasisData> kept = std::make_unique<BasisData>(scratch);
  const BasisData* p = kept.get();
  {
    std::lock_guard<std::mutex> reg_lock(reg.mutex);
    reg.bases.push_back(std::move(kept));
  }
  s.slots[now].store(p, std::memory_order_release);
  s.used.store(now + 1, std::memory_order_release);
  return p;
}

// Bounds of one node: structural columns from the program (and branching), slacks
// [0, inf), artificials [0, 0].
struct Bounds {
  std::array<i64, kMaxCols> lo{};
  std::array<i64, kMaxCols> hi{};
  std::array<bool, kMaxCols> hi_inf{};
};

enum class Pos : signed char { kLower, kUpper, kBig };

struct LpState {
  std::array<signed char, kMaxRows> basic{};
  std::array<Pos, kMaxCols> pos{};  // of nonbasic columns
};

struct LpResult {
  enum Status { kOptimal, kInfeasible, kFailed } status = kFailed;
  const BasisData* data = nullptr;
  LpState state;                  // basis in data's row order, exact positions
  std::array<i64, kMaxRows> X{};  // D x_B, in data's row order
  i128 value = 0;                 // D c^T x
};

double bound_value(const Bounds& b, int j, Pos p) {
  if (p == Pos::kLower) return static_cast<double>(b.lo[j]);
  if (p == Pos::kBig) return kBig;
  return static_cast<double>(b.hi[j]);
}

i64 nonbasic_value(const Bounds& b, int j, Pos p) { return p == Pos::kLower ? b.lo[j] : b.hi[j]; }

// Exact evaluation of the basis in `res.data` with nonbasic positions res.state.pos: the
// positions are corrected to the exact reduced-cost signs, then D x_B is computed and checked
// against the bounds. False: not an exactly optimal basis for these bounds.
bool exact_optimal(const Structure& s, const Bounds& b, const i64* rhs, LpResult& res,
                   int* violated = nullptr) {
  const BasisData& d = *res.data;
  const int m = s.m;
  for (int j = 0; j < s.n; ++j) {
    if (d.mask >> j & 1) continue;
    const bool fixed = !b.hi_inf[j] && b.hi[j] == b.lo[j];
    if (fixed) {
      res.state.pos[j] = Pos::kLower;
    } else if (d.dD[j] > 0) {
      if (b.hi_inf[j]) return false;
      res.state.pos[j] = Pos::kUpper;
    } else if (d.dD[j] < 0) {
      res.state.pos[j] = Pos::kLower;
    } else if (res.state.pos[j] == Pos::kBig || b.hi_inf[j]) {
      res.state.pos[j] = Pos::kLower;
    }
  }
  // |rhs|, |bounds| <= kMaxMagnitude and |a| <= kMaxCoefficient (checked by the caller)
  // keep every r_i within 2^38.
  std::array<i64, kMaxRows> r{};
  for (int i = 0; i < m; ++i) r[i] = rhs[i];
  i128 value = 0;
  for (int j = 0; j < s.n; ++j) {
    if (d.mask >> j & 1) continue;
    const i64 v = nonbasic_value(b, j, res.state.pos[j]);
    if (v == 0) continue;
    for (int i = 0; i < m; ++i) r[i] -= static_cast<i64>(s.at(i, j)) * v;
    value += static_cast<i128>(s.c[j]) * v * d.D;
  }
  i64 r_max = 0;
  for (int i = 0; i < m; ++i) r_max = std::max(r_max, r[i] < 0 ? -r[i] : r[i]);
  // 64-bit products when m * adj_max * r_max stays below 2^62, else 128-bit ones.
  const bool narrow = static_cast<double>(d.adj_max) * static_cast<double>(r_max) * m < 4e18;
  for (int k = 0; k < m; ++k) {
    i64 x = 0;
    if (narrow) {
      for (int i = 0; i < m; ++i) x += d.adj[k * m + i] * r[i];
    } else {
      i128 wide = 0;
      for (int i = 0; i < m; ++i) wide += static_cast<i128>(d.adj[k * m + i]) * r[i];
      if (!fits_i64(wide)) return false;
      x = static_cast<i64>(wide);
    }
    const int j = d.basic[k];
    if (static_cast<i128>(x) < static_cast<i128>(b.lo[j]) * d.D ||
        (!b.hi_inf[j] && static_cast<i128>(x) > static_cast<i128>(b.hi[j]) * d.D)) {
      if (violated) *violated = j;
      return false;
    }
    res.X[k] = x;
    value += static_cast<i128>(s.c[j]) * x;
  }
  res.state.basic = d.basic;
  res.value = value;
  return true;
}

// Exact infeasibility from the row of basic column `p` (any basis): x_p = (adj_p rhs -
// sum_N (adj_p a_j) x_j) / D for every point, and the nonbasic bounds keep that outside
// p's bounds.
bool exact_infeasible_row(const Structure& s, const Bounds& b, const i64* rhs, const BasisData& d,
                          int p) {
  const int m = s.m;
  int k = 0;
  while (k < m && d.basic[k] != p) ++k;
  if (k == m) return false;
  i128 base = 0;
  for (int i = 0; i < m; ++i) base += static_cast<i128>(d.adj[k * m + i]) * rhs[i];
  i128 lo_sum = base, hi_sum = base;  // range of D x_p
  bool lo_inf = false, hi_inf = false;
  for (int j = 0; j < s.n; ++j) {
    if (d.mask >> j & 1) continue;
    i128 g = 0;
    for (int i = 0; i < m; ++i) g += static_cast<i128>(d.adj[k * m + i]) * s.at(i, j);
    if (g == 0) continue;
    // D x_p gets -g x_j, x_j in [lo_j, hi_j].
    const i128 at_lo = -g * b.lo[j];
    if (b.hi_inf[j]) {
      if (g > 0) {
        lo_inf = true;
        hi_sum += at_lo;
      } else {
        hi_inf = true;
        lo_sum += at_lo;
      }
      continue;
    }
    const i128 at_hi = -g * b.hi[j];
    lo_sum += std::min(at_lo, at_hi);
    hi_sum += std::max(at_lo, at_hi);
  }
  const i128 lo_p = static_cast<i128>(b.lo[p]) * d.D;
  if (!hi_inf && hi_sum < lo_p) return true;
  if (!b.hi_inf[p] && !lo_inf && lo_sum > static_cast<i128>(b.hi[p]) * d.D) return true;
  return false;
}

// Float dual simplex from a dual feasible start, then the exact checks.
struct Workspace {
  std::array<double, kMaxRows * kMaxRows> binv{};
  std::array<double, kMaxRows> xb{}, y{}, r{}, col{};
  BasisData scratch;
};

void load_inverse(const Structure& s, const BasisData* d, Workspace& w) {
  const int m = s.m;
  if (!d) {  // the auxiliary basis: B = diag(aux_sign)
    std::fill(w.binv.begin(), w.binv.begin() + m * m, 0.0);
    for (int i = 0; i < m; ++i) w.binv[i * m + i] = s.aux_sign[i];
    return;
  }
  const double inv = 1.0 / static_cast<double>(d->D);
  for (int k = 0; k < m * m; ++k) w.binv[k] = static_cast<double>(d->adj[k]) * inv;
}

// The starting basis: the warm one, else the auxiliary columns.
void start_basis(const Structure& s, const BasisData* warm, LpState& st, std::uint64_t& mask) {
  mask = 0;
  if (warm) {
    st.basic = warm->basic;
    mask = warm->mask;
    return;
  }
  for (int i = 0; i < s.m; ++i) {
    st.basic[i] = static_cast<signed char>(s.num_vars + i);
    mask |= std::uint64_t{1} << (s.num_vars + i);
  }
}

// Whether proven basis `d` settles the node exactly: optimal for these bounds, or (with
// `infeasibility_too`) a basic column outside its bounds whose row alone shows the node has
// no point at all.
bool try_basis(const Structure& s, const Bounds& b, const i64* rhs, const BasisData* d,
               bool infeasibility_too, LpResult& res) {
  res.data = d;
  for (int j = 0; j < s.n; ++j) res.state.pos[j] = Pos::kLower;
  int violated = -1;
  if (exact_optimal(s, b, rhs, res, &violated)) {
    res.status = LpResult::kOptimal;
    return true;
  }
  if (infeasibility_too && violated >= 0 && exact_infeasible_row(s, b, rhs, *d, violated)) {
    res.status = LpResult::kInfeasible;
    return true;
  }
  return false;
}

// A proven basis is dual feasible for every right-hand side and bounds: when it is also
// primal feasible for these, it is optimal without a pivot. The remembered one first, then
// the warm one, then the structure's others (infeasibility is asked of the first two only).
bool try_proven_bases(const Structure& s, const Bounds& b, const i64* rhs, const BasisData* warm,
                      const BasisData* hint, LpResult& res) {
  if (hint && try_basis(s, b, rhs, hint, true, res)) return true;
  if (warm && warm != hint && try_basis(s, b, rhs, warm, true, res)) return true;
  const int used = s.used.load(std::memory_order_acquire);
  for (int k = 0; k < used; ++k) {
    const BasisData* d = s.slots[k].load(std::memory_order_acquire);
    if (d != warm && d != hint && try_basis(s, b, rhs, d, false, res)) return true;
  }
  return false;
}

// Nonbasic positions from the reduced-cost signs (exact ones for a warm start).
void start_positions(const Structure& s, const Bounds& b, const BasisData* warm, std::uint64_t mask,
                     LpState& st) {
  for (int j = 0; j < s.n; ++j) {
    if (mask >> j & 1) continue;
    const i64 sign = warm ? warm->dD[j] : s.c[j];
    if (sign > 0) {
      st.pos[j] = b.hi_inf[j] ? Pos::kBig : Pos::kUpper;
    } else {
      st.pos[j] = Pos::kLower;
    }
  }
}

// The row that leaves the basis: the basic column furthest outside its bounds, and whether it
// goes to its lower bound. Row -1: the basis is primal feasible.
struct Leaving {
  int row = -1;
  bool to_lower = true;
};

// x_B = B^-1 (rhs - A_N x_N), from scratch, and the row that leaves.
Leaving choose_leaving(const Structure& s, const Bounds& b, const i64* rhs, std::uint64_t mask,
                       const LpState& st, Workspace& w) {
  const int m = s.m, n = s.n;
  for (int i = 0; i < m; ++i) w.r[i] = static_cast<double>(rhs[i]);
  for (int j = 0; j < n; ++j) {
    if (mask >> j & 1) continue;
    const double v = bound_value(b, j, st.pos[j]);
    if (v == 0) continue;
    for (int i = 0; i < m; ++i) w.r[i] -= s.at(i, j) * v;
  }
  Leaving leave;
  double worst = 0;
  for (int k = 0; k < m; ++k) {
    double x = 0;
    for (int i = 0; i < m; ++i) x += w.binv[k * m + i] * w.r[i];
    w.xb[k] = x;
    const int j = st.basic[k];
    const double lo = static_cast<double>(b.lo[j]);
    const double tol = kTol * (1 + std::abs(lo));
    if (x < lo - tol && lo - x > worst) {
      worst = lo - x;
      leave.row = k;
      leave.to_lower = true;
    }
    if (!b.hi_inf[j]) {
      const double hi = static_cast<double>(b.hi[j]);
      if (x > hi + kTol * (1 + std::abs(hi)) && x - hi > worst) {
        worst = x - hi;
        leave.row = k;
        leave.to_lower = false;
      }
    }
  }
  return leave;
}

// The dual ratio test: the nonbasic column that enters for leaving row `leave`, or -1 when
// none can (the leaving row then shows the node infeasible). Reduced costs d_j = c_j - y^T a_j
// with y = B^-T c_B.
int choose_entering(const Structure& s, const Bounds& b, std::uint64_t mask, const LpState& st,
                    const Leaving& leave, Workspace& w) {
  const int m = s.m, n = s.n;
  for (int i = 0; i < m; ++i) {
    double v = 0;
    for (int k = 0; k < m; ++k) v += static_cast<double>(s.c[st.basic[k]]) * w.binv[k * m + i];
    w.y[i] = v;
  }
  const bool to_lower = leave.to_lower;
  int enter = -1;
  double best_ratio = std::numeric_limits<double>::infinity(), best_alpha = 0;
  for (int j = 0; j < n; ++j) {
    if (mask >> j & 1) continue;
    if (!b.hi_inf[j] && b.hi[j] == b.lo[j]) continue;  // fixed: cannot move
    double alpha = 0;
    for (int i = 0; i < m; ++i) alpha += w.binv[leave.row * m + i] * s.at(i, j);
    if (std::abs(alpha) < kTol) continue;
    const bool at_lower = st.pos[j] == Pos::kLower;
    // x_leave moves by -alpha * (change of x_j); it must rise (to_lower) or fall.
    const bool eligible =
        to_lower ? (at_lower ? alpha < 0 : alpha > 0) : (at_lower ? alpha > 0 : alpha < 0);
    if (!eligible) continue;
    double d = static_cast<double>(s.c[j]);
    for (int i = 0; i < m; ++i) d -= w.y[i] * s.at(i, j);
    const double ratio = std::max(0.0, std::abs(d) < kTol ? 0.0 : d / alpha * (to_lower ? 1 : -1));
    if (ratio < best_ratio - kTol ||
        (ratio < best_ratio + kTol && std::abs(alpha) > std::abs(best_alpha))) {
      best_ratio = ratio;
      best_alpha = alpha;
      enter = j;
    }
  }
  return enter;
}

// Column `enter` replaces the basic column of the leaving row, which goes to the bound it left
// through; B^-1 is updated by the pivot on column w = B^-1 a_enter.
void pivot(const Structure& s, int enter, const Leaving& leave, std::uint64_t& mask, LpState& st,
           Workspace& w) {
  const int m = s.m, row = leave.row;
  for (int k = 0; k < m; ++k) {
    double v = 0;
    for (int i = 0; i < m; ++i) v += w.binv[k * m + i] * s.at(i, enter);
    w.col[k] = v;
  }
  const double piv = w.col[row];
  for (int i = 0; i < m; ++i) w.binv[row * m + i] /= piv;
  for (int k = 0; k < m; ++k) {
    if (k == row || w.col[k] == 0) continue;
    const double f = w.col[k];
    for (int i = 0; i < m; ++i) w.binv[k * m + i] -= f * w.binv[row * m + i];
  }
  const int out = st.basic[row];
  mask &= ~(std::uint64_t{1} << out);
  mask |= std::uint64_t{1} << enter;
  st.basic[row] = static_cast<signed char>(enter);
  st.pos[out] = leave.to_lower ? Pos::kLower : Pos::kUpper;
}

// Float dual simplex from a dual feasible start (after the proven bases), then the exact
// checks of the basis it ends at: optimal, or infeasible by the row no column could enter.
LpResult solve_lp(Structure& s, const Bounds& b, const i64* rhs, const BasisData* warm,
                  const BasisData* hint, Workspace& w) {
  const int n = s.n;
  LpResult res;
  LpState st;
  std::uint64_t mask = 0;
  start_basis(s, warm, st, mask);
  if (try_proven_bases(s, b, rhs, warm, hint, res)) return res;
  res = LpResult{};
  load_inverse(s, warm, w);
  start_positions(s, b, warm, mask, st);
  const int max_iter = 50 + 4 * (s.m + n);
  bool optimal = false;
  int infeasible_col = -1;
  for (int iter = 0; iter < max_iter; ++iter) {
    const Leaving leave = choose_leaving(s, b, rhs, mask, st, w);
    if (leave.row < 0) {
      optimal = true;
      break;
    }
    const int enter = choose_entering(s, b, mask, st, leave, w);
    if (enter < 0) {
      infeasible_col = st.basic[leave.row];
      break;
    }
    pivot(s, enter, leave, mask, st, w);
  }
  if (!optimal && infeasible_col < 0) return res;  // iteration limit
  for (int j = 0; j < n; ++j) {
    if (!(mask >> j & 1) && st.pos[j] == Pos::kBig) return res;  // an artificial bound holds
  }
  const BasisData* d = basis_data(s, st.basic, w.scratch);
  if (!d) return res;
  res.data = d;
  if (!optimal) {
    if (exact_infeasible_row(s, b, rhs, *d, infeasible_col)) res.status = LpResult::kInfeasible;
    return res;
  }
  res.state = st;
  if (exact_optimal(s, b, rhs, res)) res.status = LpResult::kOptimal;
  return res;
}

i128 floor_div(i128 a, i128 b) {     // b > 0
  if (fits_i64(a) && fits_i64(b)) {  // the usual case, without 128-bit division
    const i64 x = static_cast<i64>(a), y = static_cast<i64>(b);
    return x / y - (x % y != 0 && x < 0 ? 1 : 0);
  }
  i128 q = a / b;
  if (a % b != 0 && a < 0) --q;
  return q;
}

struct Node {
  Bounds bounds;
  const BasisData* warm = nullptr;
};

thread_local ThreadCache t_cache;
thread_local Workspace t_work;
thread_local Node t_root;
thread_local std::vector<Node> t_stack;

// Copies the program's right-hand sides and bounds into the root node's standard form
// (slacks [0, inf), artificials [0, 0]). False when a value is too large for the exact
// arithmetic.
bool load_root(const IntegerProgram& ip, const Structure& s, std::array<i64, kMaxRows>& rhs,
               Bounds& bounds) {
  auto too_large = [](i64 v) { return v > kMaxMagnitude || v < -kMaxMagnitude; };
  const int rows = static_cast<int>(ip.rows.size());
  for (int i = 0; i < rows; ++i) {
    rhs[i] = ip.rows[i].rhs;
    if (too_large(rhs[i])) return false;
  }
  for (int j = 0; j < ip.num_vars; ++j) {
    if (too_large(ip.lower[j])) return false;
    if (ip.upper[j] != IntegerProgram::kUnbounded && too_large(ip.upper[j])) return false;
    bounds.lo[j] = ip.lower[j];
    bounds.hi_inf[j] = ip.upper[j] == IntegerProgram::kUnbounded;
    bounds.hi[j] = bounds.hi_inf[j] ? 0 : ip.upper[j];
  }
  for (int i = 0; i < rows; ++i) {
    const int j = ip.num_vars + i;
    bounds.lo[j] = 0;
    bounds.hi[j] = 0;
    bounds.hi_inf[j] = s.kind[j] == kSlack;
  }
  return true;
}

// True when branching has left some column with an upper bound below its lower one.
bool bounds_empty(const Structure& s, const Bounds& b) {
  bool empty = false;
  for (int j = 0; j < s.n; ++j) empty = empty || (!b.hi_inf[j] && b.hi[j] < b.lo[j]);
  return empty;
}

// One node's LP and the basis it may pass on to its children (none when the basis lives in
// the scratch slot, which the next solve overwrites).
struct NodeLp {
  LpResult lp;
  const BasisData* keep = nullptr;
};

// Solves the LP of the node at place `place` (1-based, in search order): warm from its
// parent's basis, with the basis the same place ended at in the last search of the structure
// as the first guess; a failed warm start is retried cold. A solved node's basis is
// remembered for its place.
NodeLp solve_node(FrontEntry& fe, const Node& node, int place, const i64* rhs, Workspace& w) {
  Structure& s = *fe.s;
  NodeLp out;
  const BasisData* hint = place <= kRememberedNodes ? fe.last[place - 1] : nullptr;
  out.lp = solve_lp(s, node.bounds, rhs, node.warm, hint, w);
  if (out.lp.status == LpResult::kFailed && node.warm) {
    out.lp = solve_lp(s, node.bounds, rhs, nullptr, nullptr, w);
  }
  if (out.lp.status == LpResult::kFailed) return out;
  out.keep = out.lp.data == &w.scratch ? nullptr : out.lp.data;
  if (out.keep && place <= kRememberedNodes) fe.last[place - 1] = out.keep;
  return out;
}

// The row of the first structural basic column with a fractional value, or -1.
int fractional_row(const Structure& s, const LpResult& lp) {
  const BasisData& d = *lp.data;
  for (int k = 0; k < s.m; ++k) {
    if (lp.X[k] % d.D != 0 && s.kind[d.basic[k]] == kStructural) return k;
  }
  return -1;
}

// The node's LP optimum as an integer point over every column. False when an auxiliary
// column is fractional (not reachable: the rows are integer).
bool integer_point(const Structure& s, const Bounds& b, const LpResult& lp,
                   std::array<i64, kMaxCols>& point) {
  const BasisData& d = *lp.data;
  for (int k = 0; k < s.m; ++k) {
    if (lp.X[k] % d.D != 0) return false;
  }
  for (int j = 0; j < s.n; ++j) {
    if (!(d.mask >> j & 1)) point[j] = nonbasic_value(b, j, lp.state.pos[j]);
  }
  for (int k = 0; k < s.m; ++k) point[d.basic[k]] = static_cast<i64>(lp.X[k] / d.D);
  return true;
}

// The first nonbasic column that can move and has a zero reduced cost, or -1. With none,
// every other point of the node is worse than its LP optimum.
int free_zero_column(const Structure& s, const BasisData& d, const Bounds& b) {
  for (int j = 0; j < s.n; ++j) {
    if (d.mask >> j & 1) continue;
    const bool fixed = !b.hi_inf[j] && b.hi[j] == b.lo[j];
    if (!fixed && d.dD[j] == 0) return j;
  }
  return -1;
}

// The best integer point found so far; `value` is its objective (maximised form), an integer.
struct Incumbent {
  bool found = false;
  i128 value = 0;
  std::array<i64, kMaxCols> x{};

  // Whether no integer point of a node with LP value `lp_value` (times D) can be better
  // (with `need_unique`: none can equal it either).
  bool prunes(bool need_unique, i128 lp_value, i64 D) const {
    if (!found) return false;
    return need_unique ? lp_value < value * D : floor_div(lp_value, D) <= value;
  }
  // Another point of the incumbent's value.
  bool ties(i128 z, const std::array<i64, kMaxCols>& point, int n) const {
    return found && z == value && !std::equal(point.begin(), point.begin() + n, x.begin());
  }
  void offer(i128 z, const std::array<i64, kMaxCols>& point) {
    if (found && z <= value) return;
    found = true;
    value = z;
    x = point;
  }
};

// Splits a node on column j, nonbasic at `pos` with a zero reduced cost: j held at that
// bound (the point stays, the column no longer moves) or moved off it (the point is
// excluded; a point of equal value there is a tie). The held node is searched first.
void push_held_and_moved(std::vector<Node>& stack, const Node& node, int j, Pos pos,
                         const BasisData* keep) {
  Node held = node, moved = node;
  held.warm = moved.warm = keep;
  if (pos == Pos::kLower) {
    held.bounds.hi[j] = node.bounds.lo[j];
    held.bounds.hi_inf[j] = false;
    moved.bounds.lo[j] = node.bounds.lo[j] + 1;
  } else {
    held.bounds.lo[j] = node.bounds.hi[j];
    moved.bounds.hi[j] = node.bounds.hi[j] - 1;
  }
  stack.push_back(moved);
  stack.push_back(held);
}

// Branches on the fractional basic column of row `frac`: x_j <= floor or x_j >= floor + 1,
// the side nearer the LP value searched first.
void push_branches(std::vector<Node>& stack, const Node& node, const LpResult& lp, int frac,
                   const BasisData* keep) {
  const BasisData& d = *lp.data;
  const i64 D = d.D;
  const int j = d.basic[frac];
  const i64 fl = static_cast<i64>(floor_div(lp.X[frac], D));
  Node down = node, up = node;
  down.warm = up.warm = keep;
  down.bounds.hi[j] = static_cast<i64>(fl);
  down.bounds.hi_inf[j] = false;
  up.bounds.lo[j] = static_cast<i64>(fl + 1);
  const bool up_first = 2 * (lp.X[frac] - fl * D) >= D;
  stack.push_back(up_first ? down : up);
  stack.push_back(up_first ? up : down);
}

}  // namespace

ExactStatus exact_solve(const IntegerProgram& ip, bool need_unique, std::vector<long long>& x) {
  const int rows = static_cast<int>(ip.rows.size());
  if (rows > kMaxRows || ip.num_vars + rows > kMaxCols || rows == 0) return ExactStatus::kUnknown;
  FrontEntry* fe = find_structure(ip, t_cache);
  if (!fe) return ExactStatus::kUnknown;
  const Structure& s = *fe->s;

  std::array<i64, kMaxRows> rhs{};
  Node& root = t_root;
  if (!load_root(ip, s, rhs, root.bounds)) return ExactStatus::kUnknown;
  root.warm = nullptr;  // the remembered basis of node 1 is tried first

  Incumbent best;
  std::vector<Node>& stack = t_stack;
  stack.clear();
  stack.push_back(root);
  int nodes = 0;
  while (!stack.empty()) {
    if (++nodes > kMaxNodes) return ExactStatus::kUnknown;
    Node node = stack.back();
    stack.pop_back();
    if (bounds_empty(s, node.bounds)) continue;
    const NodeLp solved = solve_node(*fe, node, nodes, rhs.data(), t_work);
    const LpResult& lp = solved.lp;
    if (lp.status == LpResult::kFailed) return ExactStatus::kUnknown;
    if (lp.status == LpResult::kInfeasible) continue;
    const BasisData& d = *lp.data;
    // Every integer point of the node has an integer value <= floor(value / D).
    if (best.prunes(need_unique, lp.value, d.D)) continue;
    const int frac = fractional_row(s, lp);
    if (frac >= 0) {
      push_branches(stack, node, lp, frac, solved.keep);
      continue;
    }
    std::array<i64, kMaxCols> point{};
    if (!integer_point(s, node.bounds, lp, point)) return ExactStatus::kUnknown;
    const i128 z = floor_div(lp.value, d.D);  // exact: the point is integral
    if (need_unique && best.ties(z, point, s.n)) return ExactStatus::kUnknown;
    const int free_zero = need_unique ? free_zero_column(s, d, node.bounds) : -1;
    best.offer(z, point);
    if (free_zero >= 0) {
      push_held_and_moved(stack, node, free_zero, lp.state.pos[free_zero], solved.keep);
    }
  }
  if (!best.found) return ExactStatus::kInfeasible;
  x.assign(best.x.begin(), best.x.begin() + ip.num_vars);
  return need_unique ? ExactStatus::kUnique : ExactStatus::kOptimal;
}

}  // namespace qp::detail
