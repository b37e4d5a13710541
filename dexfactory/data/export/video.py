"""MP4 encoding with PyAV (FFmpeg inside the wheel), shared by the LeRobot exporter and episode videos."""

from __future__ import annotations

from collections.abc import Iterable
from fractions import Fraction
from pathlib import Path

import numpy as np

from dexfactory.errors import DataError

DEFAULT_CODEC = "libx264"  # H.264 decodes everywhere (torchcodec, PyAV, browsers); AV1 encodes slowly on a CPU


def encode_mp4(frames: Iterable[np.ndarray], path: str | Path, fps: int, *, codec: str = DEFAULT_CODEC,
               gop: int = 2, crf: int = 18, pix_fmt: str = "yuv420p") -> dict:
    """Encode RGB frames (H, W, 3) uint8 to an MP4, frame i at time i / fps exactly.

    Args:
        frames: the frames, all of one size; H and W must be even for ``yuv420p``.
        path: the MP4 to write (parent created).
        fps: frames per second (whole number).
        codec: an FFmpeg encoder name in PyAV's build.
        gop: keyframe interval; small keeps frame-accurate seeking cheap (LeRobot uses 2).
        crf: constant rate factor (lower = closer to the source).
        pix_fmt: the stored pixel format.

    Returns:
        LeRobot-style video info: ``video.height``, ``video.width``, ``video.codec``,
        ``video.pix_fmt``, ``video.fps``, ``video.channels``, ``video.is_depth_map``, ``has_audio``,
        plus ``frames`` (the count written).
    """
    import av  # noqa: PLC0415  (optional extra)

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = 0
    with av.open(str(path), mode="w") as container:
        stream = None
        for frame in frames:
            frame = np.ascontiguousarray(frame, dtype=np.uint8)
            if stream is None:
                h, w = frame.shape[:2]
                if frame.ndim != 3 or frame.shape[2] != 3:
                    raise DataError(f"{path}: video frames must be (H, W, 3) RGB, got {frame.shape}")
                if pix_fmt == "yuv420p" and (h % 2 or w % 2):
                    raise DataError(f"{path}: frame size {w}x{h} must be even for {pix_fmt} video; "
                                    "render the cameras at even sizes")
                stream = container.add_stream(codec, rate=fps)
                stream.width, stream.height, stream.pix_fmt = w, h, pix_fmt
                stream.time_base = Fraction(1, fps)
                stream.codec_context.gop_size = gop
                if codec in ("libx264", "libx265"):
                    stream.options = {"crf": str(crf), "preset": "veryfast", "bf": "0"}
            elif frame.shape != (stream.height, stream.width, 3):
                raise DataError(f"{path}: frame {n} is {frame.shape}, the first was ({stream.height}, {stream.width}, 3)")
            vf = av.VideoFrame.from_ndarray(frame, format="rgb24")
            vf.pts = n
            vf.time_base = Fraction(1, fps)
            for packet in stream.encode(vf):
                container.mux(packet)
            n += 1
        if stream is None:
            raise DataError(f"{path}: no frames to encode")
        for packet in stream.encode():
            container.mux(packet)
    return {"video.height": stream.height, "video.width": stream.width, "video.codec": _canonical(codec),
            "video.pix_fmt": pix_fmt, "video.is_depth_map": False, "video.fps": int(fps), "video.channels": 3,
            "has_audio": False, "frames": n}


def _canonical(codec: str) -> str:
    return {"libx264": "h264", "libx265": "hevc", "libsvtav1": "av1", "libaom-av1": "av1"}.get(codec, codec)


def read_mp4(path: str | Path) -> np.ndarray:
    """Decode every frame of an MP4 to (N, H, W, 3) uint8 RGB."""
    import av  # noqa: PLC0415

    with av.open(str(path)) as container:
        return np.stack([f.to_ndarray(format="rgb24") for f in container.decode(video=0)])
