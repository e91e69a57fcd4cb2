// A vector over lent memory: it reads that memory, never writes or frees it, and lets the lender's
// owner go exactly when it stops using the memory.

#include "scanfit/geometry/borrowing_allocator.h"

#include <array>
#include <memory>
#include <utility>

#include <gtest/gtest.h>

#include "scanfit/geometry/shape.h"

namespace scanfit {
namespace {

struct Lender {
  std::array<Eigen::Vector3f, 4> memory{{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}}};
  std::shared_ptr<int> owner = std::make_shared<int>(0);
  std::weak_ptr<int> watch = owner;

  PositionVector lend() { return borrowed_vector<Eigen::Vector3f>(memory, std::exchange(owner, nullptr)); }
  bool released() const { return watch.expired(); }
};

TEST(BorrowingAllocator, AVectorOverLentMemoryReadsItInPlace) {
  Lender lender;
  {
    const PositionVector v = lender.lend();
    ASSERT_EQ(v.size(), 4u);
    EXPECT_EQ(v.data(), lender.memory.data());
    EXPECT_EQ(v[3], Eigen::Vector3f(10, 11, 12));
    EXPECT_FALSE(lender.released());
  }
  EXPECT_TRUE(lender.released());
  EXPECT_EQ(lender.memory[0], Eigen::Vector3f(1, 2, 3));
}

TEST(BorrowingAllocator, MovesCarryTheLoanAndCopiesAllocateAfresh) {
  Lender lender;
  PositionVector v = lender.lend();
  const PositionVector copy = v;
  EXPECT_NE(copy.data(), lender.memory.data());
  EXPECT_EQ(copy, v);
  PositionVector moved = std::move(v);
  EXPECT_EQ(moved.data(), lender.memory.data());
  Shape shape;
  shape.positions = std::move(moved);
  EXPECT_EQ(shape.positions.data(), lender.memory.data());
  EXPECT_FALSE(lender.released());
  shape.positions = copy;  // assigned a copy, it lets go of the lent memory rather than write into it
  EXPECT_TRUE(lender.released());
  EXPECT_NE(shape.positions.data(), lender.memory.data());
  EXPECT_EQ(lender.memory[1], Eigen::Vector3f(4, 5, 6));
}

TEST(BorrowingAllocator, GrowingBeyondTheLoanMovesToOwnMemoryAndReleasesIt) {
  Lender lender;
  PositionVector v = lender.lend();
  v.push_back({13, 14, 15});
  EXPECT_TRUE(lender.released());
  EXPECT_NE(v.data(), lender.memory.data());
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(v[4], Eigen::Vector3f(13, 14, 15));
}

TEST(BorrowingAllocator, WithoutALoanItIsAPlainVector) {
  PositionVector v(3, Eigen::Vector3f::Ones());
  v.resize(5, Eigen::Vector3f::Zero());
  PositionVector w;
  w = v;
  EXPECT_EQ(w, v);
  EXPECT_EQ(w[4], Eigen::Vector3f::Zero());
}

}  // namespace
}  // namespace scanfit
