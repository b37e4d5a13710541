#!/usr/bin/env bash
# One closed loop of the mixing layer on the sim stand-in, CLI commands only (issue 19):
# transfer (ideal + default) -> gaps -> allocate -> the allocation's sessions through
# `dexfactory real collect --plan` and as station trials -> `dexfactory mix` hybrid build ->
# held-out grasps picked by the sim and the hybrid policy, replayed on `default` with a fresh
# reality seed -> gaps after; then benchmarks/mix_loop.py records every gaps table, the QA of the
# collected sessions, each command and its wall time as benchmarks/results/$NAME.json.
#
# Usage: benchmarks/mix_loop.sh JOB_DIR OUT_DIR
#   JOB_DIR  a synthesis job (`dexfactory synth --out JOB_DIR ...`); only read
#   OUT_DIR  where every step writes (transfer/trial dirs, reports, sessions, hybrid)
# Environment (defaults in brackets): BUDGET [16] real demos to allocate, PER_TYPE [10] grasps
# per type before, AFTER_PER_TYPE [10] held-out grasps per type after, HARDWARE [sim_allegro],
# REALITY [default], NAME [mix-loop-cpu] result name, NOTE [] its note, NICE [10].
# FRESH_TYPES [unset]: also synthesise a fresh job of these types (the allocation's, e.g. 2,6,16;
# FRESH_N [60] validated grasps, HAND [allegro], OBJECTS [household], seed 1) and replay its unseen
# grasps picked at random, by sim and by the hybrid policy: where the job has no held-out grasp
# of a gap type left, this is the after-loop measurement.
# A step whose outputs are complete is skipped on a re-run (transfer directories also resume).
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 JOB_DIR OUT_DIR" >&2
  exit 2
fi
JOB=$1
OUT=$2
BUDGET=${BUDGET:-16}
PER_TYPE=${PER_TYPE:-10}
AFTER_PER_TYPE=${AFTER_PER_TYPE:-10}
HARDWARE=${HARDWARE:-sim_allegro}
REALITY=${REALITY:-default}
NAME=${NAME:-mix-loop-cpu}
NOTE=${NOTE:-}
NICE=${NICE:-10}
HERE=$(cd "$(dirname "$0")" && pwd)

if [ ! -d "$JOB" ]; then
  echo "$0: job directory $JOB not found: make one with dexfactory synth --out $JOB" >&2
  exit 2
fi
mkdir -p "$OUT"
LOG=$OUT/loop.log            # step<TAB>seconds<TAB>command, one line per command run

# step NAME CMD...: run CMD (niced) unless $OUT/.done/NAME exists; log its wall time and command.
step() {
  local name=$1
  shift
  mkdir -p "$OUT/.done"
  if [ -e "$OUT/.done/$name" ]; then
    echo "== $name: done before (rm $OUT/.done/$name to rerun)" >&2
    return
  fi
  echo "== $name: $*" >&2
  local t0 t1
  t0=$(date +%s.%N)
  nice -n "$NICE" "$@"
  t1=$(date +%s.%N)
  printf '%s\t%.1f\t%s\n' "$name" "$(echo "$t1 - $t0" | bc)" "$*" >>"$LOG"
  touch "$OUT/.done/$name"
}

# 1. transfer: the same stratified sample of validated grasps on both profiles (seed 0)
for profile in ideal "$REALITY"; do
  step "transfer-$profile" dexfactory transfer --grasps "$JOB" --out "$OUT/$profile" --station sim \
    --hardware "$HARDWARE" --reality "$profile" --per-type "$PER_TYPE" --validated-only --seed 0
  step "gaps-$profile" dexfactory gaps "$OUT/$profile"
done

# 2. allocate the real-demo budget from the default profile's gaps
step allocate dexfactory allocate "$OUT/$REALITY" --out "$OUT/sessions" --budget "$BUDGET"

