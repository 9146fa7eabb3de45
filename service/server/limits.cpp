#include "server/limits.hpp"

#include <cmath>
#include <cstdio>

namespace pose::service {

std::string formatLimit(double value) {
  char buf[40];
  if (std::isfinite(value) && value == std::floor(value) && std::abs(value) < 1e15) {
    std::snprintf(buf, sizeof(buf), "%.0f", value);
  } else {
    std::snprintf(buf, sizeof(buf), "%.6g", value);
  }
  return buf;
}

void requireWithin(double value, double limit, const std::string& what, const char* name) {
  if (value <= limit) return;
  throw LimitExceeded(what + " " + formatLimit(value) + " exceeds the limit " + name + " = " + formatLimit(limit));
}

}  // namespace pose::service
