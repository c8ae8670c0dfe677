// Highway kernels of simd_rows.hpp. This file is compiled once per target:
// foreach_target.h re-includes it (HWY_TARGET_INCLUDE, found through
// tgboa_vision's private include path) with HWY_NAMESPACE set to each target's
// namespace, and HWY_EXPORT/HWY_DYNAMIC_DISPATCH pick the best one the CPU
// supports. Everything outside HWY_NAMESPACE is compiled once (HWY_ONCE).

#include <algorithm>
#include <array>
#include <bit>
#include <cstdlib>
#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd_rows.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "simd_rows.hpp"
#include "tgboa/vision/simd_targets.hpp"

HWY_BEFORE_NAMESPACE();
namespace tgboa::vision::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Pixels per block of row_bits(): its bit buffer lives on the stack, and a
// multiple of every vector length (up to SVE's 2048 bits) so that only the
// row's last block has a scalar tail.
constexpr std::size_t kBlockPx = 1024;
constexpr std::size_t kBlockWords = kBlockPx / 64;
// StoreMaskBits may write up to 8 bytes whatever the lane count.
constexpr std::size_t kBitsSlackBytes = 8;

// Bit i of bits = src[i] > t, for i < n (n <= kBlockPx); the bits above n up
// to the next multiple of 64 are zero.
HWY_INLINE void row_bits(const std::uint8_t* HWY_RESTRICT src, std::size_t n, std::uint8_t t,
                         std::uint8_t* HWY_RESTRICT bits) noexcept {
  const hn::ScalableTag<std::uint8_t> d;
  const std::size_t lanes = hn::Lanes(d);
  std::size_t x = 0;
  // Bytes of bits are only whole when a vector has a multiple of 8 lanes
  // (all SIMD targets; HWY_SCALAR has one lane and takes the scalar loop).
  if (lanes % 8 == 0) {
    const auto vt = hn::Set(d, t);
    for (; x + lanes <= n; x += lanes) hn::StoreMaskBits(d, hn::Gt(hn::LoadU(d, src + x), vt), bits + x / 8);
  }
  const std::size_t words = (n + 63) / 64;
  std::memset(bits + x / 8, 0, words * 8 - x / 8);
  for (; x < n; ++x) bits[x / 8] = static_cast<std::uint8_t>(bits[x / 8] | ((src[x] > t ? 1u : 0u) << (x % 8)));
}

// Bit i of bits = src[i] outside [lo, hi] (src[i] < lo or src[i] > hi), as row_bits.
HWY_INLINE void row_bits_outside(const std::uint8_t* HWY_RESTRICT src, std::size_t n, std::uint8_t lo,
                                 std::uint8_t hi, std::uint8_t* HWY_RESTRICT bits) noexcept {
  const hn::ScalableTag<std::uint8_t> d;
  const std::size_t lanes = hn::Lanes(d);
  std::size_t x = 0;
  if (lanes % 8 == 0) {
    const auto vlo = hn::Set(d, lo);
    const auto vhi = hn::Set(d, hi);
    for (; x + lanes <= n; x += lanes) {
      const auto v = hn::LoadU(d, src + x);
      hn::StoreMaskBits(d, hn::Or(hn::Lt(v, vlo), hn::Gt(v, vhi)), bits + x / 8);
    }
  }
  const std::size_t words = (n + 63) / 64;
  std::memset(bits + x / 8, 0, words * 8 - x / 8);
  for (; x < n; ++x) {
    bits[x / 8] = static_cast<std::uint8_t>(bits[x / 8] | ((src[x] < lo || src[x] > hi ? 1u : 0u) << (x % 8)));
  }
}

