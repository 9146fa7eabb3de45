#include "symmetric_reduction.hpp"

#include <algorithm>
#include <stdexcept>

namespace pose::planning::internal {

SymmetricProblem::SymmetricProblem(const CostMatrix& costs, const TourEnds& ends)
    : original_(costs), ends_(ends), n_(costs.size()) {
  const bool symmetric = costs.isSymmetric();
  form_ = !symmetric ? Form::kTwin : ends.kind == TourKind::kOpenFreeEnd ? Form::kDummy : Form::kPlain;
  size_ = form_ == Form::kTwin ? 2 * n_ : form_ == Form::kDummy ? n_ + 1 : n_;
  // Far above any tour: never worth using, and still finite in gain arithmetic.
  forbidden_cost_ = 1e6 * (costs.maxCost() + 1.0);
  cost_.assign(static_cast<size_t>(size_) * static_cast<size_t>(size_), 0.0);
  fixed_.assign(static_cast<size_t>(size_), {-1, -1});
  const int s = ends.start;
  if (form_ != Form::kTwin) {
    const std::vector<double>& rows = costs.rowMajor();
    for (int i = 0; i < n_; ++i) {
      std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>(i) * n_, n_, &at(i, 0));
      at(i, i) = 0.0;
    }
    if (form_ == Form::kDummy) {
      hub_ = n_;  // cost(D, j) = 0 for every j
      fix(hub_, s);
    } else if (ends.kind == TourKind::kOpenFixedEnd) {
      fix(ends.end, s);
      closing_cost_ = costs(ends.end, s);
    }
    return;
  }
  for (int u = 0; u < size_; ++u) {
    for (int v = 0; v < size_; ++v) {
      if (u == v) continue;
      const int i = u / 2, j = v / 2;
      if (i == j) continue;                                   // twin edge: cost 0
      if ((u & 1) == (v & 1)) { at(u, v) = forbidden_cost_; continue; }  // in–in, out–out
      at(u, v) = (u & 1) ? costs(i, j) : costs(j, i);         // out_i–in_j is i -> j
    }
  }
  for (int i = 0; i < n_; ++i) fix(2 * i, 2 * i + 1);
  const int in_s = 2 * s;
  if (ends.kind == TourKind::kOpenFreeEnd) {
    hub_ = in_s;
    for (int i = 0; i < n_; ++i)
      if (i != s) at(2 * i + 1, in_s) = at(in_s, 2 * i + 1) = 0.0;
  } else if (ends.kind == TourKind::kOpenFixedEnd) {
    const int out_e = 2 * ends.end + 1;
    for (int v = 0; v < size_; v += 2)
      if (v != out_e - 1) at(out_e, v) = at(v, out_e) = forbidden_cost_;
    for (int u = 1; u < size_; u += 2)
      if (u != in_s + 1) at(in_s, u) = at(u, in_s) = forbidden_cost_;
    at(out_e, in_s) = at(in_s, out_e) = 0.0;
    fix(out_e, in_s);
  }
}

void SymmetricProblem::fix(int u, int v) {
  for (const auto& [a, b] : {std::pair{u, v}, std::pair{v, u}}) {
    auto& slots = fixed_[static_cast<size_t>(a)];
    if (slots[0] < 0) slots[0] = b;
    else slots[1] = b;
  }
}

double SymmetricProblem::candidateCost(int u, int v) const {
  if (hub_ < 0 || (u != hub_ && v != hub_)) return cost(u, v);
  const int other = u == hub_ ? v : u;
  if (isFixed(u, v)) return 0.0;
  if (form_ == Form::kDummy) return original_(ends_.start, other);
  return original_(other / 2, ends_.start);  // out_i–in_start: i -> start
}

std::vector<int> SymmetricProblem::toTour(const std::vector<int>& order) const {
  std::vector<int> tour;
  tour.reserve(static_cast<size_t>(size_));
  if (form_ == Form::kDummy) tour.push_back(hub_);
  for (const int v : order) {
    if (form_ == Form::kTwin) {
      tour.push_back(2 * v);
      tour.push_back(2 * v + 1);
    } else {
      tour.push_back(v);
    }
  }
  return tour;
}

std::vector<int> SymmetricProblem::toOrder(const std::vector<int>& tour) const {
  const int m = static_cast<int>(tour.size());
  const int first = form_ == Form::kTwin ? 2 * ends_.start : ends_.start;
  const int p = static_cast<int>(std::find(tour.begin(), tour.end(), first) - tour.begin());
  auto node = [&](int k) { return tour[static_cast<size_t>(((k % m) + m) % m)]; };
  // Walk away from the neighbour that must not follow the start: the dummy, the fixed end,
  // or (twin form) anything but out_start.
  int step = 1;
  if (form_ == Form::kTwin) step = node(p + 1) == first + 1 ? 1 : -1;
  else if (form_ == Form::kDummy) step = node(p + 1) == hub_ ? -1 : 1;
  else if (ends_.kind == TourKind::kOpenFixedEnd) step = node(p + 1) == ends_.end ? -1 : 1;
  std::vector<int> order;
  order.reserve(static_cast<size_t>(n_));
  for (int k = 0; k < m; ++k) {
    const int v = node(p + step * k);
    if (form_ == Form::kTwin) {
      if ((v & 1) == 0) order.push_back(v / 2);
    } else if (v != hub_ || form_ != Form::kDummy) {
      order.push_back(v);
    }
  }
  if (static_cast<int>(order.size()) != n_) throw std::logic_error("SymmetricProblem: tour does not map back");
  return order;
}

}  // namespace pose::planning::internal
