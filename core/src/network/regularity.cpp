// The regularity search of the network counts (regularity.h).
#include "network/regularity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <queue>
#include <unordered_map>

#include "qp/core/solve.h"

namespace qp {

PatchIrregularity fill_irregularity(Prefer prefer) {
  return [prefer](const std::vector<int>& sides) {
    PatchRequest request;
    request.sides = sides;
    request.positions = false;
    request.prefer = prefer;
    request.context.threads = 1;
    auto solved = solve(request);
    if (!solved) return -1;
    int total = 0;
    for (const Singularity& s : solved->patch.singularities) total += std::abs(4 - s.valence);
    return total;
  };
}

namespace detail {
namespace {

// Patches of these side counts carry the term (two-sided patches always have the same two
// irregular vertices; above six the decomposition chooses its own inner counts).
constexpr int kFewestSides = 3;
constexpr int kMostSides = 6;
// Side vectors of the seed moves: one curve by +-2, or two by up to this much each.
constexpr int kSeedStep = 3;
// Seeds tried per patch visit (best estimate first), visits per patch, states a repair path
// search may settle.
constexpr int kSeedsTried = 3;
constexpr int kVisits = 3;
constexpr int kSettled = 300;
// The repairs may cost what the seed gains plus this many irregularity units (a path may
// make the patches it crosses more regular).
constexpr long long kSlack = 2;

// Side vectors of up to six sides, each count below 1024, packed into 64 bits (3 bits of
// length, 10 a count).
constexpr int kPackedBelow = 1024;
std::uint64_t pack(const int* sides, int n) {
  std::uint64_t key = static_cast<std::uint64_t>(n);
  for (int i = 0; i < n; ++i) key |= static_cast<std::uint64_t>(sides[i]) << (3 + 10 * i);
  return key;
}

// The fill irregularity of side vectors, computed once for each rotation and reflection class
// (the default selection tries every permutation, so they all get the same irregularity) and
// then looked up by the vector as it comes.
class IrregularityCache {
 public:
  explicit IrregularityCache(const PatchIrregularity& compute) : compute_(compute) {}

  // sides: n values >= 1 with an even total (checked by the caller).
  int operator()(const int* sides, int n) {
    for (int i = 0; i < n; ++i) {
      if (sides[i] >= kPackedBelow) return compute_(std::vector<int>(sides, sides + n));
    }
    const std::uint64_t raw = pack(sides, n);
    auto it = seen_.find(raw);
    if (it != seen_.end()) return it->second;
    int best[kMostSides], trial[kMostSides];
    for (int r = 0; r < 2 * n; ++r) {
      for (int i = 0; i < n; ++i) {
        trial[i] = r < n ? sides[(i + r) % n] : sides[(n - 1 - i + r) % n];
      }
      if (r == 0 || std::lexicographical_compare(trial, trial + n, best, best + n)) {
        std::copy(trial, trial + n, best);
      }
    }
    const std::uint64_t canonical = pack(best, n);
    auto c = seen_.find(canonical);
    const int value = c != seen_.end() ? c->second : compute_(std::vector<int>(best, best + n));
    seen_.emplace(canonical, value);
    seen_.emplace(raw, value);
    return value;
  }

 private:
  const PatchIrregularity& compute_;
  std::unordered_map<std::uint64_t, int> seen_;
};

class Search {
 public:
  Search(const CountProblem& problem, const std::vector<CurveCost>& costs,
         const std::vector<std::array<int, 2>>& curve_patches, const std::vector<int>& start,
         const CountOptions& options)
      : pb_(problem),
        costs_(costs),
        curve_patches_(curve_patches),
        options_(options),
        cache_(options.irregularity),
        x_(start),
        pending_(start.size(), 0),
        locked_(start.size(), 0) {
    weight_ = std::llround(problem.regularity * static_cast<double>(kUnit));
    const int num_patches = static_cast<int>(pb_.patch_curves.size());
    defect_.assign(num_patches, 0);
    bound_.assign(num_patches, 0);
    for (int p = 0; p < num_patches; ++p) {
      const int n = static_cast<int>(pb_.patch_curves[p].size());
      if (!counted(p)) continue;
      defect_[p] = std::max(0, term(p));
      bound_[p] = std::abs(n - 4);
    }
    const int states = 8 * static_cast<int>(start.size());
    dist_.assign(states, kInf);
    parent_.assign(states, -1);
    done_.assign(states, 0);
  }