// Runs of one row: object bits become run boundaries where they change
// (t = w ^ (w << 1 | carry)), walked with countr_zero, so a word of 64
// background or 64 object pixels costs one test.
// Bits(src, n, bits) writes one block's object bits (row_bits or row_bits_outside).
template <class Bits>
HWY_INLINE std::int32_t row_runs(const std::uint8_t* HWY_RESTRICT row, std::size_t width, const Bits& row_block_bits,
                                 std::uint64_t flip, std::int32_t y, Run* HWY_RESTRICT out,
                                 std::int32_t count) noexcept {
  alignas(64) std::array<std::uint8_t, kBlockWords * 8 + kBitsSlackBytes> bytes;
  std::uint64_t carry = 0;  // the previous pixel's object bit
  std::int32_t begin = 0;
  for (std::size_t base = 0; base < width; base += kBlockPx) {
    const std::size_t n = std::min(kBlockPx, width - base);
    row_block_bits(row + base, n, bytes.data());
    const std::size_t words = (n + 63) / 64;
    for (std::size_t i = 0; i < words; ++i) {
      std::uint64_t w;
      std::memcpy(&w, bytes.data() + 8 * i, 8);
      w ^= flip;
      const std::size_t left = n - 64 * i;
      if (left < 64) w &= (std::uint64_t{1} << left) - 1;  // padding is never object
      std::uint64_t edges = w ^ ((w << 1) | carry);
      carry = w >> 63;
      const auto x0 = static_cast<std::int32_t>(base + 64 * i);
      while (edges != 0) {
        const std::int32_t x = x0 + std::countr_zero(edges);
        edges &= edges - 1;
        // An edge onto an object pixel starts a run, onto background ends it.
        if (((w >> (x - x0)) & 1) != 0) {
          begin = x;
        } else {
          out[count++] = Run{y, begin, x, 0};
        }
      }
    }
  }
  if (carry != 0) out[count++] = Run{y, begin, static_cast<std::int32_t>(width), 0};
  return count;
}

int ExtractRuns(const core::GrayView& image, std::uint8_t t, bool dark, int y_begin, RunSink& sink) {
  const auto width = static_cast<std::size_t>(image.width_px);
  const std::size_t row_max = (width + 1) / 2;
  const std::uint64_t flip = dark ? ~std::uint64_t{0} : 0;
  int y = y_begin;
  for (; y < image.height_px; ++y) {
    if (static_cast<std::size_t>(sink.count) + row_max > sink.capacity) break;
    sink.row_offsets[y] = sink.count;
    const auto bits = [t](const std::uint8_t* src, std::size_t n, std::uint8_t* out) { row_bits(src, n, t, out); };
    sink.count = row_runs(image.row(y), width, bits, flip, y, sink.runs, sink.count);
  }
  return y;
}

int ExtractRunsOutside(const core::GrayView& image, const std::uint8_t* lo, const std::uint8_t* hi, int y_begin,
                       RunSink& sink) {
  const auto width = static_cast<std::size_t>(image.width_px);
  const std::size_t row_max = (width + 1) / 2;
  int y = y_begin;
  for (; y < image.height_px; ++y) {
    if (static_cast<std::size_t>(sink.count) + row_max > sink.capacity) break;
    sink.row_offsets[y] = sink.count;
    const std::uint8_t l = lo[y];
    const std::uint8_t h = hi[y];
    const auto bits = [l, h](const std::uint8_t* src, std::size_t n, std::uint8_t* out) {
      row_bits_outside(src, n, l, h, out);
    };
    sink.count = row_runs(image.row(y), width, bits, 0, y, sink.runs, sink.count);
  }
  return y;
}

void ThresholdRows(const core::GrayView& gray, std::uint8_t t, bool dark, std::uint8_t* dst,
                   std::size_t dst_stride) {
  const hn::ScalableTag<std::uint8_t> d;
  const std::size_t lanes = hn::Lanes(d);
  const auto vt = hn::Set(d, t);
  const std::uint8_t flip = dark ? 0xFF : 0x00;
  const auto vflip = hn::Set(d, flip);
  const auto width = static_cast<std::size_t>(gray.width_px);
  for (int y = 0; y < gray.height_px; ++y) {
    const std::uint8_t* HWY_RESTRICT src = gray.row(y);
    std::uint8_t* HWY_RESTRICT out = dst + static_cast<std::size_t>(y) * dst_stride;
    std::size_t x = 0;
    for (; x + lanes <= width; x += lanes) {
      hn::StoreU(hn::Xor(hn::VecFromMask(d, hn::Gt(hn::LoadU(d, src + x), vt)), vflip), d, out + x);
    }
    for (; x < width; ++x) out[x] = static_cast<std::uint8_t>((src[x] > t ? 0xFF : 0x00) ^ flip);
  }
}

