# Source after setup.sh: run, or resume, the synthesis benchmark in /tmp/job for LIMIT seconds,
# then let the chunk in flight finish (SIGINT; killed 45 s later), then re-validate REVALIDATE
# stored grasps (default 240, spread over the types; 0 skips) on the cpu engine, on fresh
# scenes, with the full protocol (every push its whole 2 s), against their stored MJX labels. Logs, the result JSON, the manifest, the
# re-validation and nvidia-smi samples go to $OUT (default ./remote-out), suffixed with $CALL.
N=${N:-100000}; LIMIT=${LIMIT:-480}; CALL=${CALL:-1}; OUT=${OUT:-$PWD/remote-out}
mkdir -p "$OUT"
python3 -c "import jax, warp, mujoco; print(jax.__version__, jax.devices(), warp.__version__, mujoco.__version__)"
( while sleep 20; do echo "$(date +%T) $(nvidia-smi --query-gpu=memory.used,utilization.gpu --format=csv,noheader)"; done \
  > "$OUT/smi-$CALL.txt" ) &
SMI=$!
# PYSPY=1: sample the job's Python stacks (idle ones too: time waiting on the device shows)
# into $OUT/pyspy-$CALL.txt (collapsed stacks, for benchmarks/remote/pyspy_summary.py). py-spy
# is the parent, so timeout's SIGINT reaches only the job, which stops after its chunk.
SPY=(); if [ -n "${PYSPY:-}" ] && command -v py-spy >/dev/null; then
  SPY=(py-spy record --subprocesses --idle --rate "${PYSPY_RATE:-20}" --format raw -o "$OUT/pyspy-$CALL.txt" --); fi
# BATCH_CANDIDATES: SynthConfig.batch_candidates (unset: the mjx sizing's); JOB: the job dir.
VB=(); [ -n "${BATCH_CANDIDATES:-}" ] && VB=(--batch-candidates "$BATCH_CANDIDATES")
JOB=${JOB:-/tmp/job}
"${SPY[@]}" timeout -s INT -k 45 "$LIMIT" python3 benchmarks/synth.py --engine mjx --impl warp --n "$N" "${VB[@]}" \
  --job-dir "$JOB" --progress --out "$OUT/result-$CALL.json" > "$OUT/full-$CALL.log" 2>&1
echo "rc=$?"
kill $SMI
echo "warp modules built: $(grep -c '(compiled)' "$OUT/full-$CALL.log"), loaded from cache: $(grep -c '(cached)' "$OUT/full-$CALL.log")"
grep -v "^Module \|^Warp\|^  " "$OUT/full-$CALL.log" | tail -c 9000
cp "$JOB/manifest.json" "$OUT/manifest-$CALL.json" 2>/dev/null
if [ "${REVALIDATE:-240}" -gt 0 ] && [ -e "$JOB/manifest.json" ]; then
  python3 -m dexfactory.cli validate "$JOB" --sample "${REVALIDATE:-240}" --engine cpu --replicas 0 --full-protocol \
    --out "$OUT/revalidate-$CALL.json" 2>&1 | grep -A40 "per grasp type"
fi
