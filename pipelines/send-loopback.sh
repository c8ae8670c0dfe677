#!/usr/bin/env bash
# Loopback test sender: streams a test pattern or a recorded file as RTP to
# 127.0.0.1 (or --host), encoded like the drone does: x264 zerolatency /
# ultrafast with a short GOP and SPS/PPS before every IDR
# (config-interval=-1) so a receiver can join mid-stream, or JPEG.
#
# Usage:
#   pipelines/send-loopback.sh [--codec h264|jpeg] [--file F | --pattern] [--fps N]
#                              [--port P] [--host H] [--num-buffers N] [--size WxH]
#                              [--bitrate KBPS] [--no-ntp]
# Example (90 fps ball pattern for 2 s to port 5000, H.264):
#   pipelines/send-loopback.sh --pattern --fps 90 --port 5000 --num-buffers 180
#
# SRTP (RFC 3711, srtpenc): SRTP_KEY=FILE, a key file of `tgboa keygen srtp`
# (hex or raw, mode 0600: a file its group or others may use is refused, as
# tgboa refuses it); SRTP_CIPHER (aes-128-icm default, aes-256-icm,
# aes-128-gcm, aes-256-gcm) and SRTP_AUTH (hmac-sha1-80 default for ICM,
# hmac-sha1-32; null for GCM) must match the receiver's ingest.srtp_cipher /
# srtp_auth. Receive with `tgboa live --srtp-key FILE`. The key is passed to
# gst-launch-1.0 as an argument, so other local users can read it in ps:
# use this on a machine you do not share.
#
# NTP-64: the payloader negotiates the RFC 6051 header extension
# (urn:ietf:params:rtp-hdrext:ntp-64, id 1) through the extmap-1 caps field.
# GStreamer 1.22's rtphdrextntp64 writes the time it finds in a reference
# timestamp meta (timestamp/x-ntp) on the buffer, and no gst-launch element
# adds one, so frames sent by this script carry no usable capture time
# (tgboa reports has_capture_time=false). tgboa::ingest::RtpSender stamps
# real capture times; see docs/ingest.md.
set -euo pipefail

codec=h264 file="" fps=90 port=5000 host=127.0.0.1 num=-1 size=640x480 bitrate=8000 ntp=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --codec) codec="$2"; shift 2 ;;
    --file) file="$2"; shift 2 ;;
    --pattern) file=""; shift ;;
    --fps) fps="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --host) host="$2"; shift 2 ;;
    --num-buffers) num="$2"; shift 2 ;;
    --size) size="$2"; shift 2 ;;
    --bitrate) bitrate="$2"; shift 2 ;;
    --no-ntp) ntp=0; shift ;;
    -h|--help) sed -n '2,29p' "$0"; exit 0 ;;
    *) echo "send-loopback.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
width="${size%x*}" height="${size#*x}"
raw="video/x-raw,format=I420,width=${width},height=${height},framerate=${fps}/1"

if [[ -n "$file" ]]; then
  [[ -f "$file" ]] || { echo "send-loopback.sh: no such file: $file" >&2; exit 2; }
  # Not live: udpsink sync=true paces the packets at the file's timestamps
  # (it must preroll, async=true: with async=false such a pipeline never ends).
  # --num-buffers counts the file's own frames (before videorate).
  src=(filesrc "location=$file" ! decodebin ! identity "eos-after=$num" ! videoconvert ! videoscale ! videorate
       ! "$raw")
  sink=(sync=true async=true)
else
  # Live like a camera: frames appear at fps, so the sink need not sync.
  src=(videotestsrc is-live=true pattern=ball "num-buffers=$num" ! "$raw")
  sink=(sync=false async=false)
fi

extmap=""
[[ "$ntp" == 1 ]] && extmap=",extmap-1=(string)urn:ietf:params:rtp-hdrext:ntp-64"
case "$codec" in
  h264)
    enc=(x264enc tune=zerolatency speed-preset=ultrafast key-int-max=30 "bitrate=$bitrate"
         ! rtph264pay config-interval=-1 pt=96 mtu=1400 auto-header-extension=true
         ! "application/x-rtp${extmap}") ;;
  jpeg)
    enc=(jpegenc quality=85 ! rtpjpegpay pt=26 mtu=1400 auto-header-extension=true
         ! "application/x-rtp${extmap}") ;;
  *) echo "send-loopback.sh: --codec must be h264 or jpeg" >&2; exit 2 ;;
esac

source "$(dirname "$0")/srtp-key.sh"
srtp=()
if [[ -n "${SRTP_KEY:-}" ]]; then
  srtp_element send-loopback.sh "$SRTP_KEY" "${SRTP_CIPHER:-aes-128-icm}" "${SRTP_AUTH:-}"
  srtp=(! "${srtp_enc[@]}")
fi

exec gst-launch-1.0 -e "${src[@]}" ! "${enc[@]}" "${srtp[@]}" ! udpsink "host=$host" "port=$port" "${sink[@]}"
