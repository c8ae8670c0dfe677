#!/usr/bin/env bash
# `tgboa demo` tasks as a real Slurm job array (tools/slurm-cluster: a
# one-node cluster of its own under a temporary directory): every task must
# exit 0 in Slurm's own record, write its worlds.json, and fly exactly what
# the same command flies outside Slurm (the direct transport is lock-step and
# deterministic, so everything but the wall-clock latencies must be equal).
# On the same cluster, a sweep as docs/demo.md runs one: its shards as a job
# array (`tgboa demo --sweep ... --shard $SLURM_ARRAY_TASK_ID/N`), the merge
# as a job that depends on it (afterok), and the merged sweep.json must be
# byte-identical to the same sweep flown in one process.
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
# The sweep: one key x 2 values x 2 worlds of 8 m (4 short flights), 2 shards.
shards=2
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
    for f in "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/task_*.out "$dir"/shard_*.out "$dir"/merge.out; do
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

printf 'world:\n  distance_m: 8\n' >"$dir/short.yaml"
sweep=(demo --config "$dir/short.yaml" --sweep world.density_per_100m2=0,5 --worlds 2 --seed 200 --quiet)
timeout 60 "$tgboa" "${sweep[@]}" --no-plots --out "$dir/sweep_direct" >"$dir/sweep_direct.out" 2>&1 ||
  { echo "slurm_array_test: the direct sweep failed: $(tail -n 3 "$dir/sweep_direct.out" | tr '\n' ' ')" >&2; exit 1; }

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

# The sweep's shards and its merge, each recording its exit code as the tasks do.
printf -v sweep_args '%q ' "${sweep[@]}"
cat >"$dir/shard.sh" <<END
#!/usr/bin/env bash
"$tgboa" $sweep_args --shard "\$SLURM_ARRAY_TASK_ID/$shards" --out "$dir/sweep_shards"
rc=\$?
echo "\$rc" >"$dir/shard_\$SLURM_ARRAY_TASK_ID.rc"
exit "\$rc"
END
cat >"$dir/merge.sh" <<END
#!/usr/bin/env bash
"$tgboa" demo-merge --out "$dir/sweep_merged" "$dir"/sweep_shards/sweep-shard-*-of-$shards.json
rc=\$?
echo "\$rc" >"$dir/merge.rc"
exit "\$rc"
END
chmod +x "$dir/shard.sh" "$dir/merge.sh"

# submit NAME SBATCH_ARGS...: prints the job id, or fails with sbatch's words.
submit() {
  local name=$1 id
  shift
  timeout 20 sbatch --parsable "$@" >"$dir/sbatch_$name.out" 2>&1 || true
  id=$(head -n 1 "$dir/sbatch_$name.out" | cut -d';' -f1)
  [[ "$id" =~ ^[0-9]+$ ]] ||
    { echo "slurm_array_test: sbatch ($name): $(tr '\n' ' ' <"$dir/sbatch_$name.out")" >&2; return 1; }
  echo "$id"
}
# --time lets Slurm itself end a task that hangs.
job=$(submit demo --array="0-$((tasks - 1))" --ntasks=1 --cpus-per-task=1 --time=2 \
  --job-name=tgboa-demo --chdir="$dir" --output="$dir/task_%a.out" "$dir/task.sh") || exit 1
sweep_job=$(submit sweep --array="0-$((shards - 1))" --ntasks=1 --cpus-per-task=1 --time=2 \
  --job-name=tgboa-sweep --chdir="$dir" --output="$dir/shard_%a.out" "$dir/shard.sh") || exit 1
# A failed shard cancels the merge rather than leaving it pending for ever.
merge_job=$(submit merge --dependency="afterok:$sweep_job" --kill-on-invalid-dep=yes --ntasks=1 \
  --cpus-per-task=1 --time=2 --job-name=tgboa-sweep-merge --chdir="$dir" --output="$dir/merge.out" \
  "$dir/merge.sh") || exit 1
# Polled, not sbatch --wait: --wait looks only every few seconds, which would
# be a third of this test's time.
left="?"
for ((n = 0; n < 300; n++)); do
  left=$(timeout 5 squeue --noheader --jobs="$job,$sweep_job,$merge_job" --array --format='%K:%T') ||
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

# The sweep: every shard and the merge exited 0, and the merge wrote what
# one process wrote, byte for byte.
for ((i = 0; i < shards; i++)); do
  [[ "$(cat "$dir/shard_$i.rc" 2>/dev/null)" == 0 ]] ||
    { echo "slurm_array_test: sweep shard $i: tgboa exited '$(cat "$dir/shard_$i.rc" 2>/dev/null)'" >&2; exit 1; }
done
[[ "$(cat "$dir/merge.rc" 2>/dev/null)" == 0 ]] ||
  { echo "slurm_array_test: merge job (afterok:$sweep_job): tgboa exited '$(cat "$dir/merge.rc" 2>/dev/null)'" >&2; exit 1; }
cmp "$dir/sweep_direct/sweep.json" "$dir/sweep_merged/sweep.json" >&2 ||
  { echo "slurm_array_test: the merged sweep.json differs from the one-process sweep's" >&2; exit 1; }
[[ -s "$dir/sweep_merged/heatmap-demo.png" ]] || { echo "slurm_array_test: the merge drew no heat map" >&2; exit 1; }

ok=1
echo "slurm_array_test: $tasks tasks of job $job completed, each equal to its direct run"
echo "slurm_array_test: sweep job $sweep_job ($shards shards) merged by job $merge_job (afterok) equals the one-process sweep"
