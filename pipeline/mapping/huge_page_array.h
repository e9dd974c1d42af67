#pragma once
// An array of trivially copyable records in anonymous memory the kernel is asked to back with
// transparent huge pages (madvise(MADV_HUGEPAGE), 2 MiB pages): the voxel tables are hundreds of
// megabytes read at random, and on this (virtualised) machine a 4 KiB page's TLB miss costs more
// than the cache miss itself (docs/BENCHMARKS.md: 2-3x faster voxelization).
//
// Large mappings come from and go back to a process-wide PageCache: a fresh page costs the
// kernel's zeroing and, on a virtual machine, the host's fault (measured: a third of the
// voxelization's time), so memory freed by one merge or tile is reused by the next. Recycled
// memory is NOT zero-filled: write an element before reading it.
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#include <sys/mman.h>

namespace metroloc::mapping {

// Released large mappings kept for reuse, up to a limit of bytes (thread-safe). acquire() gives
// the smallest cached mapping of at least `bytes` and at most twice that (its size in `bytes`:
// a small request does not take the mapping a large one will want), else a new one; release()
// keeps a mapping while the cache stays within its limit (oldest evicted first).
class PageCache {
 public:
  static constexpr std::size_t kLarge = std::size_t(2) << 20;  // smaller requests use malloc
  static constexpr std::size_t kDefaultLimitBytes = std::size_t(1) << 30;  // export.page_cache_mb
  static void* acquire(std::size_t& bytes);
  static void release(void* p, std::size_t bytes);
  // The cache's limit (0: no cache); lowering it gives the excess back at once.
  static void setLimit(std::size_t bytes);
  static std::size_t limit();
  static std::size_t cachedBytes();
};

template <class T>
class HugePageArray {
  static_assert(std::is_trivially_copyable_v<T>, "records only");

 public:
  HugePageArray() = default;
  explicit HugePageArray(std::size_t n) : n_(n) {
    if (n == 0) return;
    bytes_ = n * sizeof(T);
    data_ = static_cast<T*>(PageCache::acquire(bytes_));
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
    if (data_) PageCache::release(data_, bytes_);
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
  T* allocate(std::size_t n) {
    std::size_t bytes = n * sizeof(T);
    if (bytes < PageCache::kLarge) {
      void* p = std::malloc(bytes ? bytes : 1);
      if (!p) throw std::bad_alloc();
      return static_cast<T*>(p);
    }
    return static_cast<T*>(PageCache::acquire(bytes));
  }
  // resize() leaves new elements default-initialized, not zeroed: the voxel and filter arrays are
  // written in parallel right after, and a first touch in resize() would fault every page in on
  // one thread. Constructors with arguments (a fill value) are honoured.
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  // A cached mapping may be larger than asked: its size is found again by address.
  void deallocate(T* p, std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < PageCache::kLarge) std::free(p);
    else PageCache::release(p, bytes);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const { return false; }
};

}  // namespace metroloc::mapping
