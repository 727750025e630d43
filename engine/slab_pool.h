#pragma once
// Fixed-size blocks for objects a big run makes by the million (map tiles),
// carved from 2 MiB chunks that ask for transparent huge pages before they
// are first touched. malloc's heap gets 4 KiB pages, so each new page costs
// a fault and the blocks of a 10,000-robot run spread over more TLB entries
// than the processor has. This is big_vector's idea for small objects.
//
// Each thread keeps a free list of its own (no lock, no atomic); a thread
// with too many free blocks hands a batch to a shared pool under a mutex,
// and an empty thread takes one back (or carves a new batch). A block freed
// on another thread than the one that made it just joins that thread's
// list. A thread that exits hands its list back; a block it frees after its
// list is gone (a thread_local destroyed later) goes straight to the shared
// pool. Chunks are never returned: the pool keeps the peak, as malloc does
// in practice. Under AddressSanitizer the pool steps aside so that use
// after free is still caught.

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <new>

#include "engine/big_vector.h"

#if defined(__SANITIZE_ADDRESS__)
#define SWARMEX_SLAB_POOL_OFF 1
#endif

namespace swarmex {

template <std::size_t SlotBytes>
class SlabPool {
  struct Node;

 public:
  [[nodiscard]] static void* allocate() {
#ifdef SWARMEX_SLAB_POOL_OFF
    return ::operator new(SlotBytes);
#else
    if (t_gone_) return shared().take_one();
    Cache& c = cache();
    if (c.list.head == nullptr) c.list = shared().take();
    Node* n = c.list.head;
    c.list.head = n->next;
    --c.list.count;
    return n;
#endif
  }

  static void deallocate(void* p) noexcept {
#ifdef SWARMEX_SLAB_POOL_OFF
    ::operator delete(p);
#else
    Node* n = static_cast<Node*>(p);
    if (t_gone_) {
      List one;
      one.push(n);
      shared().give(one);
      return;
    }
    Cache& c = cache();
    c.list.push(n);
    if (c.list.count >= 2 * kBatch) shared().give(c.list.split(kBatch));
#endif
  }

  /// Bytes of chunks mapped so far (all threads).
  [[nodiscard]] static std::size_t mapped_bytes() {
    Shared& s = shared();
    std::lock_guard lock(s.mutex);
    return s.chunks * kChunk;
  }
  /// Free blocks held by the shared pool (not in any thread's list).
  [[nodiscard]] static std::size_t pooled_blocks() {
    Shared& s = shared();
    std::lock_guard lock(s.mutex);
    std::size_t n = 0;
    for (const Node* b = s.batches; b != nullptr; b = b->next_batch) n += b->count;
    return n;
  }

 private:
  static constexpr std::size_t kChunk = std::size_t{2} << 20;
  static constexpr std::size_t kBatch = 256;

  // a free block; the first block of a batch in the shared pool also links
  // the next batch and says how many blocks its own batch holds
  struct Node {
    Node* next;
    Node* next_batch;
    std::size_t count;
  };
  static_assert(SlotBytes >= sizeof(Node) && SlotBytes % alignof(std::max_align_t) == 0);

  struct List {
    Node* head = nullptr;
    std::size_t count = 0;
    void push(Node* n) {
      n->next = head;
      head = n;
      ++count;
    }
    // the first k nodes, as a list of their own (count >= k)
    List split(std::size_t k) {
      List front{head, k};
      Node* last = head;
      for (std::size_t i = 1; i < k; ++i) last = last->next;
      head = last->next;
      last->next = nullptr;
      count -= k;
      return front;
    }
  };

  struct Shared {
    std::mutex mutex;
    Node* batches = nullptr;  // a stack of batches, linked through their heads
    char* next = nullptr;     // the current chunk's first uncarved byte
    char* end = nullptr;
    std::size_t chunks = 0;

    List take() {
      std::lock_guard lock(mutex);
      if (batches != nullptr) {
        List l{batches, batches->count};
        batches = batches->next_batch;
        return l;
      }
      List l;
      for (std::size_t i = 0; i < kBatch; ++i) l.push(carve());
      return l;
    }
    Node* take_one() {
      List l = take();
      Node* n = l.head;
      l.head = n->next;
      --l.count;
      give(l);
      return n;
    }
    // never throws: the batch links through its own first block
    void give(List l) noexcept {
      if (l.head == nullptr) return;
      std::lock_guard lock(mutex);
      l.head->count = l.count;
      l.head->next_batch = batches;
      batches = l.head;
    }
    Node* carve() {
      if (static_cast<std::size_t>(end - next) < SlotBytes) map_chunk();
      Node* n = reinterpret_cast<Node*>(next);
      next += SlotBytes;
      return n;
    }
    void map_chunk() {
      // map twice the size and keep the aligned half, so the kernel can
      // back it with whole huge pages
      void* p = map_zeroed(2 * kChunk);
      const auto raw = reinterpret_cast<std::uintptr_t>(p);
      const std::uintptr_t aligned = (raw + kChunk - 1) & ~(kChunk - 1);
      if (aligned > raw) munmap(p, aligned - raw);
      if (raw + 2 * kChunk > aligned + kChunk) {
        munmap(reinterpret_cast<void*>(aligned + kChunk), raw + 2 * kChunk - (aligned + kChunk));
      }
      next = reinterpret_cast<char*>(aligned);
      end = next + kChunk;
      ++chunks;
    }
  };
  // never destroyed: threads may free blocks while the process exits
  static Shared& shared() {
    static Shared* s = new Shared;
    return *s;
  }

  struct Cache {
    List list;
    ~Cache() {
      shared().give(list);
      list = {};
      t_gone_ = true;
    }
  };
  static Cache& cache() {
    thread_local Cache c;
    return c;
  }
  // set once this thread's cache is destroyed (plain data: never destroyed)
  static inline thread_local bool t_gone_ = false;
};

}  // namespace swarmex
