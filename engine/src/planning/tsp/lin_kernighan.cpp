#include "lin_kernighan.hpp"

#include <algorithm>
#include <limits>

#include "tsp_random.hpp"

namespace pose::planning::internal {

LinKernighan::LinKernighan(const SymmetricProblem& problem, std::vector<std::vector<int>> candidates,
                           std::vector<double> penalties, const LinKernighanOptions& options)
    : p_(problem), cand_(std::move(candidates)), pi_(std::move(penalties)), options_(options),
      n_(problem.size()), pos_(problem.size()), added_(problem.size()), queued_(problem.size(), 0) {
  if (pi_.empty()) pi_.assign(n_, 0.0);
  for (const double x : pi_) offset_ += 2.0 * x;
  double largest = 1.0;
  min_cand_cost_.assign(n_, std::numeric_limits<double>::infinity());
  for (int u = 0; u < n_; ++u) {
    for (const int v : cand_[u]) {
      min_cand_cost_[u] = std::min(min_cand_cost_[u], c(u, v));
      largest = std::max(largest, c(u, v));
    }
  }
  for (int u = 0; u < n_; ++u)
    if (u != p_.hub()) list_breadth_ = std::max(list_breadth_, static_cast<int>(cand_[u].size()));
  // Gains below this are rounding noise: costs carry ~16 significant digits.
  eps_ = 1e-12 * largest;
}

void LinKernighan::setTour(const std::vector<int>& tour) {
  restore(tour, 0.0);
  cost_ = transformedCost();
  for (const int v : t_) push(v);
}

void LinKernighan::restore(const std::vector<int>& tour, double cost) {
  t_ = tour;
  for (int k = 0; k < n_; ++k) pos_[t_[k]] = k;
  cost_ = cost + offset_;
  for (size_t k = queue_head_; k < queue_.size(); ++k) queued_[queue_[k]] = 0;
  queue_.clear();
  queue_head_ = 0;
}

double LinKernighan::exactCost() const {
  double sum = 0.0;
  for (int k = 0; k < n_; ++k) sum += p_.cost(t_[k], t_[k + 1 == n_ ? 0 : k + 1]);
  return sum;
}

double LinKernighan::transformedCost() const {
  double sum = 0.0;
  for (int k = 0; k < n_; ++k) sum += c(t_[k], t_[k + 1 == n_ ? 0 : k + 1]);
  return sum;
}

void LinKernighan::push(int v) {
  if (queued_[v]) return;
  queued_[v] = 1;
  queue_.push_back(v);
}

bool LinKernighan::between(int a, int b, int c) const {
  if (reversed_) std::swap(a, c);
  int pb = pos_[b] - pos_[a], pc = pos_[c] - pos_[a];
  if (pb < 0) pb += n_;
  if (pc < 0) pc += n_;
  return pb <= pc;
}

bool LinKernighan::addedInChain(int u, int v) const {
  // A node gains at most two added edges in a chain (they are never removed again).
  const AddedEdges& a = added_[u];
  return a.chain == chain_ && (a.partner[0] == v || a.partner[1] == v);
}

void LinKernighan::markAdded(int u, int v) {
  for (const auto& [a, b] : {std::pair{u, v}, std::pair{v, u}}) {
    AddedEdges& e = added_[a];
    if (e.chain != chain_) e = {chain_, {b, -1}};
    else e.partner[1] = b;
  }
}

bool LinKernighan::removable(int u, int v) const { return !p_.isFixed(u, v) && !addedInChain(u, v); }

void LinKernighan::reversePath(int a, int b) {
  int i = pos_[a], len = pos_[b] - pos_[a];
  if (len < 0) len += n_;
  ++len;
  if (2 * len > n_) {  // the complement is shorter; reversing it gives the same cycle
    i = pos_[b] + 1 == n_ ? 0 : pos_[b] + 1;
    len = n_ - len;
  }
  flips_.emplace_back(i, len);
  reverseSegment(i, len);
}

void LinKernighan::reverseSegment(int i, int len) {
  int j = i + len - 1;
  if (j >= n_) j -= n_;
  for (int k = 0; k < len / 2; ++k) {
    std::swap(t_[i], t_[j]);
    pos_[t_[i]] = i;
    pos_[t_[j]] = j;
    if (++i == n_) i = 0;
    if (--j < 0) j = n_ - 1;
  }
}

void LinKernighan::undoChain() {
  while (!flips_.empty()) {
    const auto [start, len] = flips_.back();
    flips_.pop_back();
    reverseSegment(start, len);  // a reversal is its own inverse
  }
}

void LinKernighan::flip(int t1, int t2, int t3) {
  if (t3 == succ(t2) || t3 == pred(t2)) return;
  if (succ(t1) == t2) {
    reversePath(t2, pred(t3));
  } else {
    reversePath(t1, t3);
  }
}

void LinKernighan::make3OptMove(int t1, int t2, int t3, int t4, int t5, int t6, int move_case) {
  // Helsgaun's decomposition of the sequential 3-opt cases into flips.
  switch (move_case) {
    case 1:
    case 2:
      flip(t1, t2, t3);
      flip(t6, t5, t4);
      break;
    case 5:
      flip(t1, t2, t4);
      flip(t6, t5, t4);
      flip(t6, t2, t3);
      break;
    default:  // 6
      flip(t3, t4, t5);
      flip(t1, t2, t3);
      break;
  }
  for (const int v : {t1, t2, t3, t4, t5, t6}) touched_.push_back(v);
}

int LinKernighan::best3OptMove(int t1, int t2, double* g0, double* gain, int breadth) {
  if (SUC(t1) != t2) reversed_ = !reversed_;
  int best3 = -1, best4 = -1, best5 = -1, best6 = -1, best_case = 0;
  double best_g4 = -std::numeric_limits<double>::infinity();
  *gain = 0.0;
  int breadth3 = 0;
  for (const int t3 : cand_[t2]) {
    if (t3 == pred(t2) || t3 == succ(t2)) continue;
    const double g1 = *g0 - c(t2, t3);
    if (g1 <= eps_) continue;  // the gain criterion
    if (++breadth3 > breadth) break;
    for (int x4 = 1; x4 <= 2; ++x4) {
      const int t4 = x4 == 1 ? PRED(t3) : SUC(t3);
      if (!removable(t3, t4)) continue;
      const double g2 = g1 + c(t3, t4);
      if (x4 == 1 && g2 - c(t4, t1) > eps_) {  // an improving 2-opt move
        *gain = g2 - c(t4, t1);
        flip(t1, t2, t3);
        for (const int v : {t1, t2, t3, t4}) touched_.push_back(v);
        return -1;
      }
      int breadth5 = 0;
      for (const int t5 : cand_[t4]) {
        if (t5 == pred(t4) || t5 == succ(t4)) continue;
        const double g3 = g2 - c(t4, t5);
        if (g3 <= eps_ || (x4 == 2 && !between(t2, t5, t3))) continue;
        if (++breadth5 > breadth) break;
        for (int x6 = 1; x6 <= x4; ++x6) {
          int t6, move_case;
          if (x4 == 1) {
            move_case = between(t2, t5, t4) ? 1 : 2;
            t6 = move_case == 1 ? SUC(t5) : PRED(t5);
          } else {
            move_case = 4 + x6;
            t6 = x6 == 1 ? SUC(t5) : PRED(t5);
            if (t6 == t1) continue;
          }
          if (!removable(t5, t6)) continue;
          const double g4 = g3 + c(t5, t6);
          if (g4 - c(t6, t1) > eps_) {  // an improving 3-opt move
            *gain = g4 - c(t6, t1);
            make3OptMove(t1, t2, t3, t4, t5, t6, move_case);
            return -1;
          }
          if (g4 <= min_cand_cost_[t6] || g4 <= best_g4) continue;  // cannot continue / not best
          best3 = t3, best4 = t4, best5 = t5, best6 = t6, best_case = move_case;
          best_g4 = g4;
        }
      }
    }
  }
  if (best6 < 0) return -1;
  make3OptMove(t1, t2, best3, best4, best5, best6, best_case);
  markAdded(t2, best3);
  markAdded(best4, best5);
  *g0 = best_g4;
  return best6;
}

bool LinKernighan::improveFrom(int t1) {
  for (int x2 = 0; x2 < 2; ++x2) {
    int t2 = x2 == 0 ? pred(t1) : succ(t1);
    if (p_.isFixed(t1, t2)) continue;
    double g0 = c(t1, t2);
    flips_.clear();
    ++chain_;  // forgets the previous chain's added edges
    touched_.clear();
    for (int step = 0;; ++step) {
      double gain = 0.0;
      // Every candidate in the first step (the hub's list holds every node), the full
      // regular lists in the next wide steps, deep_breadth afterwards.
      // (Measured: wide steps help the symmetric forms, on the 2n form they cost more than they
      // find, so there only the first step is wide.)
      const int wide = p_.twinForm() ? 1 : options_.wide_steps;
      const int breadth = step == 0 ? n_ : step < wide ? list_breadth_ : options_.deep_breadth;
      const int next = best3OptMove(t1, t2, &g0, &gain, breadth);
      if (gain > eps_) {
        for (const int v : touched_) push(v);
        cost_ -= gain;
        flips_.clear();
        return true;
      }
      if (next < 0 || step + 1 >= options_.max_steps) break;
      t2 = next;
    }
    undoChain();
  }
  return false;
}

void LinKernighan::optimize() {
  uint32_t chains = 0;
  while (queue_head_ < queue_.size()) {
    if ((++chains & 255u) == 0 && options_.should_stop && options_.should_stop()) {
      for (size_t k = queue_head_; k < queue_.size(); ++k) queued_[queue_[k]] = 0;
      break;
    }
    const int a = queue_[queue_head_++];
    queued_[a] = 0;
    if (improveFrom(a)) push(a);
    if (queue_head_ > 4096 && queue_head_ * 2 > queue_.size()) {  // compact the queue
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(queue_head_));
      queue_head_ = 0;
    }
  }
  queue_.clear();
  queue_head_ = 0;
}

