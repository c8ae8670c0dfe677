#!/usr/bin/env bash
# Records a live H.264 RTP stream to Matroska without re-encoding
# (rtph264depay ! h264parse ! matroskamux). Stop it with Ctrl-C (SIGINT):
# gst-launch -e turns that into end-of-stream, so the file is finalised and
# seekable. Replay it with `VideoSource::open_file` (tgboa replay).
#
# Usage:   pipelines/record-rtp.sh PORT OUT.mkv
# Example: pipelines/record-rtp.sh 5000 flight-01.mkv
#
# Environment (optional): PAYLOAD=96  ADDRESS=0.0.0.0  LATENCY_MS=50
# (a recorder is not latency-critical: a larger jitter buffer reorders more).
set -euo pipefail

if [[ $# -ne 2 ]]; then
  sed -n '2,12p' "$0" >&2
  exit 2
fi
port="$1" out="$2"
caps="application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=${PAYLOAD:-96}"

exec gst-launch-1.0 -e udpsrc "port=$port" "address=${ADDRESS:-0.0.0.0}" buffer-size=4194304 "caps=$caps" \
  ! rtpjitterbuffer "latency=${LATENCY_MS:-50}" \
  ! rtph264depay ! h264parse ! matroskamux ! filesink "location=$out"
