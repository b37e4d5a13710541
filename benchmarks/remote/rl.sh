# Source after setup.sh: issue 24's target run on one GPU. brax PPO grasp-and-lift (dexfactory rl
# train, CONFIG default dexfactory/rl/configs/gpu-30min.yaml) of HAND (allegro) on the power and
# precision types (TYPES: Feix ids, default every power and precision type) of the grasp job JOB
# (default .bench/qs: a copy of runs/quickstart carried here, git-ignored), for TRAIN_S seconds of
# training in all (default 1800, compiles included), over as many calls as that takes: each call
# trains at most LIMIT seconds (default 540), then stops the run (SIGINT; the newest checkpoint
# stays; a process still there 30 s later is killed: on a CPU one was, after its "interrupted"),
# and the next call resumes it from $RUN (default /tmp/rl-run; the machine must still be the same
# warm one). The call after the budget is spent evaluates the newest checkpoint: EVAL_N
# episodes per type (default 20) in sim (MJX, the run's randomisation) and on the stand-in
# (profile REALITY, default 'default'). Every call copies metrics.jsonl, curve.png (the learning
# curve), run.json and, once evaluated, evaluate.md (the per-type sim vs stand-in table),
# evaluate.json and trials.jsonl to $OUT (default ./remote-out), with the call's log rl-$CALL.log.
# The RL wheels pack.sh puts in .whr are installed first where the image lacks their modules.
CALL=${CALL:-1}; OUT=${OUT:-$PWD/remote-out}; LIMIT=${LIMIT:-540}; TRAIN_S=${TRAIN_S:-1800}
HAND=${HAND:-allegro}; JOB=${JOB:-.bench/qs}; RUN=${RUN:-/tmp/rl-run}; EVAL_N=${EVAL_N:-20}
CONFIG=${CONFIG:-dexfactory/rl/configs/gpu-30min.yaml}; REALITY=${REALITY:-default}
mkdir -p "$OUT" "$RUN"
if [ -d .whr ] && [ ! -e /tmp/site/.rl_ok ]; then
  # a wheel is installed only where none of its top-level modules imports here (the image lacks it)
  missing=$(python3 - <<'PY'
import glob, importlib.util, zipfile
for whl in sorted(glob.glob(".whr/*.whl")):
    tops = {n.split("/")[0].removesuffix(".py") for n in zipfile.ZipFile(whl).namelist()}
    tops = {t for t in tops if not t.endswith((".dist-info", ".data")) and t.isidentifier()}
    if all(importlib.util.find_spec(t) is None for t in tops):
        print(whl)
PY
)
  echo "installing: ${missing:-nothing}"
  [ -z "$missing" ] || python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade \
    --target /tmp/site $missing
  touch /tmp/site/.rl_ok
fi
python3 -c "import jax, brax, flax, mujoco; print(jax.__version__, jax.devices(), brax.__version__, mujoco.__version__)"
TYPES=${TYPES:-$(python3 -c "from dexfactory.taxonomy import parse_types as p; print(','.join(str(t.id) for c in ('power', 'precision') for t in p(c)))")}
used=$(cat "$RUN/train_seconds" 2>/dev/null || echo 0)
left=$((TRAIN_S - used)); [ "$left" -gt "$LIMIT" ] && left=$LIMIT
finished() { python3 -c "
import sys; from dexfactory.rl.config import RLConfig; from dexfactory.rl.train import latest_checkpoint
last = latest_checkpoint('$RUN'); sys.exit(0 if last and last[0] >= RLConfig.from_yaml('$CONFIG').ppo.num_timesteps else 1)"; }
if [ "$left" -gt 60 ] && ! finished; then
  echo "training $left s ($used of $TRAIN_S s used), types $TYPES"
  t0=$(date +%s)
  timeout -s INT -k 30 "$left" python3 -m dexfactory.cli rl train --hand "$HAND" --types "$TYPES" --grasps "$JOB" \
    --config "$CONFIG" --out "$RUN" --log-json > "$OUT/rl-$CALL.log" 2>&1
  echo "rc=$?"
  echo $((used + $(date +%s) - t0)) > "$RUN/train_seconds"
  python3 -c "from dexfactory.rl.train import write_curve; write_curve('$RUN')"  # a stopped run drew none
  tail -c 4000 "$OUT/rl-$CALL.log"
else
  echo "evaluating ($used s of training)"
  python3 -m dexfactory.cli rl evaluate --ckpt "$RUN" --n "$EVAL_N" --profile "$REALITY" --out "$RUN/eval" \
    > "$OUT/rl-$CALL.log" 2>&1
  echo "rc=$?"; tail -c 3000 "$OUT/rl-$CALL.log"
  cp "$RUN"/eval/evaluate.md "$RUN"/eval/evaluate.json "$RUN"/eval/trials.jsonl "$OUT/" 2>/dev/null
  cat "$OUT/evaluate.md" 2>/dev/null
fi
cp "$RUN"/metrics.jsonl "$RUN"/curve.png "$RUN"/run.json "$RUN"/train_seconds "$OUT/" 2>/dev/null
python3 -c "
from dexfactory.rl.train import read_metrics
for ln in read_metrics('$RUN')[-3:]:
    print({k: round(ln[k], 3) for k in ('step', 'time_s', 'sps', 'sum_reward', 'success', 'ejected')})"