// 3x3 box mean with replicated edges: each block's vertical sums are made
// once (u16: at most 3 x 255 per column, 9 x 255 + 4 for the row of three),
// then each output is three of them. (s + 4) / 9 is round-to-nearest (s / 9
// never ends in .5) and equals ((s + 4) * 7282) >> 16 for s + 4 <= 2299:
// 7282 / 65536 exceeds 1/9 by 1 / 589824, under 0.004 at the largest sum.
void Box3Impl(const core::GrayView& src, std::uint8_t* dst, std::size_t dst_stride) {
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  const hn::RebindToSigned<decltype(d16)> di16;
  const std::size_t lanes = hn::Lanes(d16);
  const auto width = static_cast<std::size_t>(src.width_px);
  const auto four = hn::Set(d16, 4);
  const auto ninth = hn::Set(d16, 7282);
  // vsum[i] is the column sum at x = base - 1 + i.
  alignas(64) std::array<std::uint16_t, kBlockPx + 2> vsum;
  for (int y = 0; y < src.height_px; ++y) {
    const std::uint8_t* HWY_RESTRICT r0 = src.row(y > 0 ? y - 1 : 0);
    const std::uint8_t* HWY_RESTRICT r1 = src.row(y);
    const std::uint8_t* HWY_RESTRICT r2 = src.row(y + 1 < src.height_px ? y + 1 : y);
    std::uint8_t* HWY_RESTRICT out = dst + static_cast<std::size_t>(y) * dst_stride;
    for (std::size_t base = 0; base < width; base += kBlockPx) {
      const std::size_t n = std::min(kBlockPx, width - base);
      // Columns base - 1 .. base + n that exist; the missing edge column is the nearest one.
      const std::size_t first = base > 0 ? base - 1 : 0;
      const std::size_t last = std::min(base + n, width - 1);
      std::uint16_t* HWY_RESTRICT v = vsum.data() + (first + 1 - base);
      const std::size_t count = last - first + 1;
      std::size_t i = 0;
      for (; i + lanes <= count; i += lanes) {
        const auto a = hn::PromoteTo(d16, hn::LoadU(d8, r0 + first + i));
        const auto b = hn::PromoteTo(d16, hn::LoadU(d8, r1 + first + i));
        const auto c = hn::PromoteTo(d16, hn::LoadU(d8, r2 + first + i));
        hn::StoreU(hn::Add(hn::Add(a, b), c), d16, v + i);
      }
      for (; i < count; ++i) {
        v[i] = static_cast<std::uint16_t>(r0[first + i] + r1[first + i] + r2[first + i]);
      }
      if (base == 0) vsum[0] = vsum[1];
      if (base + n == width) vsum[n + 1] = vsum[n];
      std::size_t x = 0;
      for (; x + lanes <= n; x += lanes) {
        const auto s = hn::Add(hn::Add(hn::LoadU(d16, vsum.data() + x), hn::LoadU(d16, vsum.data() + x + 1)),
                               hn::LoadU(d16, vsum.data() + x + 2));
        // Highway 1.0 demotes to u8 from i16 only; the means are at most 255.
        const auto mean = hn::BitCast(di16, hn::MulHigh(hn::Add(s, four), ninth));
        hn::StoreU(hn::DemoteTo(d8, mean), d8, out + base + x);
      }
      for (; x < n; ++x) {
        const unsigned s = vsum[x] + vsum[x + 1] + vsum[x + 2];
        out[base + x] = static_cast<std::uint8_t>((s + 4) / 9);
      }
    }
  }
}

