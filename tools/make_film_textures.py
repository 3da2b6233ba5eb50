#!/usr/bin/env python3
"""Writes the film thickness texture of scenes/films.toml: a 16-bit grayscale PNG, values in
[0, 1] (the scene's `thickness_texture.min`/`max` turn them into a thickness factor, docs/PHYSICS.md
§6.5 [A]). Standard library only. Developer tool: the PNG is committed under scenes/textures/."""
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_stress_textures import png16  # noqa: E402


def soap_film(s, t):
    """A draining vertical soap film: thin (black film) at the top, thickening downward
    (gravity drainage), the isothickness bands bent by swirls (marginal regeneration)."""
    swirl = 0.045 * math.sin(2 * math.pi * (2.0 * s + 1.5 * t)) + 0.025 * math.sin(2 * math.pi * (5.0 * s - 3.0 * t) + 1.3)
    depth = min(1.0, max(0.0, (t + swirl * math.sin(math.pi * t) - 0.08) / 0.92))
    return depth ** 0.8


if __name__ == "__main__":
    out = Path(__file__).resolve().parent.parent / "scenes" / "textures"
    out.mkdir(parents=True, exist_ok=True)
    png16(out / "soap_film.png", 128, 128, soap_film)
