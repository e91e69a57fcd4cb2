#pragma once
// A target the code does not meet yet. The test asserts a regression floor at today's figure (less a
// small margin) and states the target here, so the gap stays visible: printed, and recorded in the
// test's XML report (ctest --output-junit, or the gtest binary's --gtest_output=xml).

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

namespace scanfit::test {

// `figure` names what is measured (e.g. "ari"); `higher_is_better` says which way the target lies.
inline void record_shortfall(const std::string& figure, double measured, double target, bool higher_is_better = true) {
  ::testing::Test::RecordProperty(figure + "_measured", std::to_string(measured));
  ::testing::Test::RecordProperty(figure + "_target", std::to_string(target));
  const bool met = higher_is_better ? measured >= target : measured <= target;
  std::printf("%s %s: %.4g, target %s %.4g\n", met ? "target met" : "known shortfall", figure.c_str(), measured,
              higher_is_better ? ">=" : "<=", target);
}

}  // namespace scanfit::test