void HistogramImpl(const core::GrayView& gray, Histogram& out) {
  // Eight interleaved sub-histograms fed from 64-bit loads: a flat, noisy
  // background hits few bins, and with one table the increments of equal
  // pixels serialise on store-to-load forwarding. Eight tables (8 KiB, in
  // L1) keep consecutive pixels independent.
  alignas(64) std::array<std::array<std::uint32_t, 256>, 8> sub{};
  for (int y = 0; y < gray.height_px; ++y) {
    const std::uint8_t* p = gray.row(y);
    int x = 0;
    for (; x + 8 <= gray.width_px; x += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + x, 8);
      ++sub[0][w & 0xFF];
      ++sub[1][(w >> 8) & 0xFF];
      ++sub[2][(w >> 16) & 0xFF];
      ++sub[3][(w >> 24) & 0xFF];
      ++sub[4][(w >> 32) & 0xFF];
      ++sub[5][(w >> 40) & 0xFF];
      ++sub[6][(w >> 48) & 0xFF];
      ++sub[7][w >> 56];
    }
    for (; x < gray.width_px; ++x) ++sub[0][p[x]];
  }
  const hn::ScalableTag<std::uint32_t> d32;
  const std::size_t lanes = hn::Lanes(d32);
  for (std::size_t k = 0; k < 256; k += lanes) {
    auto sum = hn::LoadU(d32, sub[0].data() + k);
    for (std::size_t s = 1; s < sub.size(); ++s) sum = hn::Add(sum, hn::LoadU(d32, sub[s].data() + k));
    hn::StoreU(sum, d32, out.data() + k);
  }
}

// A pixel as CountAbove() compares it: itself, or with kDeviation its
// distance from m.
template <bool kDeviation, class D, class V>
HWY_INLINE V Compared(D /*d*/, V v, V vm) {
  if constexpr (kDeviation) return hn::Or(hn::SaturatedSub(v, vm), hn::SaturatedSub(vm, v));
  return v;
}

template <bool kDeviation>
HWY_INLINE std::size_t ScalarAbove(const std::uint8_t* p, std::size_t x, std::size_t n, std::uint8_t t,
                                   std::uint8_t m) {
  std::size_t count = 0;
  for (; x < n; ++x) {
    const int v = kDeviation ? std::abs(static_cast<int>(p[x]) - static_cast<int>(m)) : p[x];
    count += v > t ? 1U : 0U;
  }
  return count;
}

// How many of p[0..n) are above t; with kDeviation, how many are more than t
// from m (|p - m| > t).
template <bool kDeviation>
HWY_INLINE std::size_t CountAbove(const std::uint8_t* HWY_RESTRICT p, std::size_t n, std::uint8_t t,
                                  std::uint8_t m) {
  const hn::ScalableTag<std::uint8_t> d;
  const hn::Repartition<std::uint64_t, decltype(d)> d64;
  const std::size_t lanes = hn::Lanes(d);
  const auto vt = hn::Set(d, t);
  const auto vm = hn::Set(d, m);
  std::size_t x = 0;
  std::size_t count = 0;
  while (x + lanes <= n) {
    // Each lane counts in a byte: at most 255 vectors between two sums.
    const std::size_t end = x + std::min((n - x) / lanes, std::size_t{255}) * lanes;
    auto counts = hn::Zero(d);
    for (; x < end; x += lanes) {
      const auto v = Compared<kDeviation>(d, hn::LoadU(d, p + x), vm);
      counts = hn::Sub(counts, hn::VecFromMask(d, hn::Gt(v, vt)));  // a true lane is 0xFF: minus one
    }
    count += static_cast<std::size_t>(hn::GetLane(hn::SumOfLanes(d64, hn::SumsOf8(counts))));
  }
  return count + ScalarAbove<kDeviation>(p, x, n, t, m);
}