  RegularityOutcome run() {
    RegularityOutcome out;
    const auto began = std::chrono::steady_clock::now();
    long long cost_start = 0;
    for (std::size_t c = 0; c < x_.size(); ++c) cost_start += costs_[c].value(x_[c]);
    const int num_patches = static_cast<int>(pb_.patch_curves.size());
    long long bound_sum = 0;
    for (int p = 0; p < num_patches; ++p) {
      out.irregularity_start += defect_[p];
      bound_sum += bound_[p];
    }
    out.lower_bound = cost_start + weight_ * bound_sum;
    std::vector<int> visits(num_patches, 0);
    std::deque<int> queue;
    std::vector<char> queued(num_patches, 0);
    for (int p = 0; p < num_patches; ++p) {
      if (counted(p) && defect_[p] > bound_[p]) {
        queue.push_back(p);
        queued[p] = 1;
      }
    }
    int checked = 0;
    while (!queue.empty()) {
      const int p = queue.front();
      queue.pop_front();
      queued[p] = 0;
      if (defect_[p] <= bound_[p] || visits[p] >= kVisits) continue;
      ++visits[p];
      if ((++checked & 15) == 0) {
        if (options_.deadline.expired()) {
          out.stopped = true;
          break;
        }
        if (options_.time_limit_ms > 0 && std::chrono::steady_clock::now() - began >
                                              std::chrono::milliseconds(options_.time_limit_ms)) {
          out.stopped = true;
          break;
        }
      }
      std::vector<int> touched;
      if (!improve(p, touched)) continue;
      ++out.moves;
      for (int q : touched) {
        if (!queued[q] && counted(q) && defect_[q] > bound_[q]) {
          queue.push_back(q);
          queued[q] = 1;
        }
      }
      if (!queued[p] && defect_[p] > bound_[p]) {
        queue.push_back(p);
        queued[p] = 1;
      }
    }
    out.counts = x_;
    long long cost = 0;
    for (std::size_t c = 0; c < x_.size(); ++c) cost += costs_[c].value(x_[c]);
    for (int p = 0; p < num_patches; ++p) out.irregularity += defect_[p];
    out.objective = cost + weight_ * out.irregularity;
    return out;
  }

 private:
  bool counted(int p) const {
    const int n = static_cast<int>(pb_.patch_curves[p].size());
    return n >= kFewestSides && n <= kMostSides;
  }

  int count_of(int c) const { return x_[c] + pending_[c]; }

  // The patch's term with the pending changes: its fill irregularity (0 when it carries no
  // term), or -1 when its counts are not valid (odd total, a count below 1, a two-sided
  // patch of total 2).
  int term(int p) {
    const auto& curves = pb_.patch_curves[p];
    const int n = static_cast<int>(curves.size());
    int sides[16];
    long long total = 0;
    for (int i = 0; i < n; ++i) {
      sides[i] = count_of(curves[i]);
      if (sides[i] < 1) return -1;
      total += sides[i];
    }
    if (total % 2 != 0 || total < 4) return -1;
    if (n < kFewestSides || n > kMostSides) return 0;
    return cache_(sides, n);
  }

  // The patch's term with one or two more changes on top of the pending ones.
  int term_with(int p, int c1, int d1, int c2 = -1, int d2 = 0) {
    pending_[c1] += d1;
    if (c2 >= 0) pending_[c2] += d2;
    const int v = term(p);
    pending_[c1] -= d1;
    if (c2 >= 0) pending_[c2] -= d2;
    return v;
  }

  // The cost change of curve c moving by d on top of its pending change.
  long long step_cost(int c, int d) const {
    const long long now = costs_[c].value(count_of(c));
    const long long next = costs_[c].value(count_of(c) + d);
    return next >= kInf ? kInf : next - now;
  }

  void add(int c, int d) {
    if (pending_[c] == 0 && d != 0) changed_.push_back(c);
    pending_[c] += d;
  }

