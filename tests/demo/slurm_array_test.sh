#!/usr/bin/env bash
# `tgboa demo` tasks as a real Slurm job array (tools/slurm-cluster: a
# one-node cluster of its own under a temporary directory), the harness the
# sweep's `tgboa demo --sweep --shard I/N` array will use: every task must
# exit 0 in Slurm's own record, write its worlds.json, and fly exactly what
# the same command flies outside Slurm (the direct transport is lock-step and
# deterministic, so everything but the wall-clock latencies must be equal).
# Exit 77 (ctest's SKIP_RETURN_CODE) when Slurm or MUNGE is not installed.
# Usage: tests/demo/slurm_array_test.sh TGBOA   (the tgboa binary)
set -euo pipefail
# The daemons live in sbin, which a non-login PATH may lack.
export PATH="$PATH:/usr/sbin:/sbin"

[[ $# -eq 1 && -x "$1" ]] || { echo "usage: slurm_array_test.sh TGBOA (an executable tgboa)" >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cluster="$here/../../tools/slurm-cluster"

for tool in slurmctld slurmd munged; do
  if ! command -v "$tool" >/dev/null; then
    echo "SKIP: $tool is not installed (tools/setup installs slurmctld slurmd slurm-client munge)"
    exit 77
  fi
done

# One bound over the whole test, so that a hung daemon or job cannot outlast
# ctest's TIMEOUT and leave the cluster behind: timeout TERMs this shell,
# whose trap then stops the cluster (the daemons are in sessions of their
# own, out of reach of timeout's process-group signal).
if [[ -z "${TGBOA_SLURM_TEST_BOUNDED:-}" ]]; then
  export TGBOA_SLURM_TEST_BOUNDED=1
  exec timeout --kill-after=30 180 bash "${BASH_SOURCE[0]}" "$@"
fi

tgboa="$(cd "$(dirname "$1")" && pwd -P)/$(basename "$1")"
tasks=4
# /tmp, not $TMPDIR: munge's socket path must fit a sockaddr_un (108 bytes).
dir=$(mktemp -d /tmp/tgboa-slurm.XXXXXX)
ok=0
finish() {
  local rc=$?
  # timeout signals the test and then its whole process group: a second TERM
  # must not cut the stop short (the stop inherits the ignoring too).
  trap '' TERM INT
  "$cluster" stop "$dir" || true
  if ((ok)); then
    rm -rf "$dir"
  else
    echo "slurm_array_test: FAILED (rc $rc); cluster logs and outputs kept in $dir" >&2
    for f in "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/task_*.out; do
      [[ -f "$f" ]] && { echo "--- $f (tail)" >&2; tail -n 8 "$f" >&2; }
    done
  fi
}
trap finish EXIT
# Bash runs the EXIT trap for a signal only when that signal is trapped.
trap 'exit 143' TERM
trap 'exit 130' INT

# The reference: the task's command outside Slurm, run before the cluster
# exists so that the two never compete for the cores.
for ((i = 0; i < tasks; i++)); do
  timeout 60 "$tgboa" demo --worlds 1 --seed $((100 + i)) --out "$dir/direct_$i" --quiet >"$dir/direct_$i.out" 2>&1 ||
    { echo "slurm_array_test: direct run $i failed: $(tail -n 3 "$dir/direct_$i.out" | tr '\n' ' ')" >&2; exit 1; }
done

"$cluster" start "$dir" >/dev/null
# shellcheck source=/dev/null
source "$dir/env"

# Each task records its own exit code too: without accounting (no slurmdbd),
# Slurm forgets a finished job after MinJobAge, and a reader must not race that.
cat >"$dir/task.sh" <<EOF
#!/usr/bin/env bash
"$tgboa" demo --worlds 1 --seed \$((100 + SLURM_ARRAY_TASK_ID)) --out "$dir/task_\$SLURM_ARRAY_TASK_ID" --quiet
rc=\$?
echo "\$rc" >"$dir/task_\$SLURM_ARRAY_TASK_ID.rc"
exit "\$rc"
EOF
chmod +x "$dir/task.sh"

# --time lets Slurm itself end a task that hangs.
timeout 20 sbatch --parsable --array="0-$((tasks - 1))" --ntasks=1 --cpus-per-task=1 --time=2 \
  --job-name=tgboa-demo --chdir="$dir" --output="$dir/task_%a.out" "$dir/task.sh" >"$dir/sbatch.out" 2>&1 || true
job=$(head -n 1 "$dir/sbatch.out" | cut -d';' -f1)
[[ "$job" =~ ^[0-9]+$ ]] || { echo "slurm_array_test: sbatch: $(tr '\n' ' ' <"$dir/sbatch.out")" >&2; exit 1; }
# Polled, not sbatch --wait: --wait looks only every few seconds, which would
# be a third of this test's time.
left="?"
for ((n = 0; n < 300; n++)); do
  left=$(timeout 5 squeue --noheader --jobs="$job" --array --format='%K:%T') ||
    { echo "slurm_array_test: squeue failed" >&2; exit 1; }
  [[ -z "$left" ]] && break
  sleep 0.5
done
[[ -z "$left" ]] || { echo "slurm_array_test: tasks still queued after 150 s: $(tr '\n' ' ' <<<"$left")" >&2; exit 1; }

# Slurm's record of each task: COMPLETED with exit code 0:0.
scontrol --oneliner show job "$job" >"$dir/scontrol.out"
for ((i = 0; i < tasks; i++)); do
  line=$(grep -E "(^| )ArrayTaskId=$i " "$dir/scontrol.out") ||
    { echo "slurm_array_test: task $i of job $job is not in scontrol's record" >&2; exit 1; }
  [[ "$line" == *" JobState=COMPLETED "* && "$line" == *" ExitCode=0:0 "* ]] ||
    { echo "slurm_array_test: task $i: $(grep -oE '(JobState|ExitCode|Reason)=[^ ]*' <<<"$line" | tr '\n' ' ')" >&2; exit 1; }
  [[ "$(cat "$dir/task_$i.rc" 2>/dev/null)" == 0 ]] ||
    { echo "slurm_array_test: task $i: tgboa exited '$(cat "$dir/task_$i.rc" 2>/dev/null)'" >&2; exit 1; }
done

# Each task's worlds.json against the direct run's: its seed, and every
# field but the latencies (wall-clock, so never equal between two runs).
python3 - "$dir" "$tasks" <<'PY'
import json, sys

root, tasks = sys.argv[1], int(sys.argv[2])

def deterministic(v):
    if isinstance(v, dict):
        return {k: deterministic(x) for k, x in v.items() if k != "latency_us"}
    if isinstance(v, list):
        return [deterministic(x) for x in v]
    return v

bad = 0
for i in range(tasks):
    with open(f"{root}/task_{i}/worlds.json") as f:
        slurm = json.load(f)
    with open(f"{root}/direct_{i}/worlds.json") as f:
        direct = json.load(f)
    seeds = [fl["seed"] for fl in slurm["flights"]]
    if seeds != [100 + i]:
        print(f"slurm_array_test: task {i} flew seeds {seeds}, not [{100 + i}]", file=sys.stderr)
        bad += 1
    a, b = deterministic(slurm), deterministic(direct)
    if a != b:
        diff = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        print(f"slurm_array_test: task {i} differs from the direct run in {diff}", file=sys.stderr)
        bad += 1
    else:
        fl = a["flights"][0]["flight"]
        print(f"task {i}: seed {100 + i}, {fl['end']}, equal to the direct run")
sys.exit(1 if bad else 0)
PY

ok=1
echo "slurm_array_test: $tasks tasks of job $job completed, each equal to its direct run"
