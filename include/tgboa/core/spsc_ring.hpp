#pragma once
// A bounded single-producer/single-consumer ring between two stage threads:
// moodycamel's BlockingReaderWriterCircularBuffer (lock-free, with a
// semaphore so the consumer blocks instead of spinning), plus the declared
// policy for a full ring and the counters that make every drop visible.
//
// Threading: push() only from the producer thread, pop() only from the
// consumer thread; the counters may be read from any thread.

#include <readerwriterqueue/readerwritercircularbuffer.h>

#include <atomic>
#include <chrono>
#include <cstdint>

namespace tgboa::core {

enum class FullPolicy {
  kDropNewest,  // live: the new item is refused and counted; the producer never waits
  kBlock,       // lock-step replay: the producer waits (backpressure), nothing is lost
};

template <class T>
class SpscRing {
 public:
  SpscRing(std::size_t capacity, FullPolicy policy) : buffer_(capacity), policy_(policy) {}

  // Producer thread. Returns false if the item was dropped (kDropNewest and
  // full). With kBlock, waits in slices of timeout so a stop flag can be
  // honoured by the caller; returns false only when `keep_waiting` says stop.
  template <class KeepWaiting>
  bool push(const T& item, KeepWaiting&& keep_waiting) noexcept {
    if (buffer_.try_enqueue(item)) {
      pushed_.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    if (policy_ == FullPolicy::kDropNewest) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    blocked_.fetch_add(1, std::memory_order_relaxed);
    while (keep_waiting()) {
      if (buffer_.wait_enqueue_timed(item, std::chrono::milliseconds(20))) {
        pushed_.fetch_add(1, std::memory_order_relaxed);
        return true;
      }
    }
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  // Producer thread. Waits for room whatever the policy (for the one
  // end-of-stream marker, which must never be dropped); false only when
  // keep_waiting says stop.
  template <class KeepWaiting>
  bool push_wait(const T& item, KeepWaiting&& keep_waiting) noexcept {
    // Not counted in pushed(): that counts items, not the marker.
    do {
      if (buffer_.wait_enqueue_timed(item, std::chrono::milliseconds(20))) return true;
    } while (keep_waiting());
    return false;
  }

  // Consumer thread. Waits up to timeout for an item.
  template <class Rep, class Period>
  bool pop(T& out, std::chrono::duration<Rep, Period> timeout) noexcept {
    return buffer_.wait_dequeue_timed(out, timeout);
  }
  // Consumer thread. Non-blocking.
  bool try_pop(T& out) noexcept { return buffer_.try_dequeue(out); }

  [[nodiscard]] FullPolicy policy() const noexcept { return policy_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return buffer_.max_capacity(); }
  [[nodiscard]] std::uint64_t pushed() const noexcept { return pushed_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  // How often the producer found the ring full and had to wait (kBlock).
  [[nodiscard]] std::uint64_t blocked() const noexcept { return blocked_.load(std::memory_order_relaxed); }

 private:
  moodycamel::BlockingReaderWriterCircularBuffer<T> buffer_;
  FullPolicy policy_;
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> blocked_{0};
};

}  // namespace tgboa::core
