#pragma once
// Budgets of the tests (issue 11): a test of an outcome must not depend on the clock.

namespace hrmplan::test {

/// A time limit no outcome test comes near, even under the sanitizers on a loaded machine:
/// tests of outcomes end by iteration limits; only the tests of the limits themselves look at
/// the clock, with margins.
inline constexpr double kGenerousSeconds = 600.0;

}  // namespace hrmplan::test
