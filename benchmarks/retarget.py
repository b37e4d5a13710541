"""Retargeting benchmark: frames/s and residual (mean / p95, mm) on the scripted operator's stream.

    python benchmarks/retarget.py [--hand leap] [--episodes 12]

Writes benchmarks/results/retarget-<device>.json (device named: CPU model / JAX backend).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import jax
import numpy as np
from device_info import cpu_model, write_result

from dexfactory.real.retarget import Retargeter
from dexfactory.real.teleop import ScriptedOperator
from dexfactory.scene.hands import load_hand

GRASPS = ("medium_wrap", "tip_pinch", "tripod", "lateral_pinch", "power_sphere", "palmar_pinch")




def device_name() -> str:
    d = jax.devices()[0]
    if d.platform != "cpu":
        return f"{d.platform}-{d.device_kind}".replace(" ", "_").lower()
    return f"cpu-{os.cpu_count()}core"


def run(hand_name: str, episodes: int, rate_hz: float = 20.0) -> dict:
    hand = load_hand(hand_name)
    r = Retargeter(hand)
    op = ScriptedOperator(noise_mm=1.0, skill=0.9, fatigue_per_episode=0.02, seed=0)
    r.calibrate(op.open_keypoints(), op.calibration_keypoints())
    r.step(op.open_keypoints())                       # compile outside the timing
    residuals, times = [], []
    for e in range(episodes):
        frames, _ = op.episode(GRASPS[e % len(GRASPS)], np.array([0.0, 0.0, 0.15]), rate_hz=rate_hz)
        r.reset()
        for f in frames:
            t0 = time.perf_counter()
            _, res, _ = r.step(f.keypoints)
            times.append(time.perf_counter() - t0)
            residuals.append(res)
    residuals, times = np.asarray(residuals), np.asarray(times)
    return {"hand": hand_name, "frames": int(len(times)), "episodes": episodes,
            "frames_per_s": float(1.0 / times.mean()), "p95_frame_ms": float(1e3 * np.percentile(times, 95)),
            "residual_mm_mean": float(residuals.mean()), "residual_mm_p95": float(np.percentile(residuals, 95)),
            "residual_mm_max": float(residuals.max()), "frac_steps_over_5mm": float((residuals > 5.0).mean()),
            "iterations": r.config.iterations}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", nargs="+", default=["leap", "allegro"])
    ap.add_argument("--episodes", type=int, default=12)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = ap.parse_args()
    device = device_name()
    result = {"benchmark": "retarget", "device": device, "cpu_model": cpu_model(), "cpu_count": os.cpu_count(),
              "jax_backend": jax.default_backend(), "control_hz_required": 20.0,
              "calibration": "open hand + fist + pinches (ScriptedOperator.calibration_keypoints)",
              "results": [run(h, args.episodes) for h in args.hand],
              "load_average_1min": os.getloadavg()[0]}          # a shared machine slows frames/s
    out = Path(args.out) / f"retarget-{device}.json"
    write_result(result, out)
    print(json.dumps(result, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
