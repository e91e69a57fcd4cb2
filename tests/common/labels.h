#pragma once
// The true surface id of every point of a generated scan (its int `label` property), -1 without one.

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "scanfit/geometry/property_names.h"
#include "scanfit/geometry/shape.h"

namespace scanfit::test {

inline std::vector<std::int32_t> labels_of(const Shape& shape) {
  const Attribute* column = shape.attributes.find(prop::k_label);
  EXPECT_NE(column, nullptr);
  std::vector<std::int32_t> out(shape.size(), -1);
  if (column)
    for (std::size_t i = 0; i < shape.size(); ++i) out[i] = static_cast<std::int32_t>(column->get(i));
  return out;
}

}  // namespace scanfit::test
