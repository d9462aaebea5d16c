// Vectors whose elements are left unwritten when sized, so that the first parallel loop that
// writes them also takes their page faults, on every thread at once. A fresh page costs a fault
// and a clear when first written; on the virtual machines this project is measured on that is
// about 1 s per GB, and the value-initialising resize of std::vector paid it on one thread
// (0.3 s of a 3.7M-triangle ntf run for its tensor, tensor-buffer and per-edge arrays).
#pragma once

#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace md {

// std::allocator whose construct() with no arguments default-initialises (a no-op for
// trivially default-constructible types) instead of value-initialising.
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// A vector for arrays that a loop fills completely before anything reads them.
template <typename T>
using UnfilledVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace md