  void clear_pending() {
    for (int c : changed_) {
      pending_[c] = 0;
      locked_[c] = 0;
    }
    for (int c : locked_list_) locked_[c] = 0;
    changed_.clear();
    locked_list_.clear();
  }

  void lock(int c) {
    if (!locked_[c]) {
      locked_[c] = 1;
      locked_list_.push_back(c);
    }
  }

  int other_patch(int c, int p) const {
    return curve_patches_[c][0] == p ? curve_patches_[c][1] : curve_patches_[c][0];
  }

  // The curves a change of curve c (seen from patch p) carries along its chord: while the
  // patch across is a quad whose opposite side has the count c had, that side takes the same
  // change (the quad stays as regular as it was), up to a non-quad, the border, a fixed or
  // locked curve or a different count. `far` gets the patch beyond the last curve (the one
  // an odd change leaves odd; -1 the border).
  void chord_run(int c, int p, std::vector<int>& run, int& far) const {
    run.clear();
    const int value = x_[c];
    int q = other_patch(c, p);
    while (q >= 0 && pb_.patch_curves[q].size() == 4) {
      const auto& qc = pb_.patch_curves[q];
      const int k = static_cast<int>(std::find(qc.begin(), qc.end(), c) - qc.begin());
      const int o = qc[(k + 2) % 4];
      if (x_[o] != value || costs_[o].fixed != 0 || locked_[o] || pending_[o] != 0 ||
          std::find(run.begin(), run.end(), o) != run.end() || run.size() > 4096) {
        break;
      }
      run.push_back(o);
      c = o;
      q = other_patch(o, q);
    }
    far = q;
  }

  // One patch above its bound: seeds (new side vectors whose fill is less irregular, each
  // changed curve alone or carried along its chord) by estimate, each repaired and evaluated
  // exactly; the first that lowers the objective is applied. `touched` gets the patches
  // whose counts changed.
  bool improve(int p, std::vector<int>& touched) {
    const auto& curves = pb_.patch_curves[p];
    const int n = static_cast<int>(curves.size());
    struct Seed {
      long long estimate;
      int i, di, j, dj;
      int spread;  // bit 0: curve i carried along its chord, bit 1: curve j
    };
    std::vector<Seed> seeds;
    std::vector<int> run;
    int far = -1;
    // The cost change of curve c by d carried along its chord (run is the chord's part).
    const auto run_cost = [&](int c, int d) {
      long long total = 0;
      chord_run(c, p, run, far);
      for (int o : run) {
        const long long v = costs_[o].value(x_[o] + d);
        if (v >= kInf) return kInf;
        total += v - costs_[o].value(x_[o]);
      }
      return run.empty() ? kInf : total;
    };
    const auto consider = [&](int i, int di, int j, int dj) {
      const int ci = curves[i];
      if (costs_[ci].fixed != 0 || x_[ci] + di < 1) return;
      long long est = step_cost(ci, di);
      const int cj = j >= 0 ? curves[j] : -1;
      if (j >= 0) {
        if (costs_[cj].fixed != 0 || x_[cj] + dj < 1) return;
        est += step_cost(cj, dj);
      }
      const int v = j >= 0 ? term_with(p, ci, di, cj, dj) : term_with(p, ci, di);
      if (v < 0 || v >= defect_[p]) return;
      est += weight_ * (v - defect_[p]);
      for (int c : curves) lock(c);
      const long long spread_i = run_cost(ci, di);
      const long long spread_j = j >= 0 ? run_cost(cj, dj) : kInf;
      clear_pending();
      for (int mask = 0; mask < 4; ++mask) {
        long long e = est;
        if (mask & 1) {
          if (spread_i >= kInf) continue;
          e += spread_i;
        }
        if (mask & 2) {
          if (spread_j >= kInf) continue;
          e += spread_j;
        }
        if (e < kSlack * weight_) seeds.push_back({e, i, di, j, dj, mask});
      }
    };
    for (int i = 0; i < n; ++i) {
      consider(i, 2, -1, 0);
      consider(i, -2, -1, 0);
      for (int j = i + 1; j < n; ++j) {
        for (int di = -kSeedStep; di <= kSeedStep; ++di) {
          for (int dj = -kSeedStep; dj <= kSeedStep; ++dj) {
            if (di == 0 || dj == 0 || (di + dj) % 2 != 0) continue;
            consider(i, di, j, dj);
          }
        }
      }
    }
    std::stable_sort(seeds.begin(), seeds.end(),
                     [](const Seed& a, const Seed& b) { return a.estimate < b.estimate; });
    for (std::size_t k = 0; k < seeds.size() && k < static_cast<std::size_t>(kSeedsTried); ++k) {
      const Seed& s = seeds[k];
      for (int c : curves) lock(c);
      // Patches left odd: across every curve moved by an odd amount (beyond its chord part).
      std::vector<int> odd;
      const auto toggle = [&](int q) {
        if (q < 0) return;
        auto it = std::find(odd.begin(), odd.end(), q);
        if (it == odd.end()) {
          odd.push_back(q);
        } else {
          odd.erase(it);
        }
      };
      const auto seed_curve = [&](int c, int d, bool spread) {
        int beyond = other_patch(c, p);
        if (spread) {
          chord_run(c, p, run, far);
          for (int o : run) {
            add(o, d);
            lock(o);
          }
          beyond = far;
        }
        add(c, d);
        if (d % 2 != 0) toggle(beyond);
      };
      seed_curve(curves[s.i], s.di, (s.spread & 1) != 0);
      if (s.j >= 0) seed_curve(curves[s.j], s.dj, (s.spread & 2) != 0);
      // The repairs may cost what the seed gains and a little more (a path may make the
      // patches it crosses more regular).
      long long budget = -s.estimate + kSlack * weight_;
      bool ok = true;
      while (ok && !odd.empty()) ok = repair(odd, budget);
      if (ok) {
        const long long delta = evaluate();
        if (delta < 0) {
          apply(touched);
          return true;
        }
      }
      clear_pending();
    }
    return false;
  }

