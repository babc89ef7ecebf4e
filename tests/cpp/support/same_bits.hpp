#pragma once
// Bit-for-bit equality of doubles and matrices, for the tests that prove an exact speedup
// leaves results unchanged (test_step_memo.cpp, test_search_shortcuts.cpp).

#include <Eigen/Core>

#include <cstddef>
#include <cstring>

namespace hrmplan::test {

/// Same shape and the same bits in every entry (NaN equals itself, 0 and -0 differ).
inline bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * std::size_t(a.size())) == 0;
}
/// The same bits.
inline bool same_double(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

}  // namespace hrmplan::test
