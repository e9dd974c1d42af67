#include "mapping/huge_page_array.h"

#include <algorithm>
#include <deque>
#include <mutex>
#include <unordered_map>

namespace metroloc::mapping {

namespace {

struct Mapping {
  void* p;
  std::size_t bytes;
};

struct CacheState {
  std::mutex mutex;
  std::unordered_map<void*, std::size_t> live;  // every mapping handed out: its true size
  std::deque<Mapping> cached;                   // released, oldest first
  std::size_t cached_bytes = 0;
  std::size_t limit = PageCache::kDefaultLimitBytes;
};

CacheState& state() {
  static CacheState* s = new CacheState;  // never destroyed: arrays may be freed at exit
  return *s;
}

// Evicts the oldest cached mappings until `room` more bytes fit under the limit (lock held).
void makeRoom(CacheState& s, std::size_t room) {
  while (!s.cached.empty() && s.cached_bytes + room > s.limit) {
    ::munmap(s.cached.front().p, s.cached.front().bytes);
    s.cached_bytes -= s.cached.front().bytes;
    s.cached.pop_front();
  }
}

}  // namespace

void* PageCache::acquire(std::size_t& bytes) {
  CacheState& s = state();
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    auto best = s.cached.end();
    for (auto it = s.cached.begin(); it != s.cached.end(); ++it)
      if (it->bytes >= bytes && it->bytes <= 2 * bytes && (best == s.cached.end() || it->bytes < best->bytes)) best = it;
    if (best != s.cached.end()) {
      const Mapping m = *best;
      s.cached.erase(best);
      s.cached_bytes -= m.bytes;
      s.live.emplace(m.p, m.bytes);
      bytes = m.bytes;
      return m.p;
    }
  }
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  if (bytes >= kLarge) ::madvise(p, bytes, MADV_HUGEPAGE);  // a hint: fine if refused
  std::lock_guard<std::mutex> lock(s.mutex);
  s.live.emplace(p, bytes);
  return p;
}

void PageCache::release(void* p, std::size_t bytes) {
  CacheState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (auto it = s.live.find(p); it != s.live.end()) {
    bytes = it->second;
    s.live.erase(it);
  }
  if (bytes > s.limit) {
    ::munmap(p, bytes);
    return;
  }
  makeRoom(s, bytes);
  s.cached.push_back({p, bytes});
  s.cached_bytes += bytes;
}

void PageCache::setLimit(std::size_t bytes) {
  CacheState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.limit = bytes;
  makeRoom(s, 0);
}

std::size_t PageCache::limit() {
  CacheState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.limit;
}

std::size_t PageCache::cachedBytes() {
  CacheState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.cached_bytes;
}

}  // namespace metroloc::mapping
