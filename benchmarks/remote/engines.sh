# Source after setup.sh: the engines benchmark on MJX-Warp at B worlds (default 4096) for the
# bundled tennis-ball examples (a sphere: primitive collisions) and, from the quick-start job
# carried in .bench/qs (git-ignored; a copy of runs/quickstart), the tennis-ball and
# water-bottle (a convex mesh: GJK/EPA) grasps (ENGINES_SHORT=1: the examples and the bottle).
# Results go to $OUT/engines-<label>.json.
# ENGINES (default mjx-warp) and BATCHES (engines.py --batch-sizes, default $B) widen the run,
# e.g. ENGINES=cpu,mjx-warp BATCHES='cpu=4096,16384;mjx-warp=4096,16384,65536'.
B=${B:-4096}; ENGINES=${ENGINES:-mjx-warp}; BATCHES=${BATCHES:-$B}; OUT=${OUT:-$PWD/remote-out}; mkdir -p "$OUT"
run_one() {  # label, grasp source, object
  python3 benchmarks/engines.py --engines "$ENGINES" --batch-sizes "$BATCHES" --repeats 1 --grasps "$2" --object "$3" \
    --out "$OUT/engines-$1.json" 2>&1 | grep -v "^Module \|^Warp\|^  "
}
run_one examples-tennis_ball examples tennis_ball
[ -n "${ENGINES_SHORT:-}" ] || run_one quickstart-tennis_ball .bench/qs tennis_ball
run_one quickstart-water_bottle .bench/qs water_bottle
