#include "one_tree.hpp"

#include <algorithm>
#include <limits>

namespace pose::planning::internal {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}  // namespace

OneTreeSolver::OneTreeSolver(const SymmetricProblem& p)
    : n_(p.size()), w0_(static_cast<size_t>(n_) * static_cast<size_t>(n_)) {
  fixed_weight_ = -static_cast<float>(p.forbiddenCost());
  const double forbidden = p.forbiddenCost();
  for (int u = 0; u < n_; ++u) {
    float* row = &w0_[static_cast<size_t>(u) * static_cast<size_t>(n_)];
    for (int v = 0; v < n_; ++v) {
      const double c = p.cost(u, v);
      row[v] = c < forbidden ? static_cast<float>(c) : kInf;
    }
    row[u] = kInf;
  }
  if (const int h = p.hub(); h >= 0) {  // hub edges are priced as edges into the start
    for (int v = 0; v < n_; ++v) {
      if (v == h || p.forbidden(h, v)) continue;
      w0_[static_cast<size_t>(h) * static_cast<size_t>(n_) + static_cast<size_t>(v)] =
          w0_[static_cast<size_t>(v) * static_cast<size_t>(n_) + static_cast<size_t>(h)] =
              static_cast<float>(p.candidateCost(h, v));
    }
  }
  for (int u = 0; u < n_; ++u) {
    for (const int v : p.fixedPartners(u)) {
      if (v < 0) continue;
      w0_[static_cast<size_t>(u) * static_cast<size_t>(n_) + static_cast<size_t>(v)] = fixed_weight_;
      if (v > u) fixed_real_ += p.candidateCost(u, v);  // the bound counts their real cost
    }
  }
  parent_.resize(n_);
  order_.resize(n_);
  edge_.resize(n_);
  degree_.resize(n_);
  key_.resize(n_);
  where_.assign(n_, -1);
  done_.resize(n_);
  parent_fixed_.resize(n_);
}

bool OneTreeSolver::usable(float w) const { return w != kInf && w != fixed_weight_; }

void OneTreeSolver::countEdge(int a, int b, float w, bool fixed, const std::vector<float>& pi) {
  if (fixed) fixed_pi_ += static_cast<double>(pi[a]) + pi[b];
  else weight_ += w;
  ++degree_[a];
  ++degree_[b];
}

double OneTreeSolver::bound(const std::vector<float>& pi) const {
  double pi_sum = 0.0;
  for (const float x : pi) pi_sum += x;
  return weight_ + fixed_real_ + fixed_pi_ - 2.0 * pi_sum;
}

void OneTreeSolver::addNodeZero(const std::vector<float>& pi, const int* neighbours, const float* weights,
                                int count) {
  int first = -1, second = -1;
  float first_w = kInf, second_w = kInf;
  for (int k = 0; k < count; ++k) {
    const int v = neighbours ? neighbours[k] : k + 1;
    const float c = (weights ? weights[k] : w0(0, v)) + pi[0] + pi[v];
    if (c < first_w) {
      second = first, second_w = first_w;
      first = v, first_w = c;
    } else if (c < second_w) {
      second = v, second_w = c;
    }
  }
  order_[n_ - 1] = 0;
  parent_[0] = first;
  edge_[0] = first_w;
  if (first >= 0) countEdge(0, first, first_w, w0(0, first) == fixed_weight_, pi);
  if (second >= 0 && second_w != kInf) countEdge(0, second, second_w, w0(0, second) == fixed_weight_, pi);
}

double OneTreeSolver::solve(const std::vector<float>& pi) {
  std::fill(degree_.begin(), degree_.end(), 0);
  weight_ = fixed_pi_ = 0.0;
  remaining_.resize(static_cast<size_t>(n_ - 2));
  for (int v = 2; v < n_; ++v) {
    remaining_[static_cast<size_t>(v - 2)] = v;
    key_[v] = kInf;
  }
  int u = 1;
  order_[0] = 1;
  parent_[1] = -1;
  for (int added = 1; added < n_ - 1; ++added) {
    const float* row = &w0_[static_cast<size_t>(u) * static_cast<size_t>(n_)];
    const float pu = pi[u];
    size_t next = 0;
    float next_key = kInf;
    for (size_t i = 0; i < remaining_.size(); ++i) {
      const int v = remaining_[i];
      const float c = row[v] + pu + pi[v];
      if (c < key_[v]) {
        key_[v] = c;
        parent_[v] = u;
      }
      if (key_[v] < next_key || i == 0) {
        next = i;
        next_key = key_[v];
      }
    }
    u = remaining_[next];
    remaining_[next] = remaining_.back();
    remaining_.pop_back();
    order_[added] = u;
    edge_[u] = key_[u];
    countEdge(u, parent_[u], key_[u], w0(u, parent_[u]) == fixed_weight_, pi);
  }
  addNodeZero(pi, nullptr, nullptr, n_ - 1);
  return bound(pi);
}

