#!/usr/bin/env python3
"""Renders a glint scene file with Mitsuba 3 (a developer tool; the tests never run it).

Usage:  python3 tools/mitsuba_reference.py tests/data/mitsuba_cornell/scene.toml OUT.exr \
            [--spp 1024] [--passes 8] [--variant scalar_spectral_polarized] [--bench]

Reads the same TOML as glint (the subset the comparison scene uses: quads, spheres, boxes with
scale/rotate/translate, Lambertian albedos as constants or tables, emission, dielectric with a
constant IOR, smooth/rough conductors with a named IOR table from src/spectral/data/ior), so both
renderers see one scene. Spectra use glint's convention: named illuminants scaled to Y = 1 with
Y = Σ S ȳ / Σ ȳ over 380-780 nm (trapezoid), computed here from the same CSVs glint embeds.

Writes an EXR with the mean linear sRGB image (R, G, B) over `passes` independent renders and
the per-pixel variance of that mean (var.R, var.G, var.B), so the test can do a two-sample test.
Differences by design: spheres are analytic in Mitsuba and icospheres in glint; the rough gold is
Beckmann microfacets in Mitsuba (alpha chosen below) and Harvey-Shack in glint.
"""
import argparse, csv, math, os, sys, time, tomllib
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "src", "spectral", "data")
GRID = np.arange(380.0, 781.0, 1.0)

def read_csv(path):
    rows = []
    with open(path) as f:
        for r in csv.reader(f):
            try:
                rows.append([float(x) for x in r])
            except ValueError:
                continue
    return np.array(rows)

def trapezoid_weights(n):
    w = np.ones(n); w[0] = w[-1] = 0.5
    return w

CMF = read_csv(os.path.join(DATA, "cie1931_2deg_cmf.csv"))
YBAR = np.interp(GRID, CMF[:, 0], CMF[:, 2])
W = trapezoid_weights(len(GRID))

def unit_luminance(values):
    y = np.sum(W * values * YBAR) / np.sum(W * YBAR)
    return values / y

def spectrum(value):
    """glint spectrum value -> Mitsuba spectrum dict (1 nm irregular, like glint's grid)."""
    if isinstance(value, (int, float)):
        return {"type": "spectrum", "value": float(value)}
    if isinstance(value, str):
        name = value.lower()
        files = {"d65": "cie_d65.csv", "a": "cie_illuminant_a.csv"}
        t = read_csv(os.path.join(DATA, files[name]))
        v = unit_luminance(np.interp(GRID, t[:, 0], t[:, 1]))
    elif "nm" in value:
        v = np.interp(GRID, value["nm"], value["values"])
    else:
        raise SystemExit(f"unsupported spectrum {value!r}")
    return {"type": "spectrum", "value": [(float(l), float(x)) for l, x in zip(GRID, v)]}

def ior_table(name):
    t = read_csv(os.path.join(DATA, "ior", f"{name.lower()}.csv"))
    lam = t[:, 0] * (1000.0 if t[:, 0].max() < 10 else 1.0)
    n = np.interp(GRID, lam, t[:, 1]); k = np.interp(GRID, lam, t[:, 2])
    as_spec = lambda v: {"type": "spectrum", "value": [(float(l), float(x)) for l, x in zip(GRID, v)]}
    return as_spec(n), as_spec(k)

def transform(mi, t, local_scale):
    t = t or {}
    m = mi.ScalarTransform4f()
    tr = t.get("translate", [0, 0, 0]); rot = t.get("rotate", [0, 0, 0]); sc = t.get("scale", 1.0)
    sc = [sc] * 3 if isinstance(sc, (int, float)) else sc
    m = m.translate(tr).rotate([0, 0, 1], rot[2]).rotate([0, 1, 0], rot[1]).rotate([1, 0, 0], rot[0])
    return m.scale([sc[i] * local_scale[i] for i in range(3)])