# 3. each session plan: a `real collect` session on the sim station, and station trials of
#    held-out validated grasps in the plan's (type, category) counts
shopt -s nullglob
plans=("$OUT"/sessions/session-*.plan.json)
if [ ${#plans[@]} -eq 0 ]; then
  echo "$0: dexfactory allocate wrote no session plan in $OUT/sessions (no gap to collect for)" >&2
  exit 1
fi
real_dirs=("$OUT/$REALITY")
for plan in "${plans[@]}"; do
  s=$(basename "$plan" .plan.json)
  step "collect-$s" dexfactory real collect --plan "$plan" --out "$OUT/collect-$s" --robot sim \
    --hardware "$HARDWARE" --reality "$REALITY" --seed 0
  step "plan-$s" dexfactory transfer --grasps "$JOB" --out "$OUT/plan-$s" --station sim --hardware "$HARDWARE" \
    --reality "$REALITY" --plan "$plan" --validated-only --exclude "$OUT/$REALITY" --seed 0
  real_dirs+=("$OUT/plan-$s" "$OUT/collect-$s")
done
trial_dirs=()
for d in "${real_dirs[@]}"; do trial_dirs+=(--trials "$d"); done
real_args=()
for d in "${real_dirs[@]}"; do real_args+=(--real "$d"); done
plan_dirs=("${real_dirs[@]:1}")
step gaps-plan dexfactory gaps "${plan_dirs[@]}" --out "$OUT/plan-report"

# 4. the hybrid build over the job and every real-side directory
step mix dexfactory mix --sim "$JOB" "${real_args[@]}" --recipe hybrid --out "$OUT/hybrid"
step gaps-loop dexfactory gaps "${real_dirs[@]}" --out "$OUT/loop-report" --budget "$BUDGET" --hybrid "$OUT/hybrid"

# 5. after the loop: grasps never replayed, picked by each policy, on a fresh reality draw (seed 1)
excl=()
for d in "${real_dirs[@]}"; do [ -e "$d/trials.jsonl" ] && excl+=(--exclude "$d"); done
for policy in sim hybrid; do
  extra=()
  [ "$policy" = hybrid ] && extra=("${trial_dirs[@]}")
  step "after-$policy" dexfactory transfer --grasps "$JOB" --out "$OUT/after-$policy" --station sim \
    --hardware "$HARDWARE" --reality "$REALITY" --per-type "$AFTER_PER_TYPE" --validated-only \
    "${excl[@]}" --select "$policy" "${extra[@]}" --seed 1
  step "gaps-after-$policy" dexfactory gaps "$OUT/after-$policy"
done

# 5b. optional: unseen grasps of the allocated types from a fresh synthesis job
fresh_stages=()
if [ -n "${FRESH_TYPES:-}" ]; then
  step fresh-synth dexfactory synth --out "$OUT/fresh" --hand "${HAND:-allegro}" --objects "${OBJECTS:-household}" \
    --types "$FRESH_TYPES" --n "${FRESH_N:-60}" --seed 1
  for policy in random sim hybrid; do
    extra=()
    [ "$policy" != random ] && extra=(--select "$policy")
    [ "$policy" = hybrid ] && extra+=("${trial_dirs[@]}")
    step "fresh-$policy" dexfactory transfer --grasps "$OUT/fresh" --out "$OUT/fresh-$policy" --station sim \
      --hardware "$HARDWARE" --reality "$REALITY" --per-type "$AFTER_PER_TYPE" --validated-only "${extra[@]}" --seed 1
    step "gaps-fresh-$policy" dexfactory gaps "$OUT/fresh-$policy"
    fresh_stages+=("fresh-$policy=$OUT/fresh-$policy")
  done
fi

# 6. the result JSON: every gaps table, the collected sessions' QA, commands and wall times
qa=()
for plan in "${plans[@]}"; do
  s=$(basename "$plan" .plan.json)
  qa+=(--qa "collect-$s=$OUT/collect-$s")
done
walls=()
while IFS=$'\t' read -r name sec _; do walls+=(--wall "$name=$sec"); done <"$LOG"
python "$HERE/mix_loop.py" --name "$NAME" --note "$NOTE" --commands "$LOG" "${qa[@]}" "${walls[@]}" \
  "ideal=$OUT/ideal" "$REALITY=$OUT/$REALITY" "plan=$OUT/plan-report" \
  "after-sim=$OUT/after-sim" "after-hybrid=$OUT/after-hybrid" "${fresh_stages[@]}"
