#include "pose/core/error.hpp"

#include <sstream>

namespace pose {

void requireArgument(bool ok, const std::string& what, const std::string& field, double value,
                     const std::string& requirement) {
  if (ok) return;
  std::ostringstream os;
  os << what << ": " << field << " = " << value << " (" << requirement << ")";
  throw InvalidArgument(os.str());
}

}  // namespace pose
