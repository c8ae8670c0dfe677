#pragma once
// The one telemetry writer: a moodycamel (Blocking)ConcurrentQueue fed by the
// stage threads, drained by one thread that writes the per-frame JSONL and the
// controller CSV, keeps the latency histograms and prints the progress line.
// The hot path only enqueues: it never writes a file, waits, or allocates.
//
// Threading: construct, make_producer() and start() on the main thread before
// the stages start; Producer::emit() from the producer's own thread only;
// finish() on the main thread after every producer is done; aggregates()
// after finish().

#include <concurrentqueue/blockingconcurrentqueue.h>

#include <atomic>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/pipeline/telemetry.hpp"

namespace tgboa::pipeline {

struct TelemetryOutputs {
  std::string jsonl_path;        // empty: no per-frame file
  std::string control_csv_path;  // empty: no controller CSV
  double progress_period_s = 5.0;
  bool progress = true;          // print a progress line on stderr every period
};

// What the writer measured; the run summary is built from it.
struct TelemetryAggregates {
  core::LatencyHistogram ingest, binarize, label, correlate, plan, total, capture_to_plan;
  std::uint64_t frames = 0;
  std::uint64_t control_records = 0;
  std::uint64_t setpoint_records = 0;  // SetpointRecord values seen (a vehicle link to a real autopilot)
  std::uint64_t records_dropped = 0;  // queue full at a producer
  std::uint64_t write_errors = 0;     // a failed write (disk full, ...): counted, the run goes on
  std::string write_error_message;
  std::int64_t first_arrival_ns = 0;
  std::int64_t last_arrival_ns = 0;
  std::uint64_t replans = 0;
  std::uint64_t stale_events = 0;
  std::uint64_t failsafe_events = 0;
  std::uint64_t escape_events = 0;
  std::vector<EventRecord> events;  // first kMaxEvents
  static constexpr std::size_t kMaxEvents = 1000;
};

class TelemetryWriter {
 public:
  using Queue = moodycamel::BlockingConcurrentQueue<TelemetryRecord>;

  class Producer {
   public:
    // Producer thread only. False when the queue was full (the record is dropped and counted).
    bool emit(const TelemetryRecord& record) noexcept;
    [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }

   private:
    friend class TelemetryWriter;
    Producer(Queue& queue, std::atomic<std::uint64_t>& dropped_total) : token_(queue), queue_(&queue), dropped_total_(&dropped_total) {}
    moodycamel::ProducerToken token_;
    Queue* queue_;
    std::atomic<std::uint64_t>* dropped_total_;
    std::uint64_t dropped_ = 0;
  };

  // Opens the output files; throws std::runtime_error naming the path when one
  // cannot be created, so a run never starts half-configured.
  TelemetryWriter(const TelemetryOutputs& outputs, std::size_t capacity);
  ~TelemetryWriter();
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  // Main thread, before start().
  [[nodiscard]] std::unique_ptr<Producer> make_producer();
  // Main thread. progress_extra() is called on the writer thread for the tail
  // of each progress line (source and drop counters).
  void start(std::function<std::string()> progress_extra = {});
  // Main thread, after all producers stopped: drains, flushes, closes, joins.
  void finish();

  [[nodiscard]] const TelemetryAggregates& aggregates() const noexcept { return agg_; }

 private:
  void run();
  void handle(const FrameRecord& r);
  void handle(const ControlRecord& r);
  void handle(const EventRecord& r);
  void handle(const SetpointRecord& r);
  void write(std::FILE* f, const char* data, std::size_t size);
  void progress_line();

  TelemetryOutputs outputs_;
  Queue queue_;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<bool> finishing_{false};
  std::thread thread_;
  std::FILE* jsonl_ = nullptr;
  std::FILE* csv_ = nullptr;
  std::function<std::string()> progress_extra_;
  TelemetryAggregates agg_;
  core::LatencyHistogram window_total_;  // since the last progress line
  std::int64_t last_progress_ns_ = 0;
  std::uint64_t last_progress_frames_ = 0;
  std::string line_;
};

}  // namespace tgboa::pipeline
