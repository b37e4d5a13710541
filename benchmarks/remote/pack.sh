#!/usr/bin/env bash
# Pack what a GPU machine without network needs to run benchmarks/synth.py on MJX-Warp, into
# git-ignored folders at the repository root, in pieces that fit 64 MiB transfers:
#   .whl/  CPython 3.12 wheels the CUDA image lacks (mujoco-core, mujoco-mjx, trimesh, pydantic, py-spy)
#   .wx/   warp-lang's files without warp-clang.so (Warp's CPU compiler; CUDA kernels compile
#          through NVRTC inside warp.so) and its examples: one tar.xz (83 MB for 1.20.1, the
#          wheel is 150 MB) split in 34 MB parts
#   .wk/   MJX-Warp's CUDA kernels built ahead of time (dexfactory build-warp-kernels)
#   .whr/  what `dexfactory rl` (brax PPO, its learning curve, the stand-in evaluation) imports
#          beyond .whl and the image's JAX, optax and orbax: brax and the wheels it and matplotlib
#          import, at this venv's versions (27 MB; benchmarks/remote/rl.sh installs those whose
#          modules the image lacks)
# Usage (repository root, with the project's venv active): bash benchmarks/remote/pack.sh
# (RL_ONLY=1: only .whr)
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
MUJOCO=${MUJOCO:-$(python -c "import mujoco; print(mujoco.__version__)")}
WARP=${WARP:-$(python -c "import warp; print(warp.__version__)")}
exclude=$(git rev-parse --git-path info/exclude)  # .git/info/exclude (a worktree's is its repository's)
mkdir -p "$(dirname "$exclude")"
for d in .whl .wx .wk .whr; do grep -qx "/$d/" "$exclude" 2>/dev/null || echo "/$d/" >> "$exclude"; done
plat=(--platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 --platform manylinux_2_27_x86_64
      --platform manylinux_2_28_x86_64 --platform manylinux_2_34_x86_64)
get() { python -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp "${plat[@]}" "$@"; }
# brax 0.14.2's PPO imports flax, ml_collections, jaxopt, etils and absl; flax msgpack; orbax
# humanize and simplejson; train.write_curve matplotlib (contourpy ... six); pinned to this venv
rl=(brax flax ml-collections jaxopt etils absl-py msgpack humanize simplejson matplotlib contourpy cycler kiwisolver
    fonttools pyparsing python-dateutil pillow six)
rm -rf .whr && mkdir -p .whr
get -d .whr $(for p in "${rl[@]}"; do echo "$p==$(python -c "import importlib.metadata as m; print(m.version('$p'))")"; done)
du -sh .whr
[ -n "${RL_ONLY:-}" ] && exit 0
rm -rf .whl .wx .wk && mkdir -p .whl .wx .wk
get -d .whl "mujoco-core==$MUJOCO" "mujoco-mjx==$MUJOCO" trimesh pydantic pydantic-core annotated-types typing-inspection
# py-spy: run.sh samples the job with it when PYSPY=1 (a static binary; any manylinux tag)
python -m pip download -q --no-deps --only-binary=:all: -d .whl --platform manylinux_2_5_x86_64 --platform manylinux1_x86_64 py-spy
tmp=$(mktemp -d)
get -d "$tmp" "warp-lang==$WARP"
(cd "$tmp" && mkdir x && cd x && unzip -q ../warp_lang-*.whl && rm -rf warp/bin/warp-clang.so warp/examples warp/tests \
  && tar cf - . | xz -6 -T0 > ../warp.tar.xz)
split -b 34000000 -d "$tmp/warp.tar.xz" .wx/part
ls .wx/part[0-9]* | wc -l > .wx/parts  # setup.sh waits for all of them
dexfactory build-warp-kernels --arch "${ARCH:-90}" --cache-dir "$tmp/kernels"
tar czf .wk/warpcache.tgz -C "$tmp/kernels" .
echo "$WARP" > .wk/warp-version
rm -rf "$tmp"
du -sh .whl .wx .wk; echo "warp parts: $(cat .wx/parts)"