// CountAbove() of four rows n pixels long in one pass, each against its own
// t (and m): four independent chains, where one row's passes would wait on
// each other's sums and on the search's branch in turn. (Four named vectors,
// not an array: SVE's vectors have no size to make one of.)
template <bool kDeviation>
HWY_INLINE void CountAbove4(const std::uint8_t* const* HWY_RESTRICT p, std::size_t n, const std::uint8_t* t,
                            const std::uint8_t* m, std::size_t* above) {
  const hn::ScalableTag<std::uint8_t> d;
  const hn::Repartition<std::uint64_t, decltype(d)> d64;
  const std::size_t lanes = hn::Lanes(d);
  const auto t0 = hn::Set(d, t[0]);
  const auto t1 = hn::Set(d, t[1]);
  const auto t2 = hn::Set(d, t[2]);
  const auto t3 = hn::Set(d, t[3]);
  const auto m0 = hn::Set(d, m[0]);
  const auto m1 = hn::Set(d, m[1]);
  const auto m2 = hn::Set(d, m[2]);
  const auto m3 = hn::Set(d, m[3]);
  const auto sum = [&](auto counts) {
    return static_cast<std::size_t>(hn::GetLane(hn::SumOfLanes(d64, hn::SumsOf8(counts))));
  };
  std::size_t x = 0;
  for (int r = 0; r < 4; ++r) above[r] = 0;
  while (x + lanes <= n) {
    const std::size_t end = x + std::min((n - x) / lanes, std::size_t{255}) * lanes;
    auto c0 = hn::Zero(d);
    auto c1 = hn::Zero(d);
    auto c2 = hn::Zero(d);
    auto c3 = hn::Zero(d);
    for (; x < end; x += lanes) {
      c0 = hn::Sub(c0, hn::VecFromMask(d, hn::Gt(Compared<kDeviation>(d, hn::LoadU(d, p[0] + x), m0), t0)));
      c1 = hn::Sub(c1, hn::VecFromMask(d, hn::Gt(Compared<kDeviation>(d, hn::LoadU(d, p[1] + x), m1), t1)));
      c2 = hn::Sub(c2, hn::VecFromMask(d, hn::Gt(Compared<kDeviation>(d, hn::LoadU(d, p[2] + x), m2), t2)));
      c3 = hn::Sub(c3, hn::VecFromMask(d, hn::Gt(Compared<kDeviation>(d, hn::LoadU(d, p[3] + x), m3), t3)));
    }
    above[0] += sum(c0);
    above[1] += sum(c1);
    above[2] += sum(c2);
    above[3] += sum(c3);
  }
  for (int r = 0; r < 4; ++r) above[r] += ScalarAbove<kDeviation>(p[r], x, n, t[r], m[r]);
}

// The smallest level L with at least `need` of the n counted at or below it,
// given above(t), the count above t: the answer lies in [L, L + 2 bit - 1]
// before each step, and one count halves that.
template <class Above>
HWY_INLINE int LowestLevelWith(std::size_t n, std::size_t need, Above&& above) {
  int level = 0;
  for (int bit = 128; bit > 0; bit >>= 1) {
    if (n - above(static_cast<std::uint8_t>(level + bit - 1)) < need) level += bit;
  }
  return level;
}

MedianMad MedianAndMad(const std::uint8_t* HWY_RESTRICT p, std::size_t n) {
  const std::size_t half = (n + 1) / 2;
  MedianMad out;
  out.median_level = LowestLevelWith(n, half, [&](std::uint8_t t) { return CountAbove<false>(p, n, t, 0); });
  const auto median = static_cast<std::uint8_t>(out.median_level);
  out.mad_levels = LowestLevelWith(n, half, [&](std::uint8_t t) { return CountAbove<true>(p, n, t, median); });
  return out;
}

// LowestLevelWith() for four rows at once (each its own m).
template <bool kDeviation>
HWY_INLINE void LowestLevels4(const std::uint8_t* const* p, std::size_t n, const std::uint8_t* m,
                              std::uint8_t* level) {
  const std::size_t need = (n + 1) / 2;
  for (int r = 0; r < 4; ++r) level[r] = 0;
  for (int bit = 128; bit > 0; bit >>= 1) {
    std::uint8_t t[4];
    for (int r = 0; r < 4; ++r) t[r] = static_cast<std::uint8_t>(level[r] + bit - 1);
    std::size_t above[4];
    CountAbove4<kDeviation>(p, n, t, m, above);
    for (int r = 0; r < 4; ++r) level[r] = static_cast<std::uint8_t>(level[r] + (n - above[r] < need ? bit : 0));
  }
}

void MedianAndMad4(const std::uint8_t* const* HWY_RESTRICT p, std::size_t n, MedianMad* out) {
  const std::uint8_t none[4] = {0, 0, 0, 0};
  std::uint8_t median[4];
  LowestLevels4<false>(p, n, none, median);
  std::uint8_t mad[4];
  LowestLevels4<true>(p, n, median, mad);
  for (int r = 0; r < 4; ++r) out[r] = MedianMad{median[r], mad[r]};
}

