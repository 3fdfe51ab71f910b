#!/usr/bin/env bash
# The local-Slurm test of sharded validation (docs/md-engine.md, "Sharded runs and Slurm"): on a one-node cluster
# (scripts/slurm-local.sh) it submits a tiny plan as a 4-task job array through `validate --slurm --submit`,
# cancels one task mid-run (scancel JOB_TASK) and requeues it (scontrol requeue), waits for the merge job, and
# checks the merged forces.csv, structure CSV and interval logs against a single-process run of the same plan,
# row for row (bitwise: the CSVs print every float in shortest round-trip form).
#
#   bash scripts/slurm-test.sh            # from the repository root, after `cargo build --release`
#
# Bounded to SLURM_TEST_SECONDS (default 300). Skips (exit 0, with a message) only where slurm-wlm and munge
# cannot be installed; any other failure exits 1.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BIN=${GRANCASIMIR_BIN:-$ROOT/target/release/grancasimir}
LIMIT=${SLURM_TEST_SECONDS:-300}
WORK=${SLURM_TEST_DIR:-$(mktemp -d /tmp/gc-slurm-test.XXXXXX)}
START=$(date +%s)

say() { echo "slurm-test: $*" >&2; }
fail() {
    say "FAILED: $*"
    squeue >&2 || true
    exit 1
}
elapsed() { echo $(($(date +%s) - START)); }
check_time() { [ "$(elapsed)" -lt "$LIMIT" ] || fail "over the time limit of $LIMIT s"; }
job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }

[ -x "$BIN" ] || fail "no binary at $BIN (cargo build --release first)"

set +e
bash scripts/slurm-local.sh install
rc=$?
set -e
if [ "$rc" = 3 ]; then
    say "SKIPPED: slurm-wlm and munge cannot be installed on this machine (apt-get failed or not root)"
    exit 0
fi
[ "$rc" = 0 ] || fail "slurm-local.sh install exited $rc"
WAS_RUNNING=0
pgrep -x slurmctld >/dev/null && WAS_RUNNING=1
bash scripts/slurm-local.sh start || fail "the local cluster did not start"
cleanup() {
    if [ "$WAS_RUNNING" = 0 ]; then bash scripts/slurm-local.sh stop || true; fi
}
trap cleanup EXIT

# A pair and an intruder-free point in a box of 60 r (334 disks), 2 replicas each: 4 replicas, one per task;
# 1000 intervals of 25 collisions per disk per replica, a few seconds each, so that a task can be cancelled
# while it runs.
mkdir -p "$WORK"
PLAN=$WORK/plan.toml
cat >"$PLAN" <<'EOF'
pair_phis = [0.3]
structure_phis = [0.3]
triple_phis = []
box_side = 60.0
radius = 4.0
distance = 14.0
tau = 25.0
max_mode = 4
full_intervals = 2000
replicas = 2
seed = 7
checkpoint_minutes = 0.0
EOF
DIR=$WORK/sharded
rm -rf "$DIR" "$WORK/single"
"$BIN" validate --plan "$PLAN" --out "$DIR" --slurm --shards 4 --submit | tee "$WORK/submit.txt"
ARRAY=$(sed -n 's/^array_job_id=//p' "$WORK/submit.txt")
MERGE=$(sed -n 's/^merge_job_id=//p' "$WORK/submit.txt")
[ -n "$ARRAY" ] && [ -n "$MERGE" ] || fail "no job ids in the output of --submit"
say "array job $ARRAY, merge job $MERGE"
squeue

# Cancel task 2 once it has written a checkpoint, then requeue it: it continues from the checkpoint.
TASK=${ARRAY}_2
while :; do
    check_time
    if ls "$DIR"/shards/2/points/*/replica-[0-9].json >/dev/null 2>&1; then break; fi
    state=$(job_state "$TASK")
    case "$state" in
    COMPLETED | FAILED) fail "task $TASK ended ($state) before it could be cancelled; make the plan longer" ;;
    esac
    sleep 0.2
done
say "task $TASK runs and has a checkpoint: scancel $TASK"
scancel "$TASK"
while [ "$(job_state "$TASK")" != CANCELLED ]; do
    check_time
    sleep 0.5
done
squeue
say "scontrol requeue $TASK"
scontrol requeue "$TASK"
# Slurm holds a requeued job back (its begin time about two minutes ahead): let it start now.
scontrol update JobId="$TASK" StartTime=now
requeued=0
while :; do
    check_time
    state=$(job_state "$MERGE")
    case "$state" in
    COMPLETED) break ;;
    FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) fail "merge job $MERGE ended $state" ;;
    esac
    # Slurm (22.05) marks afterok on the whole array as never satisfied once a task was cancelled, even after
    # the task is requeued and completes; a dependency on the tasks one by one is then satisfied.
    if [ "$requeued" = 0 ] && scontrol show job "$MERGE" | grep -q 'Reason=DependencyNeverSatisfied'; then
        all_done=1
        for k in 1 2 3 4; do [ "$(job_state "${ARRAY}_$k")" = COMPLETED ] || all_done=0; done
        if [ "$all_done" = 1 ]; then
            tasks="${ARRAY}_1:${ARRAY}_2:${ARRAY}_3:${ARRAY}_4"
            say "merge job $MERGE: DependencyNeverSatisfied after the cancel; every task has completed since:"
            say "scontrol update JobId=$MERGE Dependency=afterok:$tasks"
            scontrol update JobId="$MERGE" Dependency="afterok:$tasks"
            requeued=1
        fi
    fi
    sleep 1
done
say "merge job $MERGE completed after $(elapsed) s"
grep -q "restart 1" "$DIR/slurm/shard-2.out" || say "note: shard-2.out shows no restart count (Slurm version?)"
grep -q "continuing from its checkpoint" "$DIR/slurm/shard-2.out" ||
    fail "the requeued task did not continue from its checkpoint (see $DIR/slurm/shard-2.out)"

# The same plan in one process.
"$BIN" validate --full --plan "$PLAN" --out "$WORK/single" >/dev/null 2>"$WORK/single.err"
rows() { grep -v '^#' "$1"; }
for f in forces.csv structure-phi0.3.csv; do
    if ! diff <(rows "$WORK/single/$f") <(rows "$DIR/$f") >&2; then fail "$f differs from the single-process run"; fi
done
for label in pair-0.3 bulk-0.3; do
    for k in 0 1; do
        cmp "$WORK/single/points/$label/replica-$k.csv" "$DIR/points/$label/replica-$k.csv" ||
            fail "interval log $label replica $k differs"
    done
done
say "PASSED in $(elapsed) s: the merge of the 4-task array (task 2 cancelled and requeued) equals the single-process run"
rm -rf "$WORK"
