# Source after setup.sh (needs only the wheels): the same synthesis job on the cpu engine over
# the machine's cores, JAX on the CPU too (stage 1), for LIMIT seconds, into /tmp/job-cpu; the
# side-by-side baseline for the MJX-Warp run of run.sh. Result: $OUT/result-cpu-$CALL.json.
N=${N:-100000}; LIMIT=${LIMIT:-240}; CALL=${CALL:-1}; OUT=${OUT:-$PWD/remote-out}
mkdir -p "$OUT"
JAX_PLATFORMS=cpu timeout -s INT -k 60 "$LIMIT" python3 benchmarks/synth.py --engine cpu --n "$N" \
  --job-dir /tmp/job-cpu --progress --out "$OUT/result-cpu-$CALL.json" > "$OUT/full-cpu-$CALL.log" 2>&1
echo "cpu rc=$?"
tail -c 3000 "$OUT/full-cpu-$CALL.log"
