#include <optional>

#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/view/ground_view.hpp"

namespace tgboa::view {

namespace {

class RtpViewSink final : public ViewSink {
 public:
  explicit RtpViewSink(const GroundViewParams& p) {
    params_.codec = ingest::Codec::kH264;  // QGroundControl's UDP video is H.264 (or H.265); never JPEG
    params_.host = p.host;
    params_.port = p.port;
    params_.fps = p.fps;
    params_.bitrate_kbps = p.bitrate_kbps;
    params_.key_int_frames = p.key_int_frames;
    params_.mtu_bytes = p.mtu_bytes;
    // The frame's capture time rides along (RFC 6051): receivers that do not
    // know the extension skip it, one that does can measure camera-to-screen.
    params_.ntp_extension = true;
  }
  void open(int width_px, int height_px) override {
    params_.width_px = width_px;
    params_.height_px = height_px;
    sender_.reset();
    sender_.emplace(ingest::RtpSender::open(params_));
  }
  bool push(const core::GrayView& frame, std::int64_t pts_ns, std::int64_t capture_ntp_ns) override {
    return sender_ && sender_->push(frame, pts_ns, capture_ntp_ns);
  }
  ingest::Status finish() override {
    if (!sender_) return ingest::Status::end_of_stream();
    const ingest::Status s = sender_->finish();
    sender_.reset();
    return s;
  }

 private:
  ingest::RtpSenderParams params_;
  std::optional<ingest::RtpSender> sender_;
};

}  // namespace

std::unique_ptr<ViewSink> make_rtp_view_sink(const GroundViewParams& params) {
  return std::make_unique<RtpViewSink>(params);
}

}  // namespace tgboa::view
