# Source after setup.sh: run, or resume, the synthesis benchmark in /tmp/job for LIMIT seconds,
# then let the chunk in flight finish (SIGINT; killed 45 s later), then re-validate REVALIDATE
# stored grasps (default 240, spread over the types; 0 skips) on the cpu engine, on fresh
# scenes, against their stored MJX labels. Logs, the result JSON, the manifest, the
# re-validation and nvidia-smi samples go to $OUT (default ./remote-out), suffixed with $CALL.
N=${N:-100000}; LIMIT=${LIMIT:-480}; CALL=${CALL:-1}; OUT=${OUT:-$PWD/remote-out}
mkdir -p "$OUT"
python3 -c "import jax, warp, mujoco; print(jax.__version__, jax.devices(), warp.__version__, mujoco.__version__)"
( while sleep 20; do echo "$(date +%T) $(nvidia-smi --query-gpu=memory.used,utilization.gpu --format=csv,noheader)"; done \
  > "$OUT/smi-$CALL.txt" ) &
SMI=$!
timeout -s INT -k 45 "$LIMIT" python3 benchmarks/synth.py --engine mjx --impl warp --n "$N" --job-dir /tmp/job \
  --progress --out "$OUT/result-$CALL.json" > "$OUT/full-$CALL.log" 2>&1
echo "rc=$?"
kill $SMI
echo "warp modules built: $(grep -c '(compiled)' "$OUT/full-$CALL.log"), loaded from cache: $(grep -c '(cached)' "$OUT/full-$CALL.log")"
grep -v "^Module \|^Warp\|^  " "$OUT/full-$CALL.log" | tail -c 9000
cp /tmp/job/manifest.json "$OUT/manifest-$CALL.json" 2>/dev/null
if [ "${REVALIDATE:-240}" -gt 0 ] && [ -e /tmp/job/manifest.json ]; then
  python3 -m dexfactory.cli validate /tmp/job --sample "${REVALIDATE:-240}" --engine cpu --replicas 0 \
    --out "$OUT/revalidate-$CALL.json" 2>&1 | grep -A40 "per grasp type"
fi
