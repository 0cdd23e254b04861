#pragma once
// Minimal test harness for the C++ tests: CHECK(cond) and CHECK_NEAR(a, b, tol) count failures;
// each test binary returns the failure count from main via aeroqp_test::report().
#include <cmath>
#include <cstdio>

namespace aeroqp_test {
inline int& failures() {
  static int n = 0;
  return n;
}
inline int& checks() {
  static int n = 0;
  return n;
}
inline int report(const char* name) {
  std::printf("%s: %d checks, %d failures\n", name, checks(), failures());
  return failures() == 0 ? 0 : 1;
}
}  // namespace aeroqp_test

#define CHECK(cond)                                                         \
  do {                                                                      \
    ++aeroqp_test::checks();                                                \
    if (!(cond)) {                                                          \
      ++aeroqp_test::failures();                                            \
      std::printf("%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                                       \
  } while (0)

#define CHECK_NEAR(a, b, tol)                                                                       \
  do {                                                                                              \
    ++aeroqp_test::checks();                                                                        \
    const double aq_a_ = (a), aq_b_ = (b);                                                          \
    if (!(std::abs(aq_a_ - aq_b_) <= (tol))) {                                                      \
      ++aeroqp_test::failures();                                                                    \
      std::printf("%s:%d: CHECK_NEAR failed: %s = %.17g vs %s = %.17g (tol %g)\n", __FILE__, __LINE__, \
                  #a, aq_a_, #b, aq_b_, static_cast<double>(tol));                                  \
    }                                                                                               \
  } while (0)