void OneTreeSolver::buildSparse(int k) {
  // Undirected edge set: each node's k cheapest, its fixed edges, the current tree.
  std::vector<std::vector<int>> adj(static_cast<size_t>(n_));
  std::vector<std::pair<float, int>> nearest;  // max-heap of the k cheapest so far
  for (int u = 0; u < n_; ++u) {
    nearest.clear();
    const float* row = &w0_[static_cast<size_t>(u) * static_cast<size_t>(n_)];
    for (int v = 0; v < n_; ++v) {
      if (v == u || row[v] == kInf) continue;
      if (static_cast<int>(nearest.size()) < k) {
        nearest.emplace_back(row[v], v);
        std::push_heap(nearest.begin(), nearest.end());
      } else if (row[v] < nearest.front().first) {
        std::pop_heap(nearest.begin(), nearest.end());
        nearest.back() = {row[v], v};
        std::push_heap(nearest.begin(), nearest.end());
      }
    }
    for (const auto& [w, v] : nearest) {
      adj[static_cast<size_t>(u)].push_back(v);
      adj[static_cast<size_t>(v)].push_back(u);
    }
  }
  for (int v = 0; v < n_; ++v) {
    if (parent_[v] < 0) continue;
    adj[static_cast<size_t>(v)].push_back(parent_[v]);
    adj[static_cast<size_t>(parent_[v])].push_back(v);
  }
  offset_.assign(1, 0);
  to_.clear();
  weight_of_.clear();
  for (int u = 0; u < n_; ++u) {
    auto& list = adj[static_cast<size_t>(u)];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    for (const int v : list) {
      to_.push_back(v);
      weight_of_.push_back(w0(u, v));
    }
    offset_.push_back(static_cast<int>(to_.size()));
  }
}

namespace {

/// Indexed binary min-heap over node keys (push doubles as decrease-key); raw pointers so
/// the hot loop keeps them in registers.
struct IndexedHeap {
  int* heap;
  int* where;
  const float* key;
  int size = 0;

  void push(int v) {
    int at = where[v];
    if (at < 0) at = size++;
    while (at > 0) {  // sift up
      const int up = (at - 1) / 2;
      if (!(key[v] < key[heap[up]])) break;
      heap[at] = heap[up];
      where[heap[at]] = at;
      at = up;
    }
    heap[at] = v;
    where[v] = at;
  }
  int pop() {
    const int top = heap[0];
    where[top] = -1;
    const int v = heap[--size];
    if (size == 0) return top;
    int at = 0;
    while (true) {  // sift down
      int child = 2 * at + 1;
      if (child >= size) break;
      if (child + 1 < size && key[heap[child + 1]] < key[heap[child]]) ++child;
      if (!(key[heap[child]] < key[v])) break;
      heap[at] = heap[child];
      where[heap[at]] = at;
      at = child;
    }
    heap[at] = v;
    where[v] = at;
    return top;
  }
};

}  // namespace

double OneTreeSolver::solveSparse(const std::vector<float>& pi, int k) {
  if (offset_.empty()) buildSparse(k);
  std::fill(degree_.begin(), degree_.end(), 0);
  std::fill(key_.begin(), key_.end(), kInf);
  std::fill(done_.begin(), done_.end(), 0);
  heap_.resize(static_cast<size_t>(n_));
  weight_ = fixed_pi_ = 0.0;
  const int* offset = offset_.data();
  const int* to = to_.data();
  const float* w = weight_of_.data();
  const float* p = pi.data();
  float* key = key_.data();
  int* parent = parent_.data();
  uint8_t* done = done_.data();
  uint8_t* parent_fixed = parent_fixed_.data();
  IndexedHeap heap{heap_.data(), where_.data(), key};
  done[0] = 1;  // node 0 joins last, by its two cheapest edges
  key[1] = 0.0f;
  parent[1] = -1;
  heap.push(1);
  int added = 0;
  while (heap.size > 0) {
    const int u = heap.pop();
    done[u] = 1;
    order_[added++] = u;
    if (parent[u] >= 0) {
      edge_[u] = key[u];
      countEdge(u, parent[u], key[u], parent_fixed[u] != 0, pi);
    }
    const float pu = p[u];
    for (int e = offset[u]; e < offset[u + 1]; ++e) {
      const int v = to[e];
      if (done[v]) continue;
      const float c = w[e] + pu + p[v];
      if (c < key[v]) {
        key[v] = c;
        parent[v] = u;
        parent_fixed[v] = w[e] == fixed_weight_ ? 1 : 0;
        heap.push(v);
      }
    }
  }
  if (added != n_ - 1) return solve(pi);  // cannot happen: the tree's edges connect it
  addNodeZero(pi, &to_[offset_[0]], &weight_of_[offset_[0]], offset_[1] - offset_[0]);
  return bound(pi);
}

}  // namespace pose::planning::internal