void LinKernighan::applyDoubleBridge(int q0, int q1, int q2, int q3) {
  // Cut after positions q0 < q1 < q2 < q3: S0 = (q0, q1], S1 = (q1, q2], S2 = (q2, q3],
  // S3 = (q3, q0] around the end; the new tour is S0 S3 S2 S1.
  for (const int q : {q0, q1, q2, q3}) {
    push(t_[q]);
    push(t_[q + 1 == n_ ? 0 : q + 1]);
  }
  scratch_.clear();
  auto append = [&](int from, int to) {  // positions (from, to], wrapping
    for (int k = from + 1;; ++k) {
      if (k == n_) k = 0;
      scratch_.push_back(t_[k]);
      if (k == to) break;
    }
  };
  append(q0, q1);
  append(q3, q0);
  append(q2, q3);
  append(q1, q2);
  t_.swap(scratch_);
  for (int k = 0; k < n_; ++k) pos_[t_[k]] = k;
  cost_ = transformedCost();
}

bool LinKernighan::walkCuts(uint64_t* rng, int cuts[4]) {
  // Cut at the edge leaving a node forwards, or the one entering it when that is fixed.
  auto cutAt = [&](int v) {
    const int after = pos_[v], before = after == 0 ? n_ - 1 : after - 1;
    const bool take_after = (nextRandom(rng) & 1) != 0;
    const int first = take_after ? after : before, second = take_after ? before : after;
    for (const int q : {first, second}) {
      if (!p_.isFixed(t_[q], t_[q + 1 == n_ ? 0 : q + 1])) return q;
    }
    return -1;
  };
  const int v0 = static_cast<int>(nextRandom(rng) % static_cast<uint64_t>(n_));
  cuts[0] = cutAt(v0);
  if (cuts[0] < 0) return false;
  for (int k = 1; k < 4; ++k) {
    int v = v0;
    const int steps = 1 + static_cast<int>(nextRandom(rng) % 3);
    for (int s = 0; s < steps; ++s) {
      const auto& list = cand_[v];
      if (list.empty()) return false;
      // Hub lists hold every node; stay near by using the first few only.
      const size_t width = std::min<size_t>(list.size(), 8);
      v = list[nextRandom(rng) % width];
    }
    cuts[k] = cutAt(v);
    if (cuts[k] < 0) return false;
    for (int j = 0; j < k; ++j)
      if (cuts[j] == cuts[k]) return false;
  }
  return true;
}