  // The exact objective change of the pending move (kInf when it leaves a patch invalid).
  // With previous counts the start is the closest valid counts, and a move that makes the
  // total distance to them grow is refused: the distance stays the exact minimum whatever the
  // weight, regularity only chooses among the closest counts.
  long long evaluate() {
    long long delta = 0;
    long long distance = 0;
    std::vector<int> patches;
    for (int c : changed_) {
      if (pending_[c] == 0) continue;
      const long long d = costs_[c].value(x_[c] + pending_[c]);
      if (d >= kInf) return kInf;
      delta += d - costs_[c].value(x_[c]);
      if (costs_[c].anchor != 0) {
        distance += std::llabs(x_[c] + pending_[c] - costs_[c].anchor) -
                    std::llabs(x_[c] - costs_[c].anchor);
      }
      for (int q : curve_patches_[c]) {
        if (q >= 0 && std::find(patches.begin(), patches.end(), q) == patches.end()) {
          patches.push_back(q);
        }
      }
    }
    for (int q : patches) {
      const int v = term(q);
      if (v < 0) return kInf;
      delta += weight_ * (v - defect_[q]);
    }
    return distance > 0 ? kInf : delta;
  }

  void apply(std::vector<int>& touched) {
    for (int c : changed_) {
      if (pending_[c] == 0) continue;
      for (int q : curve_patches_[c]) {
        if (q >= 0 && std::find(touched.begin(), touched.end(), q) == touched.end()) {
          touched.push_back(q);
        }
      }
    }
    for (int q : touched) defect_[q] = counted(q) ? term(q) : 0;
    for (int c : changed_) x_[c] += pending_[c];
    clear_pending();
  }

  // State of the repair search: curve c changed by d (+1 or -1), entering the patch on
  // side s of it (curve_patches_[c][s]; -1 there is the border).
  static int state(int c, int s, int d) { return (c * 2 + s) * 2 + (d > 0 ? 1 : 0); }
  static int state_curve(int id) { return id / 4; }
  static int state_side(int id) { return (id / 2) % 2; }
  static int state_step(int id) { return id % 2 ? 1 : -1; }

