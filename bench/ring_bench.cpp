// One ring hop between two threads: a core::SpscRing<std::uint32_t>
// ping-pong. The benchmark thread pushes i into `ping` and blocks on `pong`;
// an echo thread blocks on `ping` and pushes what it got into `pong`. One
// iteration is a round trip, so the one-way hop (push -> the blocked consumer
// wakes with the item) is half of it; reported as `one_way_us`. Both
// consumers block on the ring's semaphore as the pipeline's stages do (no
// spinning: the machines have 2 cores). The benchmark checks its own output:
// every item must arrive, in order, on both sides; it also reports heap
// allocations per iteration (the hot path must not allocate) and what a hop
// costs in CPU: `cpu_us_per_hop` is both threads' CPU time (their
// CLOCK_THREAD_CPUTIME_ID) over the run divided by the hops, so it holds the
// producer's push and wake-up call and the consumer's futex sleep and
// return: the cycles a stage boundary takes from other work (the decoder)
// per frame, beside the latency it adds (`one_way_us`).

#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include <time.h>

#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/core/spsc_ring.hpp"

namespace {

using tgboa::core::FullPolicy;
using Ring = tgboa::core::SpscRing<std::uint32_t>;

constexpr std::uint32_t kStop = 0xFFFFFFFFu;
constexpr auto kPopTimeout = std::chrono::milliseconds(50);

double thread_cpu_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void BM_RingHopPingPong(benchmark::State& state) {
  const auto capacity = static_cast<std::size_t>(state.range(0));
  Ring ping(capacity, FullPolicy::kBlock);
  Ring pong(capacity, FullPolicy::kBlock);
  std::atomic<bool> out_of_order{false};
  const auto forever = [] { return true; };

  // Echo thread: the consumer of ping, the producer of pong.
  std::atomic<double> echo_cpu_s{0.0};  // the echo thread's CPU while it echoed
  std::thread echo([&] {
    std::uint32_t expected = 0;
    double cpu0 = -1.0;
    for (;;) {
      std::uint32_t v = 0;
      if (!ping.pop(v, kPopTimeout)) continue;
      if (cpu0 < 0.0) cpu0 = thread_cpu_s();  // from the first item: not the thread's start-up
      if (v == kStop) {
        echo_cpu_s.store(thread_cpu_s() - cpu0);
        return;
      }
      if (v != expected) out_of_order.store(true, std::memory_order_relaxed);
      ++expected;
      pong.push(v, forever);
    }
  });

  std::uint32_t i = 0;
  bool lost = false;
  const tgboa::bench::AllocCounter allocs;
  const auto t0 = std::chrono::steady_clock::now();
  const double main_cpu0 = thread_cpu_s();
  for (auto _ : state) {
    ping.push(i, forever);
    std::uint32_t back = 0;
    // A reply that takes longer than a second is lost, not slow.
    bool got = false;
    for (int tries = 0; tries < 20 && !got; ++tries) got = pong.pop(back, kPopTimeout);
    if (!got || back != i) {
      lost = true;
      break;
    }
    ++i;
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double main_cpu_s = thread_cpu_s() - main_cpu0;
  const double allocs_per_iter = allocs.per_iteration(i);
  ping.push_wait(kStop, forever);
  echo.join();

  if (lost) {
    state.SkipWithError("an item was lost or came back out of order");
    return;
  }
  if (out_of_order.load()) {
    state.SkipWithError("the echo thread saw items out of order");
    return;
  }
  if (ping.dropped() != 0 || pong.dropped() != 0) {
    state.SkipWithError("a ring dropped an item");
    return;
  }
  state.counters["one_way_us"] = i > 0 ? elapsed_s * 1e6 / (2.0 * static_cast<double>(i)) : 0.0;
  state.counters["cpu_us_per_hop"] =
      i > 0 ? (main_cpu_s + echo_cpu_s.load()) * 1e6 / (2.0 * static_cast<double>(i)) : 0.0;
  state.counters["allocs_per_iter"] = allocs_per_iter;
  state.SetItemsProcessed(static_cast<std::int64_t>(i) * 2);  // two hops per iteration
  if (allocs_per_iter != 0.0) state.SkipWithError("a ring hop allocated");
}
// Capacity 9 is the pipeline's (pool of 8 slots + the end marker).
BENCHMARK(BM_RingHopPingPong)->Arg(9)->Arg(1024)->UseRealTime()->Unit(benchmark::kMicrosecond)->MinTime(1.0);

// A hop whose consumer finds the item already queued (a stage behind its
// producer, as in fast replay): pop() takes it on the semaphore's fast path
// without sleeping, and push() finds no sleeper to wake, so neither side
// makes a system call. One thread does both sides, so the time per
// iteration is the whole CPU cost of such a hop, beside BM_RingHopPingPong's
// cpu_us_per_hop for one that sleeps and is woken.
void BM_RingQueuedHop(benchmark::State& state) {
  Ring ring(9, FullPolicy::kBlock);
  const auto forever = [] { return true; };
  std::uint32_t i = 0;
  bool bad = false;
  const tgboa::bench::AllocCounter allocs;
  for (auto _ : state) {
    ring.push(i, forever);
    std::uint32_t v = 0;
    if (!ring.pop(v, kPopTimeout) || v != i) bad = true;
    ++i;
  }
  if (bad) {
    state.SkipWithError("a queued item was not popped back");
    return;
  }
  state.counters["allocs_per_iter"] = allocs.per_iteration(i);
  state.SetItemsProcessed(static_cast<std::int64_t>(i));
}
BENCHMARK(BM_RingQueuedHop)->Unit(benchmark::kNanosecond);

// Throughput of one direction: the producer pushes a run of items, the
// consumer blocks when the ring is empty. Checks order and completeness.
void BM_RingStream(benchmark::State& state) {
  Ring ring(static_cast<std::size_t>(state.range(0)), FullPolicy::kBlock);
  constexpr std::uint32_t kBatch = 10000;
  const auto forever = [] { return true; };
  std::atomic<bool> bad{false};
  std::uint64_t items = 0;
  const tgboa::bench::AllocCounter allocs;
  for (auto _ : state) {
    std::thread consumer([&] {
      for (std::uint32_t expected = 0; expected < kBatch;) {
        std::uint32_t v = 0;
        if (!ring.pop(v, kPopTimeout)) continue;
        if (v != expected) bad.store(true, std::memory_order_relaxed);
        ++expected;
      }
    });
    for (std::uint32_t k = 0; k < kBatch; ++k) ring.push(k, forever);
    consumer.join();
    items += kBatch;
  }
  if (bad.load()) {
    state.SkipWithError("items arrived out of order");
    return;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(items));
  // std::thread's start allocates once per batch; per item that is ~0.
  state.counters["allocs_per_item"] = static_cast<double>(allocs.count()) / static_cast<double>(items);
}
BENCHMARK(BM_RingStream)->Arg(9)->Arg(1024)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