void LinKernighan::segmentCuts(uint64_t* rng, int cuts[4]) {
  const int window = std::min(std::max(options_.segment_window, 8), n_);
  auto below = [rng](int bound) { return static_cast<int>(nextRandom(rng) % static_cast<uint64_t>(bound)); };
  auto open = [&](int q) { return !p_.isFixed(t_[q], t_[q + 1 == n_ ? 0 : q + 1]); };
  for (int attempt = 0; attempt < 64; ++attempt) {
    int q0 = below(n_);
    while (!open(q0)) q0 = q0 + 1 == n_ ? 0 : q0 + 1;
    cuts[0] = q0;
    int found = 1;
    for (int tries = 0; tries < 32 && found < 4; ++tries) {
      int q = q0 + 1 + below(window - 1);
      if (q >= n_) q -= n_;
      if (!open(q) || std::find(cuts, cuts + found, q) != cuts + found) continue;
      cuts[found++] = q;
    }
    if (found == 4) return;
  }
  // Tiny tours: the first four open edges (kick() checked that there are four).
  int found = 0;
  for (int q = 0; q < n_ && found < 4; ++q)
    if (open(q)) cuts[found++] = q;
}

int LinKernighan::openEdges() const {
  int count = 0;
  for (int q = 0; q < n_; ++q) count += p_.isFixed(t_[q], t_[q + 1 == n_ ? 0 : q + 1]) ? 0 : 1;
  return count;
}

