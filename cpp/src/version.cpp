#include "aeroqp/version.hpp"

namespace aeroqp {
const char* version() { return "0.1.0"; }
}  // namespace aeroqp
