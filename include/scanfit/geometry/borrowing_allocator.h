#pragma once
//! \file
//! \brief std::allocator, except that a vector can start on memory another owner keeps alive: the
//! Python module hands a numpy array's points to the library this way, without copying them.

#include <cstddef>
#include <memory>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

namespace scanfit {

//! \brief Allocates as std::allocator does. One made by borrowed_vector() returns, once, the memory it
//! was lent, and on giving that back releases the lender's `owner` instead of freeing it. A copy of
//! a vector allocates afresh (select_on_container_copy_construction), so only the vector first built
//! on the memory, or one it is moved into, ever holds it.
//! Elements are default-initialised (a vector of Eigen vectors keeps the bytes it was lent; resize()
//! of std::allocator leaves Eigen's fixed-size vectors uninitialised as well).
template <class T>
class BorrowingAllocator {
 public:
  using value_type = T;
  // Moved and swapped vectors take their allocator along, so a lent buffer goes back to its lender.
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  // A vector assigned a copy lets go of a lent buffer rather than write into it.
  using propagate_on_container_copy_assignment = std::true_type;
  using is_always_equal = std::false_type;

  BorrowingAllocator() noexcept = default;
  template <class U>
  BorrowingAllocator(const BorrowingAllocator<U>& other) noexcept : loan_(other.loan_) {}  // NOLINT: rebinding

  T* allocate(std::size_t n) {
    if (loan_ && !loan_->taken && n <= loan_->size) {
      loan_->taken = true;
      return static_cast<T*>(loan_->data);
    }
    return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (loan_ && p == loan_->data) {
      loan_->owner.reset();
      return;
    }
    std::allocator<T>().deallocate(p, n);
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    if constexpr (sizeof...(Args) == 0)
      ::new (static_cast<void*>(p)) U;
    else
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  BorrowingAllocator select_on_container_copy_construction() const noexcept { return {}; }

  template <class U>
  bool operator==(const BorrowingAllocator<U>& other) const noexcept {
    return loan_ == other.loan_;
  }

  //! \brief An allocator whose first allocation of at most `size` elements is `data`; `owner` is
  //! released when that memory is given back.
  BorrowingAllocator(void* data, std::size_t size, std::shared_ptr<const void> owner)
      : loan_(std::make_shared<Loan>(Loan{data, size, std::move(owner), false})) {}

 private:
  template <class U>
  friend class BorrowingAllocator;
  struct Loan {
    void* data;
    std::size_t size;
    std::shared_ptr<const void> owner;
    bool taken;
  };
  std::shared_ptr<Loan> loan_;
};

//! \brief A vector of the `memory.size()` elements at `memory`, without copying them; `owner` keeps
//! the memory alive and is released when the vector lets go of it (destroyed, reallocated, assigned).
//! The caller reads the vector and does not write it: the memory stays the lender's (a numpy array
//! may be read-only). T must not need construction (Eigen's fixed-size vectors, arithmetic types).
template <class T>
std::vector<T, BorrowingAllocator<T>> borrowed_vector(std::span<const T> memory, std::shared_ptr<const void> owner) {
  std::vector<T, BorrowingAllocator<T>> v(
      BorrowingAllocator<T>(const_cast<T*>(memory.data()), memory.size(), std::move(owner)));  // NOLINT: see above
  v.reserve(memory.size());
  v.resize(memory.size());
  return v;
}

}  // namespace scanfit
