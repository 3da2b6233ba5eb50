#!/usr/bin/env python3
"""Writes the Δn (stress) textures of scenes/bike-parts.toml: 16-bit grayscale PNGs, values in
[0, 1] (the scene's `dn_texture.scale` turns them into Δn). Standard library only.
Developer tool: the PNGs are committed under scenes/textures/."""
import math
import struct
import zlib
from pathlib import Path


def write_png(path, w, h, depth, colour_type, raw):
    """A PNG of filtered scanlines `raw` (each row a 0 filter byte, then its samples), bit depth
    `depth`, colour type `colour_type` (0 grey, 2 RGB)."""

    def chunk(t, d):
        c = struct.pack(">I", len(d)) + t + d
        return c + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, colour_type, 0, 0, 0))
    data += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    Path(path).write_bytes(data)


def png16(path, w, h, f):
    """A 16-bit grey PNG of f(s, t) in [0, 1], s right, t down."""
    raw = b""
    for y in range(h):
        raw += b"\x00"
        for x in range(w):
            v = max(0.0, min(1.0, f((x + 0.5) / w, (y + 0.5) / h)))
            raw += struct.pack(">H", int(round(v * 65535)))
    write_png(path, w, h, 16, 0, raw)


def reflector(s, t):
    """Reflector disc with a pressed-in mounting post: hoop stress ~ (r0/r)² (Lamé), plus a
    weak moulding residue rising toward the rim."""
    r = math.hypot(s - 0.5, t - 0.5) / 0.5
    return 0.9 * min(1.0, (0.12 / max(r, 1e-3)) ** 2) + 0.25 * r * r


def lever(s, t):
    """Brake lever (a bent beam): bending stress linear in the distance from the neutral axis,
    growing toward the clamped end (s = 0)."""
    return abs(t - 0.5) * 2.0 * (1.0 - 0.7 * s)


if __name__ == "__main__":
    out = Path(__file__).resolve().parent.parent / "scenes" / "textures"
    out.mkdir(parents=True, exist_ok=True)
    png16(out / "reflector_stress.png", 96, 96, reflector)
    png16(out / "lever_stress.png", 128, 32, lever)
