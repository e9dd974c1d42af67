#pragma once
// A zero-filled array of trivially copyable records in anonymous memory the kernel is asked to
// back with transparent huge pages (madvise(MADV_HUGEPAGE), 2 MiB pages): the voxel tables are
// hundreds of megabytes read at random, and on this (virtualised) machine a 4 KiB page's TLB miss
// costs more than the cache miss itself (docs/BENCHMARKS.md: 2-3x faster voxelization).
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#include <sys/mman.h>

namespace metroloc::mapping {

template <class T>
class HugePageArray {
  static_assert(std::is_trivially_copyable_v<T>, "records only");

 public:
  HugePageArray() = default;
  explicit HugePageArray(std::size_t n) : n_(n) {
    if (n == 0) return;
    bytes_ = n * sizeof(T);
    void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    if (bytes_ >= (std::size_t(2) << 20)) ::madvise(p, bytes_, MADV_HUGEPAGE);  // a hint: fine if refused
    data_ = static_cast<T*>(p);
  }
  ~HugePageArray() { release(); }
  HugePageArray(const HugePageArray&) = delete;
  HugePageArray& operator=(const HugePageArray&) = delete;
  HugePageArray(HugePageArray&& o) noexcept { *this = std::move(o); }
  HugePageArray& operator=(HugePageArray&& o) noexcept {
    if (this != &o) {
      release();
      data_ = std::exchange(o.data_, nullptr);
      n_ = std::exchange(o.n_, 0);
      bytes_ = std::exchange(o.bytes_, 0);
    }
    return *this;
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return n_; }
  std::size_t bytes() const { return bytes_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + n_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + n_; }

 private:
  void release() {
    if (data_) ::munmap(data_, bytes_);
    data_ = nullptr, n_ = 0, bytes_ = 0;
  }
  T* data_ = nullptr;
  std::size_t n_ = 0, bytes_ = 0;
};

// A std::allocator for large vectors (the voxels of a tile, the filters' arrays) with the same
// huge page hint: on this virtualised machine a page fault costs microseconds, and a vector of
// hundreds of MB in 4 KiB pages spent more time faulting its pages in than being filled (the
// voxels of one tile: 1.5 s of 2.2 s).
template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}
  static constexpr std::size_t kLarge = std::size_t(2) << 20;
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kLarge) {
      void* p = std::malloc(bytes ? bytes : 1);
      if (!p) throw std::bad_alloc();
      return static_cast<T*>(p);
    }
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    ::madvise(p, bytes, MADV_HUGEPAGE);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kLarge) std::free(p);
    else ::munmap(p, bytes);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const { return false; }
};

}  // namespace metroloc::mapping
