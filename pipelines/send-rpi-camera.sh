#!/usr/bin/env bash
# Raspberry Pi camera -> H.264 RTP over UDP, 640x480 at 90 fps, tuned for
# latency: hardware encoder (v4l2h264enc) with an IDR every 30 frames and
# SPS/PPS repeated (config-interval=-1) so the receiver can join mid-stream,
# no B-frames, no sink clock sync.
#
# Usage:   pipelines/send-rpi-camera.sh HOST PORT
# Example: pipelines/send-rpi-camera.sh 192.168.1.20 5000
#
# Environment (all optional):
#   SOURCE=libcamera|v4l2|test   camera element (default: libcamera if installed, else v4l2;
#                                test = videotestsrc, to try the pipeline without a camera)
#   DEVICE=/dev/video0           v4l2src device
#   ENCODER=v4l2|x264            hardware encoder (default if present) or x264 zerolatency
#   BITRATE_KBPS=4000  KEY_INT=30  WIDTH=640  HEIGHT=480  FPS=90  NUM_BUFFERS=-1
#   SRTP_KEY=FILE                send SRTP (srtpenc) with this key file (`tgboa keygen srtp FILE`,
#                                hex or raw, mode 0600); receive with `tgboa live --srtp-key FILE`
#   SRTP_CIPHER=aes-128-icm      or aes-256-icm, aes-128-gcm, aes-256-gcm (as ingest.srtp_cipher)
#   SRTP_AUTH=hmac-sha1-80       or hmac-sha1-32; null for GCM (as ingest.srtp_auth)
#   The key reaches gst-launch-1.0 as an argument (visible in ps to local users).
#
# Receive with tgboa (codec h264, payload 96) or:
#   gst-launch-1.0 udpsrc port=5000 caps="application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=96" \
#     ! rtpjitterbuffer latency=5 ! rtph264depay ! h264parse ! avdec_h264 thread-type=slice ! autovideosink sync=false
#
# The RFC 6051 NTP-64 header extension is negotiated (extmap-1); gst-launch
# cannot attach capture times to it in GStreamer 1.22 (see send-loopback.sh).
set -euo pipefail

if [[ $# -ne 2 ]]; then
  sed -n '2,27p' "$0" >&2
  exit 2
fi
host="$1" port="$2"
width="${WIDTH:-640}" height="${HEIGHT:-480}" fps="${FPS:-90}"
bitrate="${BITRATE_KBPS:-4000}" key_int="${KEY_INT:-30}" num="${NUM_BUFFERS:--1}"

has() { gst-inspect-1.0 "$1" >/dev/null 2>&1; }

source="${SOURCE:-}"
if [[ -z "$source" ]]; then
  if has libcamerasrc; then source=libcamera; else source=v4l2; fi
fi
case "$source" in
  # NV12 is what the Pi ISP and its encoder share without a conversion.
  libcamera) src=(libcamerasrc ! "video/x-raw,format=NV12,width=$width,height=$height,framerate=$fps/1") ;;
  v4l2) src=(v4l2src "device=${DEVICE:-/dev/video0}" io-mode=dmabuf "num-buffers=$num"
             ! "video/x-raw,width=$width,height=$height,framerate=$fps/1") ;;
  test) src=(videotestsrc is-live=true pattern=ball "num-buffers=$num"
             ! "video/x-raw,format=I420,width=$width,height=$height,framerate=$fps/1") ;;
  *) echo "send-rpi-camera.sh: SOURCE must be libcamera, v4l2 or test" >&2; exit 2 ;;
esac

encoder="${ENCODER:-}"
if [[ -z "$encoder" ]]; then
  if has v4l2h264enc; then encoder=v4l2; else encoder=x264; fi
fi
case "$encoder" in
  v4l2)
    # repeat_sequence_header: SPS/PPS with every IDR; baseline: no B-frames, no reordering delay.
    enc=(v4l2h264enc "extra-controls=controls,repeat_sequence_header=1,video_bitrate=$((bitrate * 1000)),h264_i_frame_period=$key_int"
         ! "video/x-h264,profile=(string)baseline,level=(string)4" ! h264parse config-interval=-1) ;;
  x264)
    enc=(x264enc tune=zerolatency speed-preset=ultrafast "key-int-max=$key_int" "bitrate=$bitrate" threads=2
         ! "video/x-h264,profile=(string)constrained-baseline" ! h264parse config-interval=-1) ;;
  *) echo "send-rpi-camera.sh: ENCODER must be v4l2 or x264" >&2; exit 2 ;;
esac

source "$(dirname "$0")/srtp-key.sh"
srtp=()
if [[ -n "${SRTP_KEY:-}" ]]; then
  srtp_element send-rpi-camera.sh "$SRTP_KEY" "${SRTP_CIPHER:-aes-128-icm}" "${SRTP_AUTH:-}"
  srtp=(! "${srtp_enc[@]}")
fi

exec gst-launch-1.0 -e "${src[@]}" ! "${enc[@]}" \
  ! rtph264pay config-interval=-1 pt=96 mtu=1400 auto-header-extension=true \
  ! "application/x-rtp,extmap-1=(string)urn:ietf:params:rtp-hdrext:ntp-64" \
  "${srtp[@]}" ! udpsink "host=$host" "port=$port" sync=false async=false
