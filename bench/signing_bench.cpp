// The cost of MAVLink 2 signing on one SET_POSITION_TARGET_LOCAL_NED frame
// (the 30 Hz setpoint stream, 53-byte payload): encoding it unsigned vs
// signed (Encoder + Signer: one SHA-256 over key + 63 bytes + 7), and
// parsing it unsigned vs parsed and verified (Parser + SigningVerifier: the
// same SHA-256, a constant-time compare, the stream lookup). Each benchmark
// checks its own output (the frame parses, the signature is accepted) and
// reports allocations per iteration, which must be 0.

#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <optional>

#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/messages.hpp"
#include "tgboa/mavlink/signing.hpp"

namespace {

using namespace tgboa::mavlink;

SetPositionTargetLocalNed setpoint() {
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 123456;
  sp.vx = 1.5F;
  sp.vy = -0.25F;
  sp.vz = 0.1F;
  sp.yaw = 0.785F;
  sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
  sp.target_system = 1;
  sp.target_component = 1;
  return sp;
}

SecretKey bench_key() {
  SecretKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0xA5 ^ i);
  return k;
}

void report_allocs(benchmark::State& state, const tgboa::bench::AllocCounter& allocs) {
  const double per_iter = allocs.per_iteration(static_cast<std::uint64_t>(state.iterations()));
  state.counters["allocs_per_iter"] = per_iter;
  if (per_iter != 0.0) state.SkipWithError("allocated");
}

void BM_EncodeSetpointUnsigned(benchmark::State& state) {
  Encoder e(1, 191);
  const SetPositionTargetLocalNed sp = setpoint();
  std::array<std::uint8_t, kMaxFrameLength> out{};
  std::size_t n = 0;
  const tgboa::bench::AllocCounter allocs;
  for (auto _ : state) {
    n = e.encode(sp, out);
    benchmark::DoNotOptimize(out.data());
  }
  report_allocs(state, allocs);
  state.counters["frame_bytes"] = static_cast<double>(n);
  if (out[2] != 0) state.SkipWithError("signed");
}

void BM_EncodeSetpointSigned(benchmark::State& state) {
  Signer signer(bench_key(), 0);
  Encoder e(1, 191);
  e.set_signer(&signer);
  const SetPositionTargetLocalNed sp = setpoint();
  std::array<std::uint8_t, kMaxFrameLength> out{};
  std::size_t n = 0;
  const tgboa::bench::AllocCounter allocs;
  for (auto _ : state) {
    n = e.encode(sp, out);
    benchmark::DoNotOptimize(out.data());
  }
  report_allocs(state, allocs);
  state.counters["frame_bytes"] = static_cast<double>(n);
  // The last frame must verify.
  Signer local(bench_key(), 1);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  int got = 0;
  p.feed(out.data(), n, [&](const Frame&) { ++got; });
  if (got != 1) state.SkipWithError("the signed frame did not verify");
}

void BM_ParseSetpointUnsigned(benchmark::State& state) {
  Encoder e(1, 191);
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const std::size_t n = e.encode(setpoint(), out);
  Parser p;
  std::uint64_t got = 0;
  const tgboa::bench::AllocCounter allocs;
  for (auto _ : state) {
    p.feed(out.data(), n, [&](const Frame& f) { got += f.payload_length; });
  }
  report_allocs(state, allocs);
  if (p.stats().frames != static_cast<std::uint64_t>(state.iterations())) state.SkipWithError("a frame was lost");
  benchmark::DoNotOptimize(got);
}

// Every iteration verifies a fresh frame (a replay would stop at the
// timestamp check): a ring of frames is signed up front, and the receiver's
// stream table starts afresh each time round the ring (an emplace, no heap:
// about one memset of the table per 4096 frames, inside the timing).
void BM_ParseSetpointVerified(benchmark::State& state) {
  constexpr std::size_t kRing = 4096;
  Signer signer(bench_key(), 0);
  Encoder e(1, 191);
  e.set_signer(&signer);
  static std::array<std::array<std::uint8_t, kMaxFrameLength>, kRing> frames{};
  std::size_t n = 0;
  for (auto& f : frames) n = e.encode(setpoint(), f);
  Signer local(bench_key(), 1);
  std::optional<SigningVerifier> verifier;
  verifier.emplace(local, false);
  Parser p;
  p.set_verifier(&*verifier);
  std::uint64_t delivered = 0;
  std::size_t i = 0;
  const tgboa::bench::AllocCounter allocs;
  for (auto _ : state) {
    if (i == kRing) {
      verifier.emplace(local, false);
      i = 0;
    }
    p.feed(frames[i].data(), n, [&](const Frame&) { ++delivered; });
    ++i;
  }
  report_allocs(state, allocs);
  if (delivered != static_cast<std::uint64_t>(state.iterations())) state.SkipWithError("a signed frame was refused");
}

BENCHMARK(BM_EncodeSetpointUnsigned)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_EncodeSetpointSigned)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ParseSetpointUnsigned)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ParseSetpointVerified)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