bool ContinueRow(const std::uint8_t* HWY_RESTRICT p, std::size_t n, const std::int16_t* HWY_RESTRICT sums,
                 int rows_used, int levels, std::int16_t match, std::int16_t next, std::int16_t* HWY_RESTRICT reach) {
  const hn::ScalableTag<std::int16_t> d16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  const std::size_t lanes = hn::Lanes(d16);
  const auto rows = hn::Set(d16, static_cast<std::int16_t>(rows_used));
  const auto limit = hn::Set(d16, static_cast<std::int16_t>(rows_used * levels));
  const auto vmatch = hn::Set(d16, match);
  const auto vnext = hn::Set(d16, next);
  auto any = hn::Zero(d16);
  std::size_t x = 0;
  for (; x + lanes <= n; x += lanes) {
    const auto v = hn::PromoteTo(d16, hn::LoadU(d8, p + x));
    const auto e = hn::LoadU(d16, reach + x);
    const auto far = hn::Gt(hn::Abs(hn::Sub(hn::Mul(v, rows), hn::LoadU(d16, sums + x))), limit);
    const auto go = hn::AndNot(far, hn::Eq(e, vmatch));
    hn::StoreU(hn::IfThenElse(go, vnext, e), d16, reach + x);
    any = hn::Or(any, hn::VecFromMask(d16, go));
  }
  bool moved = !hn::AllFalse(d16, hn::Ne(any, hn::Zero(d16)));
  for (; x < n; ++x) {
    if (reach[x] != match || std::abs(rows_used * p[x] - sums[x]) > rows_used * levels) continue;
    reach[x] = next;
    moved = true;
  }
  return moved;
}

void ContinuedMaskRow(const std::uint8_t* HWY_RESTRICT p, std::size_t n, const RowRule& rule,
                      const std::int16_t* HWY_RESTRICT ends, bool tops, std::int16_t y,
                      std::uint8_t* HWY_RESTRICT out) {
  // In 16-bit lanes throughout (the ends are 16-bit), narrowed on the store.
  const hn::ScalableTag<std::int16_t> d16;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8;
  const hn::Rebind<std::int8_t, decltype(d16)> d8i;
  const std::size_t lanes = hn::Lanes(d16);
  const auto vy = hn::Set(d16, y);
  const auto t = hn::Set(d16, static_cast<std::int16_t>(rule.t));
  const auto lo = hn::Set(d16, static_cast<std::int16_t>(rule.lo));
  const auto hi = hn::Set(d16, static_cast<std::int16_t>(rule.hi));
  const auto object = [&](auto v) {
    switch (rule.kind) {
      case RowRule::Kind::kAbove: return hn::Gt(v, t);
      case RowRule::Kind::kAtMost: return hn::Not(hn::Gt(v, t));
      case RowRule::Kind::kOutside: return hn::Or(hn::Lt(v, lo), hn::Gt(v, hi));
      case RowRule::Kind::kAll: return hn::Eq(v, v);
      case RowRule::Kind::kNone: break;
    }
    return hn::Ne(v, v);
  };
  std::size_t x = 0;
  for (; x + lanes <= n; x += lanes) {
    const auto e = hn::LoadU(d16, ends + x);
    // tops: ends[x] <= y; bottoms: y < ends[x].
    const auto continued = tops ? hn::Not(hn::Gt(e, vy)) : hn::Gt(e, vy);
    const auto m = hn::Or(object(hn::PromoteTo(d16, hn::LoadU(d8, p + x))), continued);
    hn::StoreU(hn::BitCast(d8, hn::DemoteTo(d8i, hn::VecFromMask(d16, m))), d8, out + x);
  }
  for (; x < n; ++x) {
    const bool continued = tops ? ends[x] <= y : y < ends[x];
    out[x] = (rule.object(p[x]) || continued) ? 0xFF : 0x00;
  }
}

int RankLevel(const core::GrayView& gray, std::size_t need) {
  if (gray.width_px <= 0 || gray.height_px <= 0) return 0;
  const auto width = static_cast<std::size_t>(gray.width_px);
  const std::size_t n = width * static_cast<std::size_t>(gray.height_px);
  return LowestLevelWith(n, std::clamp<std::size_t>(need, 1, n), [&](std::uint8_t t) {
    std::size_t above = 0;
    for (int y = 0; y < gray.height_px; ++y) above += CountAbove<false>(gray.row(y), width, t, 0);
    return above;
  });
}

// The exported functions are not noexcept only because Highway 1.0.3's
// dispatch tables do not take noexcept function types; none of them throws.

