#include "pose/planning/tsp/cost_matrix.hpp"

#include <cmath>
#include <sstream>

#include "pose/core/error.hpp"

namespace pose::planning {
namespace {

void requireSize(size_t n) {
  if (n > static_cast<size_t>(kMaxCostMatrixNodes)) {
    throw InvalidArgument("CostMatrix: " + std::to_string(n) + " nodes (at most " +
                          std::to_string(kMaxCostMatrixNodes) + ": the matrix is dense, " + std::to_string(n) +
                          " nodes would need " + std::to_string(n * n * sizeof(double) >> 20) + " MiB)");
  }
}

}  // namespace

CostMatrix::CostMatrix(int n, std::vector<double> row_major) : n_(n), data_(std::move(row_major)) {
  if (n < 0) throw InvalidArgument("CostMatrix: size " + std::to_string(n) + " is negative");
  requireSize(static_cast<size_t>(n));
  const size_t expected = static_cast<size_t>(n) * static_cast<size_t>(n);
  if (data_.size() != expected) {
    throw InvalidArgument("CostMatrix: " + std::to_string(data_.size()) +
                          " values given for a " + std::to_string(n) + " x " +
                          std::to_string(n) + " matrix (need " + std::to_string(expected) + ")");
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double c = (*this)(i, j);
      if (i == j) continue;
      if (!std::isfinite(c) || c < 0.0) {
        std::ostringstream os;
        os << "CostMatrix: cost(" << i << ", " << j << ") = " << c
           << " (costs must be finite and >= 0)";
        throw InvalidArgument(os.str());
      }
    }
  }
}

namespace {
template <typename T>
CostMatrix fromRowsImpl(const std::vector<std::vector<T>>& rows) {
  const size_t n = rows.size();
  requireSize(n);
  std::vector<double> data;
  data.reserve(n * n);
  for (size_t i = 0; i < n; ++i) {
    if (rows[i].size() != n) {
      throw InvalidArgument("CostMatrix: row " + std::to_string(i) + " has " +
                            std::to_string(rows[i].size()) + " entries, the matrix has " +
                            std::to_string(n) + " rows (it must be square)");
    }
    for (const T v : rows[i]) data.push_back(static_cast<double>(v));
  }
  return CostMatrix(static_cast<int>(n), std::move(data));
}
}  // namespace

CostMatrix CostMatrix::fromRows(const std::vector<std::vector<double>>& rows) {
  return fromRowsImpl(rows);
}
CostMatrix CostMatrix::fromRows(const std::vector<std::vector<int64_t>>& rows) {
  return fromRowsImpl(rows);
}

CostMatrix CostMatrix::fromFunction(int n, const std::function<double(int, int)>& cost) {
  if (n < 0) throw InvalidArgument("CostMatrix: size " + std::to_string(n) + " is negative");
  requireSize(static_cast<size_t>(n));
  std::vector<double> data(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) data[static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(j)] = cost(i, j);
  return CostMatrix(n, std::move(data));
}

bool CostMatrix::isSymmetric() const {
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j)
      if ((*this)(i, j) != (*this)(j, i)) return false;
  return true;
}

double CostMatrix::maxCost() const {
  double m = 0.0;
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j)
      if (i != j) m = std::max(m, (*this)(i, j));
  return m;
}

}  // namespace pose::planning