  // Connects odd[0] to another odd patch or to the border by a cheapest path of +-1 steps
  // (curves not locked), adds its steps to the pending move, drops the patches it repaired
  // from `odd` and takes its cost from `budget`. False when no path costs less than the
  // budget within the search's bound.
  bool repair(std::vector<int>& odd, long long& budget) {
    const int from = odd.front();
    const long long w = weight_;
    std::vector<int> seen;
    using Item = std::pair<long long, int>;  // (distance, state); state -1 - k: terminal k
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    // Terminals: (patch or -1 for the border, the state that reached it).
    std::vector<std::pair<int, int>> terminals;
    const auto push = [&](int id, long long d, int parent) {
      if (d >= dist_[id]) return;
      if (dist_[id] == kInf) seen.push_back(id);
      dist_[id] = d;
      parent_[id] = parent;
      heap.push({d, id});
    };
    // Leaving patch r (entered by state `in`, or the start) through each free curve.
    const auto expand = [&](int r, int in, long long d) {
      const int in_curve = in >= 0 ? state_curve(in) : -1;
      const int in_step = in >= 0 ? state_step(in) : 0;
      for (int b : pb_.patch_curves[r]) {
        if (b == in_curve || locked_[b] || costs_[b].fixed != 0) continue;
        for (int step : {1, -1}) {
          const long long move = step_cost(b, step);
          if (move >= kInf) continue;
          const int v =
              in_curve >= 0 ? term_with(r, in_curve, in_step, b, step) : term_with(r, b, step);
          if (v < 0) continue;
          const long long cost = std::max(0LL, move + w * (v - defect_[r]));
          const int side = curve_patches_[b][0] == r ? 1 : 0;
          push(state(b, side, step), d + cost, in);
        }
      }
    };
    expand(from, -1, 0);
    int settled = 0;
    int found = -1;  // the state that reached a terminal
    int reached = -2;
    while (!heap.empty()) {
      const auto [d, id] = heap.top();
      heap.pop();
      if (d >= budget) break;
      if (id < 0) {
        found = terminals[-1 - id].second;
        reached = terminals[-1 - id].first;
        budget -= d;
        break;
      }
      if (d > dist_[id] || done_[id]) continue;
      done_[id] = 1;
      if (++settled > kSettled) break;
      const int c = state_curve(id);
      const int r = curve_patches_[c][state_side(id)];
      if (r < 0) {
        // The border takes any parity.
        terminals.push_back({-1, id});
        heap.push({d, -static_cast<int>(terminals.size())});
        continue;
      }
      if (r != from && std::find(odd.begin(), odd.end(), r) != odd.end()) {
        // Another odd patch: this step makes it even again.
        const int v = term_with(r, c, state_step(id));
        if (v >= 0) {
          terminals.push_back({r, id});
          heap.push({d + std::max(0LL, w * (v - defect_[r])), -static_cast<int>(terminals.size())});
        }
        continue;
      }
      if (r == from) continue;
      expand(r, id, d);
    }
    std::vector<std::pair<int, int>> steps;
    for (int id = found; id >= 0; id = parent_[id]) {
      steps.push_back({state_curve(id), state_step(id)});
    }
    for (int id : seen) {
      dist_[id] = kInf;
      parent_[id] = -1;
      done_[id] = 0;
    }
    if (found < 0) return false;
    for (const auto& [c, d] : steps) {
      add(c, d);
      lock(c);
    }
    odd.erase(odd.begin());
    if (reached >= 0) odd.erase(std::find(odd.begin(), odd.end(), reached));
    return true;
  }

  const CountProblem& pb_;
  const std::vector<CurveCost>& costs_;
  const std::vector<std::array<int, 2>>& curve_patches_;
  const CountOptions& options_;
  IrregularityCache cache_;
  long long weight_ = 0;
  std::vector<int> x_;
  std::vector<int> defect_, bound_;
  // The move being built: per curve its pending change; curves it may not change again.
  std::vector<int> pending_;
  std::vector<char> locked_;
  std::vector<int> changed_, locked_list_;
  // Repair search, reset after each use.
  std::vector<long long> dist_;
  std::vector<int> parent_;
  std::vector<char> done_;
};

}  // namespace

RegularityOutcome improve_regularity(const CountProblem& problem,
                                     const std::vector<CurveCost>& costs,
                                     const std::vector<std::array<int, 2>>& curve_patches,
                                     const std::vector<int>& start, const CountOptions& options) {
  Search search(problem, costs, curve_patches, start, options);
  return search.run();
}

}  // namespace detail
}  // namespace qp
