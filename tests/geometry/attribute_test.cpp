#include "scanfit/geometry/attribute.h"

#include <gtest/gtest.h>

namespace scanfit {
namespace {

TEST(Attribute, KeepsItsTypeAndConverts) {
  AttributeSet set;
  Attribute& label = set.add("label", ScalarType::Int32, 3);
  label.values<std::int32_t>()[1] = -7;
  EXPECT_EQ(set.find("label")->get(1), -7.0);
  EXPECT_THROW(label.values<float>(), std::bad_variant_access);  // the caller's bug, not a misread

  Attribute& red = set.add("red", ScalarType::UInt8, 3);
  red.set(0, 300.0);  // clamped, not wrapped
  red.set(1, -4.0);
  red.set(2, 41.6);   // rounded
  EXPECT_EQ(red.values<std::uint8_t>()[0], 255);
  EXPECT_EQ(red.values<std::uint8_t>()[1], 0);
  EXPECT_EQ(red.values<std::uint8_t>()[2], 42);
  EXPECT_EQ(scalar_size(ScalarType::Float64), 8u);
  EXPECT_EQ(scalar_name(ScalarType::UInt16), "ushort");
}

TEST(AttributeSet, AddFindRemoveGather) {
  AttributeSet set;
  set.add("a", ScalarType::Float32, 4);
  set.add("b", ScalarType::Int16, 4);
  for (int i = 0; i < 4; ++i) set.find("b")->set(std::size_t(i), i * 10);
  EXPECT_EQ(set.count(), 2u);
  // Adding an existing name with another type replaces it, and keeps the column order.
  set.add("a", ScalarType::Float64, 4);
  EXPECT_EQ(set.find("a")->type(), ScalarType::Float64);
  EXPECT_EQ(set.begin()->name(), "a");
  const std::vector<std::uint32_t> kept = {3, 1};
  set.gather(kept);
  EXPECT_EQ(set.find("b")->size(), 2u);
  EXPECT_EQ(set.find("b")->get(0), 30.0);
  EXPECT_EQ(set.find("b")->get(1), 10.0);
  set.remove("a");
  EXPECT_FALSE(set.contains("a"));
  EXPECT_EQ(set.count(), 1u);
}

}  // namespace
}  // namespace scanfit