// Which copy of this file runs: what active_simd_target() reports.
std::int64_t CompiledTarget() { return HWY_TARGET; }

}  // namespace tgboa::vision::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace tgboa::vision::detail {

HWY_EXPORT(ExtractRuns);
HWY_EXPORT(ExtractRunsOutside);
HWY_EXPORT(ThresholdRows);
HWY_EXPORT(HistogramImpl);
HWY_EXPORT(Box3Impl);
HWY_EXPORT(MedianAndMad);
HWY_EXPORT(MedianAndMad4);
HWY_EXPORT(RankLevel);
HWY_EXPORT(ContinueRow);
HWY_EXPORT(ContinuedMaskRow);
HWY_EXPORT(CompiledTarget);

int extract_runs(const core::GrayView& image, std::uint8_t t, bool dark, int y_begin, RunSink& sink) noexcept {
  return HWY_DYNAMIC_DISPATCH(ExtractRuns)(image, t, dark, y_begin, sink);
}

int extract_runs_outside(const core::GrayView& image, const std::uint8_t* lo, const std::uint8_t* hi, int y_begin,
                         RunSink& sink) noexcept {
  return HWY_DYNAMIC_DISPATCH(ExtractRunsOutside)(image, lo, hi, y_begin, sink);
}

void threshold_rows(const core::GrayView& gray, std::uint8_t t, bool dark, std::uint8_t* dst,
                    std::size_t dst_stride) noexcept {
  HWY_DYNAMIC_DISPATCH(ThresholdRows)(gray, t, dark, dst, dst_stride);
}

void histogram(const core::GrayView& gray, Histogram& out) noexcept {
  HWY_DYNAMIC_DISPATCH(HistogramImpl)(gray, out);
}

void box3_rows(const core::GrayView& src, std::uint8_t* dst, std::size_t dst_stride) noexcept {
  HWY_DYNAMIC_DISPATCH(Box3Impl)(src, dst, dst_stride);
}

MedianMad median_and_mad(const std::uint8_t* p, std::size_t n) noexcept {
  return HWY_DYNAMIC_DISPATCH(MedianAndMad)(p, n);
}

void median_and_mad4(const std::uint8_t* const* rows, std::size_t n, MedianMad* out) noexcept {
  HWY_DYNAMIC_DISPATCH(MedianAndMad4)(rows, n, out);
}

int rank_level(const core::GrayView& gray, std::size_t need) noexcept {
  return HWY_DYNAMIC_DISPATCH(RankLevel)(gray, need);
}

bool continue_row(const std::uint8_t* p, std::size_t n, const std::int16_t* sums, int rows_used, int levels,
                  std::int16_t match, std::int16_t next, std::int16_t* reach) noexcept {
  return HWY_DYNAMIC_DISPATCH(ContinueRow)(p, n, sums, rows_used, levels, match, next, reach);
}

void continued_mask_row(const std::uint8_t* p, std::size_t n, const RowRule& rule, const std::int16_t* ends,
                        bool tops, std::int16_t y, std::uint8_t* out) noexcept {
  HWY_DYNAMIC_DISPATCH(ContinuedMaskRow)(p, n, rule, ends, tops, y, out);
}

std::int64_t compiled_target() noexcept { return HWY_DYNAMIC_DISPATCH(CompiledTarget)(); }

}  // namespace tgboa::vision::detail

namespace tgboa::vision {

std::vector<SimdTarget> supported_simd_targets() {
  std::vector<SimdTarget> out;
  for (std::int64_t targets = hwy::SupportedTargets() & HWY_TARGETS; targets != 0; targets &= targets - 1) {
    const std::int64_t bit = targets & -targets;
    out.push_back(SimdTarget{bit, hwy::TargetName(bit)});
  }
  return out;
}

SimdTarget active_simd_target() noexcept {
  const std::int64_t bit = detail::compiled_target();
  return SimdTarget{bit, hwy::TargetName(bit)};
}

void pin_simd_target(std::int64_t target) noexcept {
  // Also resets the dispatch tables' choice, so the next call re-chooses.
  hwy::SetSupportedTargetsForTest(target);
}

}  // namespace tgboa::vision
#endif  // HWY_ONCE
