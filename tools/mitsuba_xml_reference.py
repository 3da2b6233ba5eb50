#!/usr/bin/env python3
"""Renders a Mitsuba 3 XML scene with Mitsuba itself: the reference for glint's import of the
same file (a developer tool; the tests never run it).

Usage:  python3 tools/mitsuba_xml_reference.py SCENE.xml OUT.exr [--spp 1024] [--passes 8]
            [--variant scalar_spectral_polarized] [--stokes] [-D name=value ...]

Renders `passes` independent images (seeds 0..passes-1) of `spp` samples each with the scene's
own integrator (its max_depth kept), and writes an EXR with the mean linear sRGB image
(R, G, B) and the per-pixel variance of that mean (var.R, var.G, var.B), so a test can do a
two-sample test per region. With --stokes the integrator is wrapped in Mitsuba's `stokes`
integrator and the EXR also holds the luminance-weighted Stokes vector S0..S3 (Y of each
component's sRGB: 0.2126 R + 0.7152 G + 0.0722 B) and its variance (var.S0..var.S3), in the
frame Mitsuba's stokes integrator uses: x = the image's right, y = up, as glint's.
"""
import argparse, time
import numpy as np
import mitsuba as mi

ap = argparse.ArgumentParser()
ap.add_argument("scene")
ap.add_argument("out")
ap.add_argument("--spp", type=int, default=1024)
ap.add_argument("--passes", type=int, default=8)
ap.add_argument("--variant", default="scalar_spectral_polarized")
ap.add_argument("--stokes", action="store_true")
ap.add_argument("-D", action="append", default=[], metavar="NAME=VALUE")
args = ap.parse_args()

mi.set_variant(args.variant)
defines = dict(d.split("=", 1) for d in args.D)
scene = mi.load_file(args.scene, **defines)
integrator = scene.integrator()
if args.stokes:
    inner = mi.traverse(integrator)
    depth = inner["max_depth"] if "max_depth" in inner else 8
    integrator = mi.load_dict({"type": "stokes", "integrator": {"type": "path", "max_depth": int(depth)}})

LUMA = np.array([0.2126, 0.7152, 0.0722])
images = []
t0 = time.time()
for p in range(args.passes):
    img = np.array(mi.render(scene, integrator=integrator, spp=args.spp, seed=p), dtype=np.float64)
    rgb = img[..., :3]
    layers = [rgb[..., c] for c in range(3)]
    if args.stokes:
        # The stokes integrator's channels follow the sub-integrator's: S0.RGB .. S3.RGB.
        names = ["R", "G", "B"] + list(integrator.aov_names())
        for k in range(4):
            idx = [names.index(f"S{k}.{c}") for c in "RGB"]
            layers.append(img[..., idx] @ LUMA)
    images.append(np.stack(layers, axis=-1))
    print(f"pass {p + 1}/{args.passes}: {time.time() - t0:.1f} s", flush=True)

stack = np.stack(images)
mean = stack.mean(axis=0)
var = stack.var(axis=0, ddof=1) / args.passes
names = ["R", "G", "B"] + (["S0", "S1", "S2", "S3"] if args.stokes else [])
channels = {}
for i, n in enumerate(names):
    channels[n] = mean[..., i].astype(np.float32)
    channels[f"var.{n}"] = var[..., i].astype(np.float32)
order = list(channels)
data = np.stack([channels[n] for n in order], axis=-1)
mi.Bitmap(data, channel_names=order).write(args.out)
print(f"wrote {args.out}: {args.passes} x {args.spp} spp, {time.time() - t0:.1f} s ({args.variant})")
