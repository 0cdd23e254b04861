#include <cstring>

#include "aeroqp/version.hpp"
#include "check.hpp"

int main() {
  CHECK(std::strcmp(aeroqp::version(), "0.1.0") == 0);
  return aeroqp_test::report("test_version");
}
