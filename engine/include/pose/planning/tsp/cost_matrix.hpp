#pragma once
/// Dense travel-cost matrix of a tour problem: cost(i, j) is the cost of going from node i
/// to node j (metres, seconds, or TSPLIB units; asymmetric allowed). Validated on
/// construction: square, finite, non-negative. The diagonal is never used.
#include <cstdint>
#include <functional>
#include <vector>

namespace pose::planning {

/// Most nodes a cost matrix may have: it is dense (n² doubles: 800 MB at this size), and the
/// solver's symmetric form of an asymmetric problem has twice the nodes. A larger n is
/// refused with InvalidArgument before anything is allocated.
inline constexpr int kMaxCostMatrixNodes = 10000;

class CostMatrix {
 public:
  CostMatrix() = default;
  /// n × n matrix from a row-major array of n·n values. Throws InvalidArgument naming the
  /// first bad entry (row, column, value) or the size mismatch.
  CostMatrix(int n, std::vector<double> row_major);
  /// From rows (each must have rows.size() entries); throws InvalidArgument naming the row.
  static CostMatrix fromRows(const std::vector<std::vector<double>>& rows);
  /// From an integer matrix (TSPLIB-style); values are converted exactly up to 2^53.
  static CostMatrix fromRows(const std::vector<std::vector<int64_t>>& rows);
  /// Evaluates cost(i, j) once for every ordered pair i != j (diagonal set to 0).
  static CostMatrix fromFunction(int n, const std::function<double(int, int)>& cost);

  int size() const { return n_; }
  double operator()(int from, int to) const {
    return data_[static_cast<size_t>(from) * static_cast<size_t>(n_) + static_cast<size_t>(to)];
  }
  /// True if cost(i, j) == cost(j, i) for all i != j.
  bool isSymmetric() const;
  /// Largest off-diagonal entry (0 for n < 2).
  double maxCost() const;
  const std::vector<double>& rowMajor() const { return data_; }

 private:
  int n_ = 0;
  std::vector<double> data_;
};

}  // namespace pose::planning
