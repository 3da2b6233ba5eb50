#!/usr/bin/env python3
"""Writes the albedo texture of scenes/lamp.toml: an 8-bit sRGB PNG of a parquet floor (two
woods in a checker of planks, with a faint grain), for `albedo_texture` (docs/scene-format.md
"Albedo textures"). Standard library only. Developer tool: the PNG is committed under
scenes/textures/."""
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_stress_textures import write_png  # noqa: E402


def png_rgb8(path, w, h, f):
    """An 8-bit RGB PNG of f(s, t) -> (r, g, b) in [0, 1] (sRGB-encoded values), s right, t down."""
    raw = b""
    for y in range(h):
        raw += b"\x00"
        for x in range(w):
            c = f((x + 0.5) / w, (y + 0.5) / h)
            raw += bytes(int(round(max(0.0, min(1.0, v)) * 255)) for v in c)
    write_png(path, w, h, 8, 2, raw)


def parquet(s, t):
    """4 × 4 squares of planks, alternately along s and along t, light oak and walnut."""
    i, j = int(s * 4), int(t * 4)
    along_s = (i + j) % 2 == 0
    u, v = (s * 4) % 1.0, (t * 4) % 1.0
    plank = int((v if along_s else u) * 4)
    grain = 0.08 * math.sin(2 * math.pi * (3 * (u if along_s else v) + 0.37 * plank)) ** 2
    seam = 0.5 if min((v if along_s else u) * 4 % 1.0, 1 - (v if along_s else u) * 4 % 1.0) < 0.07 else 1.0
    base = (0.78, 0.60, 0.40) if along_s else (0.42, 0.27, 0.17)
    return tuple(c * (1.0 - grain) * seam for c in base)


if __name__ == "__main__":
    out = Path(__file__).resolve().parent.parent / "scenes" / "textures" / "parquet.png"
    png_rgb8(out, 256, 256, parquet)
    print(f"wrote {out}")