bool LinKernighan::longEdgeCuts(uint64_t* rng, int cuts[4]) {
  // Four distinct open tour edges drawn with probability proportional to cost^2: on a
  // clustered instance these are the links between clusters, so the bridge reorders them.
  std::vector<double>& cum = cumulative_;
  cum.assign(static_cast<size_t>(n_), 0.0);
  double total = 0.0;
  for (int q = 0; q < n_; ++q) {
    const int a = t_[q], b = t_[q + 1 == n_ ? 0 : q + 1];
    if (!p_.isFixed(a, b)) total += p_.cost(a, b) * p_.cost(a, b);
    cum[q] = total;
  }
  if (!(total > 0.0)) return false;
  for (int k = 0; k < 4; ++k) {
    int tries = 0;
    while (true) {
      const double x = total * (static_cast<double>(nextRandom(rng) >> 11) * 0x1.0p-53);
      const int q = static_cast<int>(std::upper_bound(cum.begin(), cum.end(), x) - cum.begin());
      if (q < n_ && std::find(cuts, cuts + k, q) == cuts + k && !p_.isFixed(t_[q], t_[q + 1 == n_ ? 0 : q + 1])) {
        cuts[k] = q;
        break;
      }
      if (++tries > 32) return false;
    }
  }
  return true;
}

void LinKernighan::kick(uint64_t* rng) {
  if (n_ < 16 && openEdges() < 4) return;  // no double bridge fits (tiny fixed-end tours)
  int cuts[4];
  const int roll = static_cast<int>(nextRandom(rng) % 100);
  bool done = false;
  if (roll < options_.long_kick_percent) done = longEdgeCuts(rng, cuts);
  else if (roll < options_.long_kick_percent + options_.walk_kick_percent) done = walkCuts(rng, cuts);
  if (!done) segmentCuts(rng, cuts);
  std::sort(cuts, cuts + 4);
  applyDoubleBridge(cuts[0], cuts[1], cuts[2], cuts[3]);
}

}  // namespace pose::planning::internal
