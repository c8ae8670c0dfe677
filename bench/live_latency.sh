#!/usr/bin/env bash
# End-to-end figures of the real-time pipeline on this machine, in one run:
#  1. live loopback at 90 fps (tgboa send -> RTP/H.264 on 127.0.0.1 -> tgboa live)
#     with cyclictest (rt-tests) measuring the kernel's own 1 kHz wake-up
#     latency at the same time, so the controller's lateness has a baseline;
#  2. a recording of the same scene (RTP -> Matroska, no re-encode) replayed
#     with `tgboa replay --fast` for throughput.
# Figures are printed and written to OUT (default out/bench); nothing asserts
# them: the machines are shared and noisy.
# Usage: bench/live_latency.sh [SECONDS] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
out=${2:-out/bench}
tgboa=${TGBOA:-build/release/tgboa}
port=${TGBOA_BENCH_PORT:-5610}
mkdir -p "$out"
[[ -x $tgboa ]] || { echo "build first: cmake --build --preset release" >&2; exit 2; }

echo "== live loopback, ${seconds} s at 90 fps, cyclictest beside it"
cyclictest -m -p 40 -i 1000 -D "${seconds}s" -h 20000 -q > "$out/cyclictest.txt" 2>&1 &
cyc=$!
"$tgboa" send --port "$port" --duration "$((seconds + 2))" --scene moving --seed 3 >/dev/null 2>&1 &
snd=$!
"$tgboa" live --rtp "$port" --bind 127.0.0.1 --duration "$seconds" --quiet --summary "$out/live_summary.json" \
  > "$out/live_summary.txt"
wait "$snd" || true
wait "$cyc" || true
cat "$out/live_summary.txt"

echo "== recording ${seconds} s of the scene for replay"
pipelines/record-rtp.sh "$port" "$out/scene.mkv" >/dev/null 2>&1 &
rec=$!
sleep 1
"$tgboa" send --port "$port" --duration "$seconds" --scene moving --seed 3 >/dev/null 2>&1
sleep 1
kill -INT "$rec"; wait "$rec" || true
echo "== replay --fast"
"$tgboa" replay "$out/scene.mkv" --fast --quiet --summary "$out/replay_summary.json" > "$out/replay_summary.txt"
cat "$out/replay_summary.txt"

python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
live = json.load(open(f"{out}/live_summary.json"))
rep = json.load(open(f"{out}/replay_summary.json"))
# cyclictest -h: one line per microsecond bucket "us count [count...]".
hist, maxv = [], None
for line in open(f"{out}/cyclictest.txt"):
    if line.startswith("#"):
        if "Max Latencies" in line:
            maxv = int(line.split(":")[1].split()[0])
        continue
    parts = line.split()
    if len(parts) >= 2 and parts[0].isdigit():
        hist.append((int(parts[0]), sum(int(p) for p in parts[1:])))
total = sum(c for _, c in hist)
def pct(q):
    need, seen = q * total, 0
    for us, c in hist:
        seen += c
        if seen >= need:
            return us
    return hist[-1][0] if hist else float("nan")
lat = live["control"].get("wake_lateness_us", {})
t = live["latency_us"]["total"]
print()
print("| measure (us) | p50 | p99 | p99.9 | max |")
print("|---|---|---|---|---|")
print(f"| arrival -> plan, live 90 fps | {t['p50']:.0f} | {t['p99']:.0f} | {t['p999']:.0f} | {t['max']:.0f} |")
if "capture_to_plan" in live["latency_us"]:
    c = live["latency_us"]["capture_to_plan"]
    print(f"| capture -> plan (incl. x264 encode) | {c['p50']:.0f} | {c['p99']:.0f} | {c['p999']:.0f} | {c['max']:.0f} |")
print(f"| controller wake-up lateness | {lat.get('p50', 0):.1f} | {lat.get('p99', 0):.1f} | {lat.get('p999', 0):.1f} | {lat.get('max', 0):.1f} |")
if total:
    print(f"| cyclictest 1 kHz, same run | {pct(0.5)} | {pct(0.99)} | {pct(0.999)} | {maxv} |")
f = live["frames"]
print()
print(f"live: received {f['received']}, processed {f['processed']}, dropped {f['dropped_no_free_slot']}, "
      f"overruns {live['control'].get('overruns')}, sched_fifo {live['control'].get('sched_fifo')}")
rf = rep["frames"]
print(f"replay --fast: {rf['processed']} frames in {rep['wall_s']:.2f} s = {rf['processed'] / rep['wall_s']:.0f} frames/s, "
      f"cpu {rep['cpu_us_per_frame']:.0f} us/frame")
PY
