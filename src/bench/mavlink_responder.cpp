#include "tgboa/bench/mavlink_responder.hpp"

#include <array>
#include <chrono>
#include <string>

#include "tgboa/core/clock.hpp"
#include "tgboa/mavlink/codec.hpp"

namespace tgboa::bench {

namespace mav = mavlink::mav;

MavlinkResponder::MavlinkResponder(int port)
    : link_(mavlink::open_link("udpin://127.0.0.1:" + std::to_string(port))), thread_([this] { run(); }) {}

MavlinkResponder::~MavlinkResponder() { stop(); }

void MavlinkResponder::stop() {
  stop_.store(true);
  link_->interrupt();
  if (thread_.joinable()) thread_.join();
}

void MavlinkResponder::run() {
  mavlink::Encoder encoder(1, 1);
  mavlink::Parser parser;
  std::array<std::uint8_t, 4096> rx{};
  std::array<std::uint8_t, mavlink::kMaxFrameLength> tx{};
  constexpr std::int64_t kStatePeriodNs = 20'000'000;  // 50 Hz
  std::int64_t next_state = core::monotonic_ns();
  std::uint64_t states = 0;
  while (!stop_.load()) {
    const std::int64_t now = core::monotonic_ns();
    const auto wait = std::chrono::milliseconds(std::max<std::int64_t>(0, (next_state - now) / 1'000'000));
    const std::size_t n = link_->receive(rx.data(), rx.size(), wait);
    parser.feed(rx.data(), n, [&](const mavlink::Frame& f) {
      if (f.is<mavlink::SetPositionTargetLocalNed>()) setpoints_.fetch_add(1, std::memory_order_relaxed);
    });
    bad_crc_.store(parser.stats().bad_crc, std::memory_order_relaxed);
    if (core::monotonic_ns() < next_state) continue;
    next_state += kStatePeriodNs;
    // Replies go to the vehicle once it has spoken (udpin); before that they are dropped.
    if (states++ % 5 == 0) {
      mavlink::Heartbeat hb;
      hb.type = mav::kTypeQuadrotor;
      hb.autopilot = mav::kAutopilotPx4;
      hb.base_mode = mav::kModeFlagCustomModeEnabled | mav::kModeFlagSafetyArmed;
      hb.custom_mode = mav::kPx4MainModeOffboard << mav::kPx4MainModeShift;
      hb.system_status = mav::kStateActive;
      (void)link_->send(tx.data(), encoder.encode(hb, tx));
    }
    mavlink::LocalPositionNed p;
    p.z = -5.0f;
    p.time_boot_ms = static_cast<std::uint32_t>(states * 20);
    (void)link_->send(tx.data(), encoder.encode(p, tx));
    mavlink::Attitude a;
    a.time_boot_ms = p.time_boot_ms;
    (void)link_->send(tx.data(), encoder.encode(a, tx));
  }
}

}  // namespace tgboa::bench