def bsdf(mat):
    kind = mat["type"]
    if kind == "lambertian":
        return {"type": "diffuse", "reflectance": spectrum(mat.get("albedo", 0.5))}
    if kind == "dielectric":
        return {"type": "dielectric", "int_ior": float(mat["ior"]), "ext_ior": 1.0}
    if kind in ("conductor", "rough_conductor"):
        eta, k = ior_table(mat["ior"])
        if kind == "conductor":
            return {"type": "conductor", "eta": eta, "k": k}
        # Beckmann roughness matched to the Harvey-Shack lobe's rms slope (an approximation:
        # the two models differ in lobe shape and in the specular fraction).
        return {"type": "roughconductor", "distribution": "beckmann", "alpha": ALPHA, "eta": eta, "k": k}
    raise SystemExit(f"material type {kind} not supported by this script")

ALPHA = 0.06

def build(mi, scene_path, spp):
    with open(scene_path, "rb") as f:
        s = tomllib.load(f)
    cam = s["camera"]
    w, h = cam["resolution"]
    d = {"type": "scene",
         "integrator": {"type": "path", "max_depth": s.get("render", {}).get("max_depth", 8) + 1},
         "sensor": {"type": "perspective", "fov": cam["fov"], "fov_axis": "y",
                    "to_world": mi.ScalarTransform4f().look_at(origin=cam["position"], target=cam["look_at"],
                                                               up=cam.get("up", [0, 1, 0])),
                    "film": {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": "box"},
                             "pixel_format": "rgb"},
                    "sampler": {"type": "independent", "sample_count": spp}}}
    mats = {m["name"]: m for m in s.get("material", [])}
    for i, sh in enumerate(s.get("shape", [])):
        m = mats[sh["material"]]
        if sh["type"] == "quad":
            sx, sy = sh["size"]; e = {"type": "rectangle", "to_world": transform(mi, sh.get("transform"), [sx / 2, sy / 2, 1])}
        elif sh["type"] == "sphere":
            r = sh["radius"]; e = {"type": "sphere", "to_world": transform(mi, sh.get("transform"), [r, r, r])}
        elif sh["type"] == "box":
            x, y, z = sh["size"]; e = {"type": "cube", "to_world": transform(mi, sh.get("transform"), [x / 2, y / 2, z / 2])}
        else:
            raise SystemExit(f"shape {sh['type']} not supported by this script")
        e["bsdf"] = bsdf(m)
        if "emission" in m:
            em = m["emission"]
            spec = spectrum(em.get("spectrum", "D65"))
            e["emitter"] = {"type": "area", "radiance": {"type": "spectrum", "value": [(l, v * em.get("scale", 1.0)) for l, v in spec["value"]]}}
        d[f"shape{i}"] = e
    return mi.load_dict(d), w, h

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene"); ap.add_argument("out")
    ap.add_argument("--spp", type=int, default=1024); ap.add_argument("--passes", type=int, default=8)
    ap.add_argument("--variant", default="scalar_spectral_polarized")
    ap.add_argument("--bench", action="store_true", help="time one pass and print samples/s")
    a = ap.parse_args()
    import mitsuba as mi
    mi.set_variant(a.variant)
    scene, w, h = build(mi, a.scene, a.spp)
    if a.bench:
        mi.render(scene, spp=4, seed=999)  # warm-up (JIT for llvm variants)
        t = time.time(); img = np.array(mi.render(scene, spp=a.spp, seed=1000)); dt = time.time() - t
        print(f"{a.variant}: {w}x{h} {a.spp} spp in {dt:.2f} s: {w * h * a.spp / dt / 1e6:.3f} Msamples/s")
        return
    passes = []
    for p in range(a.passes):
        t = time.time()
        passes.append(np.array(mi.render(scene, spp=a.spp, seed=p))[:, :, :3])
        print(f"pass {p}: {time.time() - t:.1f} s", file=sys.stderr)
    stack = np.stack(passes)
    mean = stack.mean(axis=0)
    var_of_mean = stack.var(axis=0, ddof=1) / len(passes)
    data = np.concatenate([mean, var_of_mean], axis=2).astype(np.float32)
    bmp = mi.Bitmap(data, pixel_format=mi.Bitmap.PixelFormat.MultiChannel,
                    channel_names=["R", "G", "B", "var.R", "var.G", "var.B"])
    bmp.write(a.out)
    print(f"wrote {a.out}: {a.passes} x {a.spp} spp, {w}x{h}")

if __name__ == "__main__":
    main()
