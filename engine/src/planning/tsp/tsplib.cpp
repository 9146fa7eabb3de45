#include "pose/planning/tsp/tsplib.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_set>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"

namespace pose::planning {
namespace {

std::string trim(std::string_view s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const size_t e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

class Parser {
 public:
  Parser(std::string_view text, std::string source) : source_(std::move(source)) {
    std::string line;
    std::istringstream in{std::string(text)};
    while (std::getline(in, line)) lines_.push_back(line);
  }

  TsplibInstance parse() {
    TsplibInstance inst;
    std::string format;
    std::vector<double> xs, ys;
    bool have_coords = false, have_weights = false;
    std::vector<double> weights;
    for (; line_ < lines_.size(); ++line_) {
      const std::string raw = trim(lines_[line_]);
      if (raw.empty()) continue;
      const size_t colon = raw.find(':');
      const std::string key = trim(std::string_view(raw).substr(0, colon));
      const std::string value =
          colon == std::string::npos ? "" : trim(std::string_view(raw).substr(colon + 1));
      if (key == "EOF") break;
      if (key == "NAME") inst.name = value;
      else if (key == "TYPE") inst.type = value;
      else if (key == "COMMENT") continue;
      else if (key == "DIMENSION") {
        inst.dimension = parseInt(value, "DIMENSION");
        if (inst.dimension > kMaxCostMatrixNodes) {  // the dense matrix, not the text, would not fit
          fail("DIMENSION " + value + " is past the " + std::to_string(kMaxCostMatrixNodes) +
               " nodes the solver takes (its cost matrix is dense)");
        }
      }
      else if (key == "EDGE_WEIGHT_TYPE") inst.edge_weight_type = value;
      else if (key == "EDGE_WEIGHT_FORMAT") format = value;
      else if (key == "NODE_COORD_TYPE" || key == "DISPLAY_DATA_TYPE" || key == "CAPACITY") continue;
      else if (key == "NODE_COORD_SECTION") {
        requireDimension(inst);
        // Nothing is sized by DIMENSION before its data has been read: memory follows the
        // text, so a small file declaring 10^8 nodes fails at its end, not in an allocation.
        std::vector<double> read;
        std::unordered_set<int> seen;
        for (int k = 0; k < inst.dimension; ++k) {
          const double id = nextNumber("node id");
          if (id < 1 || id > inst.dimension || id != std::floor(id) || !seen.insert(static_cast<int>(id)).second) {
            fail("bad or repeated node id " + token_);
          }
          read.push_back(id);
          read.push_back(nextNumber("x coordinate"));
          read.push_back(nextNumber("y coordinate"));
        }
        xs.assign(inst.dimension, 0.0);
        ys.assign(inst.dimension, 0.0);
        for (size_t k = 0; k < read.size(); k += 3) {
          xs[static_cast<size_t>(read[k]) - 1] = read[k + 1];
          ys[static_cast<size_t>(read[k]) - 1] = read[k + 2];
        }
        have_coords = true;
      } else if (key == "EDGE_WEIGHT_SECTION") {
        requireDimension(inst);
        const size_t count = explicitCount(format, inst.dimension);
        weights.clear();
        for (size_t k = 0; k < count; ++k) weights.push_back(nextNumber("edge weight"));  // as read: see above
        have_weights = true;
      } else if (key == "DISPLAY_DATA_SECTION") {
        requireDimension(inst);
        // 64-bit count: 3 · DIMENSION overflows int past ~7e8 (fuzz finding); the text ends first.
        for (int64_t k = 0; k < 3 * static_cast<int64_t>(inst.dimension); ++k) nextNumber("display data");
      } else {
        fail("unknown keyword '" + key + "'");
      }
    }
    requireDimension(inst);
    if (inst.type != "TSP" && inst.type != "ATSP") fail("TYPE '" + inst.type + "' is not TSP or ATSP");
    const int n = inst.dimension;
    if (inst.edge_weight_type == "EXPLICIT") {
      if (!have_weights) fail("EDGE_WEIGHT_SECTION missing");
      inst.costs = explicitMatrix(format, n, weights);
    } else {
      if (!have_coords) fail("NODE_COORD_SECTION missing");
      const auto dist = distanceFunction(inst.edge_weight_type, xs, ys);
      inst.costs = CostMatrix::fromFunction(n, dist);
    }
    return inst;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(source_ + ":" + std::to_string(std::min(line_ + 1, lines_.size())) + ": " + what);
  }
  int parseInt(const std::string& s, const std::string& field) const {
    try {
      size_t used = 0;
      const int v = std::stoi(s, &used);
      if (used == s.size() && v >= 0) return v;
    } catch (const std::out_of_range&) {
      fail(field + " '" + s + "' is out of range (at most " + std::to_string(std::numeric_limits<int>::max()) + ")");
    } catch (const std::invalid_argument&) {
    }
    fail(field + " '" + s + "' is not a non-negative integer");
  }
  void requireDimension(const TsplibInstance& inst) const {
    if (inst.dimension <= 0) fail("DIMENSION missing or zero before the data");
  }
  /// Next number in the data, across lines.
  double nextNumber(const std::string& what) {
    while (true) {
      while (token_stream_ && token_stream_ >> token_) {
        try {
          size_t used = 0;
          const double v = std::stod(token_, &used);
          if (used == token_.size() && std::isfinite(v)) return v;
        } catch (const std::exception&) {
        }
        fail(what + " '" + token_ + "' is not a number");
      }
      if (++line_ >= lines_.size()) fail("file ends while reading " + what);
      token_stream_.clear();
      token_stream_.str(lines_[line_]);
    }
  }
  static size_t explicitCount(const std::string& format, int n) {
    const size_t m = static_cast<size_t>(n);
    if (format == "FULL_MATRIX") return m * m;
    if (format == "UPPER_ROW" || format == "LOWER_ROW" || format == "UPPER_COL" || format == "LOWER_COL")
      return m * (m - 1) / 2;
    if (format == "UPPER_DIAG_ROW" || format == "LOWER_DIAG_ROW" || format == "UPPER_DIAG_COL" ||
        format == "LOWER_DIAG_COL")
      return m * (m + 1) / 2;
    return 0;
  }
  CostMatrix explicitMatrix(const std::string& format, int n, const std::vector<double>& w) const {
    if (explicitCount(format, n) == 0) fail("EDGE_WEIGHT_FORMAT '" + format + "' is not supported");
    std::vector<std::vector<double>> rows(n, std::vector<double>(n, 0.0));
    size_t k = 0;
    if (format == "FULL_MATRIX") {
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) rows[i][j] = w[k++];
      return CostMatrix::fromRows(rows);
    }
    // Triangular forms of a symmetric matrix. A column-wise upper triangle lists the same
    // sequence as a row-wise lower one, and vice versa.
    const bool diag = format.find("DIAG") != std::string::npos;
    const bool upper_rows = format == "UPPER_ROW" || format == "UPPER_DIAG_ROW" ||
                            format == "LOWER_COL" || format == "LOWER_DIAG_COL";
    for (int i = 0; i < n; ++i) {
      const int j0 = upper_rows ? (diag ? i : i + 1) : 0;
      const int j1 = upper_rows ? n : (diag ? i + 1 : i);
      for (int j = j0; j < j1; ++j) rows[i][j] = rows[j][i] = w[k++];
    }
    for (int i = 0; i < n; ++i) rows[i][i] = 0.0;
    return CostMatrix::fromRows(rows);
  }
  std::function<double(int, int)> distanceFunction(const std::string& type,
                                                   const std::vector<double>& x,
                                                   const std::vector<double>& y) const {
    if (type == "EUC_2D") {
      return [&x, &y](int i, int j) { return std::floor(std::hypot(x[i] - x[j], y[i] - y[j]) + 0.5); };
    }
    if (type == "CEIL_2D") {
      return [&x, &y](int i, int j) { return std::ceil(std::hypot(x[i] - x[j], y[i] - y[j])); };
    }
    if (type == "ATT") {
      return [&x, &y](int i, int j) {
        const double dx = x[i] - x[j], dy = y[i] - y[j];
        const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
        const double t = std::floor(r + 0.5);
        return t < r ? t + 1.0 : t;
      };
    }
    if (type == "GEO") {
      // TSPLIB's geographic distance: DDD.MM coordinates, PI = 3.141592, R = 6378.388 km.
      return [&x, &y](int i, int j) {
        auto rad = [](double v) {
          const double deg = std::trunc(v);
          return 3.141592 * (deg + 5.0 * (v - deg) / 3.0) / 180.0;
        };
        const double q1 = std::cos(rad(y[i]) - rad(y[j]));
        const double q2 = std::cos(rad(x[i]) - rad(x[j]));
        const double q3 = std::cos(rad(x[i]) + rad(x[j]));
        return std::floor(6378.388 * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0);
      };
    }
    fail("EDGE_WEIGHT_TYPE '" + type + "' is not supported (EUC_2D, CEIL_2D, ATT, GEO, EXPLICIT)");
  }

  std::string source_;
  std::vector<std::string> lines_;
  size_t line_ = 0;
  std::istringstream token_stream_;
  std::string token_;
};

}  // namespace

TsplibInstance parseTsplib(std::string_view text, const std::string& source) {
  return Parser(text, source).parse();
}

TsplibInstance readTsplib(const std::string& path) {
  // Past the text bound: a full 10 000-node EXPLICIT matrix is ~10^8 numbers (~800 MB).
  constexpr uint64_t kMaxTsplibBytes = uint64_t{2} << 30;
  return parseTsplib(readWholeFile(path, "TSPLIB file", kMaxTsplibBytes), path);
}

}  // namespace pose::planning
