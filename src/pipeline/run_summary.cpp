#include "tgboa/pipeline/run_summary.hpp"

#include <fmt/format.h>

namespace tgboa::pipeline {

nlohmann::json histogram_json(const core::LatencyHistogram& h) {
  return {{"count", h.count()},
          {"mean", h.mean_us()},
          {"p50", h.percentile_us(0.50)},
          {"p90", h.percentile_us(0.90)},
          {"p99", h.percentile_us(0.99)},
          {"p999", h.percentile_us(0.999)},
          {"max", h.max_us()}};
}

namespace {
nlohmann::json link_json(const LinkCounters& c) { return {{"pushed", c.pushed}, {"dropped", c.dropped}}; }
}  // namespace

nlohmann::json summary_json(const RunResult& r) {
  using nlohmann::json;
  const auto& t = r.telemetry;
  const auto& c = r.control;
  const double span_s = static_cast<double>(t.last_arrival_ns - t.first_arrival_ns) / 1e9;
  json j;
  j["source"] = r.source;
  j["vehicle"] = r.vehicle;
  if (r.error) j["error"] = {{"stage", r.error->stage}, {"what", r.error->what}};
  j["mode"] = r.lock_step ? "lock_step" : "live";
  j["source_end"] = {{"ok", r.source_end.ok}, {"end_of_stream", r.source_end.end_of_stream}, {"message", r.source_end.message}};
  j["frames"] = {{"received", r.frames_in},
                 {"processed", r.frames_planned},
                 {"dropped_no_free_slot", r.dropped_no_slot},
                 {"decoder_errors", r.source_stats.decoder_errors},
                 {"caps_changes", r.source_stats.caps_changes},
                 {"warnings", r.source_stats.warnings},
                 {"packets_lost", r.source_stats.packets_lost},
                 {"packets_late", r.source_stats.packets_late},
                 {"packets_duplicate", r.source_stats.packets_duplicate},
                 {"dropped_at_appsink", r.source_stats.frames_dropped_at_sink},
                 {"discarded_damaged", r.source_stats.frames_discarded_damaged},
                 {"invalid_packets", r.source_stats.invalid_packets},
                 {"resized_buffers", r.resized_buffers},
                 {"rejected_too_small", r.rejected_frames},
                 {"fps", span_s > 0 && t.frames > 1 ? static_cast<double>(t.frames - 1) / span_s : 0.0}};
  if (r.source_stats.srtp) {
    const auto& st = r.source_stats;
    j["frames"]["srtp"] = {{"packets", st.srtp_packets},
                           {"auth_failures", st.srtp_auth_failures},
                           {"replays", st.srtp_replays},
                           {"streams_refused", st.srtp_streams_refused}};
  }
  j["links"] = {{"ingest_to_binarize", link_json(r.to_binarize)},
                {"binarize_to_label", link_json(r.to_label)},
                {"label_to_correlate", link_json(r.to_correlate)},
                {"correlate_to_plan", link_json(r.to_plan)},
                {"plan_to_control_mailbox", link_json(r.mailbox)}};
  j["latency_us"] = {{"ingest", histogram_json(t.ingest)},   {"binarize", histogram_json(t.binarize)},
                     {"label", histogram_json(t.label)},     {"correlate", histogram_json(t.correlate)},
                     {"plan", histogram_json(t.plan)},       {"total", histogram_json(t.total)}};
  if (t.capture_to_plan.count() > 0) j["latency_us"]["capture_to_plan"] = histogram_json(t.capture_to_plan);
  j["paper_budget_ms"] = {26, 30};
  j["control"] = {{"steps", c.steps},
                  {"simulated_s", c.simulated_s},
                  {"plans_received", c.plans_received},
                  {"plans_superseded", c.plans_superseded},
                  {"replans", c.replans},
                  {"stale_periods", c.stale_periods},
                  {"failsafe_activations", c.failsafe_activations},
                  {"landed_by_failsafe", c.landed_by_failsafe},
                  {"escapes", c.escapes},
                  {"saturated_steps", c.saturated_steps},
                  {"peak_tilt_rad", c.peak_tilt_rad},
                  {"final_position_m", {c.final_state.position_m().x(), c.final_state.position_m().y(),
                                        c.final_state.position_m().z()}},
                  {"final_mode", c.final_mode},
                  {"final_region", c.final_region},
                  {"diverged", c.diverged}};
  if (!r.lock_step) {
    j["control"]["wake_lateness_us"] = histogram_json(c.wake_lateness);
    j["control"]["overruns"] = c.overruns;
    j["control"]["sched_fifo"] = c.scheduling.sched_fifo;
    j["control"]["mlockall"] = c.scheduling.memory_locked;
    if (!c.scheduling.note.empty()) j["control"]["scheduling_note"] = c.scheduling.note;
  }
  if (c.link.present) {
    const VehicleLinkReport& l = c.link;
    j["vehicle_link"] = {
        {"url", l.url},
        {"state", l.final_state},
        {"autopilot", l.autopilot},
        {"autopilot_mode", l.final_autopilot_mode},
        {"sent", {{"heartbeats", l.heartbeats_sent},
                  {"setpoints", l.setpoints_sent},
                  {"hold_setpoints", l.hold_setpoints_sent},
                  {"obstacle_distance", l.obstacle_messages_sent},
                  {"commands", l.commands_sent},
                  {"send_errors", l.send_errors}}},
        {"received", {{"heartbeats", l.heartbeats_received},
                      {"states", l.states_received},
                      {"command_acks", l.command_acks},
                      {"foreign_frames", l.foreign_frames},
                      {"ignored_frames", l.ignored_frames}}},
        {"parser", {{"bytes", l.rx_bytes},
                    {"frames", l.rx_frames},
                    {"garbage_bytes", l.rx_garbage_bytes},
                    {"bad_crc", l.rx_bad_crc},
                    {"unknown_id", l.rx_unknown_id},
                    {"truncated", l.rx_truncated},
                    {"v1_frames", l.rx_v1_frames},
                    {"signed_dropped", l.rx_signed_dropped},
                    {"bad_signature", l.rx_bad_signature},
                    {"replayed", l.rx_replayed},
                    {"unsigned_dropped", l.rx_unsigned_dropped},
                    {"unknown_incompat", l.rx_unknown_incompat},
                    {"sequence_gaps", l.rx_sequence_gaps}}},
        {"signing", {{"enabled", l.signing},
                     {"link_id", l.signing_link_id},
                     {"accepted", l.signing_accepted},
                     {"bad_signature", l.signing_bad_signature},
                     {"replayed", l.signing_replayed},
                     {"stale_new_stream", l.signing_stale_new_stream},
                     {"streams_full", l.signing_streams_full},
                     {"unsigned_accepted", l.signing_unsigned_accepted},
                     {"unsigned_rejected", l.signing_unsigned_rejected},
                     {"unsigned_heartbeats_not_believed", l.unsigned_heartbeats}}},
        {"failsafe", {{"link_losses", l.link_losses},
                      {"max_state_gap_s", l.max_state_gap_s},
                      {"plans_while_lost", l.plans_while_lost},
                      {"plans_not_engaged", l.plans_not_engaged},
                      {"capture_pose_clamped", l.capture_pose_clamped}}},
        {"arrival_to_setpoint_us", histogram_json(l.arrival_to_setpoint)}};
  }
  json events = json::array();
  for (const auto& e : t.events) {
    events.push_back({{"t_s", e.t_s}, {"kind", to_string(e.kind)}, {"seq", e.seq}, {"region", e.region},
                      {"p_m", {e.p_m[0], e.p_m[1], e.p_m[2]}}});
  }
  j["events"] = events;
  j["telemetry"] = {{"records_dropped", t.records_dropped}, {"write_errors", t.write_errors}};
  if (!t.write_error_message.empty()) j["telemetry"]["write_error"] = t.write_error_message;
  j["wall_s"] = r.wall_s;
  j["cpu_s"] = r.cpu_s;
  j["cpu_us_per_frame"] = r.frames_planned ? r.cpu_s * 1e6 / static_cast<double>(r.frames_planned) : 0.0;
  return j;
}

std::string summary_text(const RunResult& r) {
  const auto& t = r.telemetry;
  const auto& c = r.control;
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "source: {} ({}), vehicle: {}\n", r.source, r.lock_step ? "lock-step replay" : "live",
                 r.vehicle);
  if (r.error) fmt::format_to(out, "FAILED in stage {}: {}\n", r.error->stage, r.error->what);
  if (!r.source_end.ok) fmt::format_to(out, "source error: {}\n", r.source_end.message);
  fmt::format_to(out, "frames: received {}, processed {}, dropped {} (no free slot), decoder errors {}, lost packets {}",
                 r.frames_in, r.frames_planned, r.dropped_no_slot, r.source_stats.decoder_errors,
                 r.source_stats.packets_lost);
  if (r.source_stats.frames_discarded_damaged > 0) {
    fmt::format_to(out, ", discarded after loss {}", r.source_stats.frames_discarded_damaged);
  }
  fmt::format_to(out, "\n");
  if (r.source_stats.srtp) {
    const auto& st = r.source_stats;
    fmt::format_to(out, "srtp: {} packets, dropped {} failed authentication, {} replayed, {} of refused streams\n",
                   st.srtp_packets, st.srtp_auth_failures, st.srtp_replays, st.srtp_streams_refused);
  }
  fmt::format_to(out, "latency (us)      p50      p90      p99    p99.9      max\n");
  auto row = [&](const char* name, const core::LatencyHistogram& h) {
    if (h.count() == 0) return;
    fmt::format_to(out, "  {:<12} {:>8.1f} {:>8.1f} {:>8.1f} {:>8.1f} {:>8.1f}\n", name, h.percentile_us(0.5),
                   h.percentile_us(0.9), h.percentile_us(0.99), h.percentile_us(0.999), h.max_us());
  };
  row("ingest", t.ingest);
  row("binarize", t.binarize);
  row("label", t.label);
  row("correlate", t.correlate);
  row("plan", t.plan);
  row("total", t.total);
  row("capture>plan", t.capture_to_plan);
  fmt::format_to(out, "  (total: arrival at the appsink to the plan in the controller's mailbox; paper: 26-30 ms)\n");
  if (!r.lock_step && c.wake_lateness.count() > 0) {
    fmt::format_to(out, "control: {} steps, wake-up lateness p50 {:.1f} us p99 {:.1f} us max {:.1f} us, {} overruns{}{}\n",
                   c.steps, c.wake_lateness.percentile_us(0.5), c.wake_lateness.percentile_us(0.99),
                   c.wake_lateness.max_us(), c.overruns, c.scheduling.sched_fifo ? ", SCHED_FIFO" : "",
                   c.scheduling.note.empty() ? "" : " (" + c.scheduling.note + ")");
  } else if (!c.link.present) {  // a real autopilot: no simulated control steps to report
    fmt::format_to(out, "control: {} steps ({:.2f} s simulated)\n", c.steps, c.simulated_s);
  }
  const auto p = c.final_state.position_m();
  fmt::format_to(out, "flight: {} replans, final position ({:.2f}, {:.2f}, {:.2f}) m, {}{}, peak tilt {:.1f} deg{}\n",
                 c.replans, p.x(), p.y(), p.z(), c.final_mode,
                 c.final_region > 0 ? " R" + std::to_string(c.final_region) : "", c.peak_tilt_rad * 57.29577951308232,
                 c.diverged ? ", DIVERGED" : "");
  if (c.stale_periods > 0 || c.failsafe_activations > 0 || c.escapes > 0) {
    fmt::format_to(out, "safety: {} stale periods (held), {} failsafe activations{}, {} escape climbs\n",
                   c.stale_periods, c.failsafe_activations, c.landed_by_failsafe ? " (landed)" : "", c.escapes);
  }
  if (c.link.present) {
    const VehicleLinkReport& l = c.link;
    fmt::format_to(out, "vehicle_link: {} ({}), autopilot {} in {}; sent {} setpoints ({} hold), {} obstacle, {} heartbeats; "
                   "received {} states, {} heartbeats; {} losses, longest silence {:.2f} s\n",
                   l.final_state, l.url, l.autopilot.empty() ? "never heard" : l.autopilot,
                   l.final_autopilot_mode.empty() ? "-" : l.final_autopilot_mode, l.setpoints_sent,
                   l.hold_setpoints_sent, l.obstacle_messages_sent, l.heartbeats_sent, l.states_received,
                   l.heartbeats_received, l.link_losses, l.max_state_gap_s);
    fmt::format_to(out, "  setpoint stream: {}{}{}\n", c.scheduling.sched_fifo ? "SCHED_FIFO" : "normal scheduling",
                   c.scheduling.memory_locked ? ", memory locked" : "", c.scheduling.note.empty() ? "" : " (" + c.scheduling.note + ")");
    if (l.arrival_to_setpoint.count() > 0) {
      fmt::format_to(out, "  arrival>setpoint p50 {:.1f} us p99 {:.1f} us max {:.1f} us ({} plans)\n",
                     l.arrival_to_setpoint.percentile_us(0.5), l.arrival_to_setpoint.percentile_us(0.99),
                     l.arrival_to_setpoint.max_us(), l.arrival_to_setpoint.count());
    }
    if (l.signing) {
      fmt::format_to(out, "  signing: on (link id {}): {} signed frames accepted, {} bad signature, {} replayed "
                     "({} stale new streams, {} over the stream table), {} unsigned dropped, {} unsigned heartbeats "
                     "(presence only)\n",
                     l.signing_link_id, l.signing_accepted, l.rx_bad_signature, l.rx_replayed,
                     l.signing_stale_new_stream, l.signing_streams_full, l.rx_unsigned_dropped, l.unsigned_heartbeats);
    } else {
      fmt::format_to(out, "  signing: off (mavlink.key_file unset: any sender on the link is believed)\n");
    }
    const std::uint64_t bad = l.rx_bad_crc + l.rx_unknown_id + l.rx_truncated + l.rx_v1_frames + l.rx_signed_dropped +
                              l.rx_bad_signature + l.rx_replayed + l.rx_unsigned_dropped + l.rx_unknown_incompat;
    if (bad > 0 || l.rx_garbage_bytes > 0 || l.foreign_frames > 0) {
      fmt::format_to(out, "  link input dropped: {} bad crc, {} unknown id, {} truncated, {} v1, {} signed, {} bad "
                     "signature, {} unknown flags, {} garbage bytes, {} foreign frames, {} sequence gaps\n",
                     l.rx_bad_crc, l.rx_unknown_id, l.rx_truncated, l.rx_v1_frames, l.rx_signed_dropped,
                     l.rx_bad_signature, l.rx_unknown_incompat, l.rx_garbage_bytes, l.foreign_frames,
                     l.rx_sequence_gaps);
    }
  }
  if (t.records_dropped > 0 || t.write_errors > 0) {
    fmt::format_to(out, "telemetry: {} records dropped, {} write errors {}\n", t.records_dropped, t.write_errors,
                   t.write_error_message);
  }
  fmt::format_to(out, "wall {:.2f} s, cpu {:.2f} s ({:.0f} us per frame)\n", r.wall_s, r.cpu_s,
                 r.frames_planned ? r.cpu_s * 1e6 / static_cast<double>(r.frames_planned) : 0.0);
  return s;
}

}  // namespace tgboa::pipeline
