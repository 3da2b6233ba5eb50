#!/usr/bin/env python3
"""Side-by-side crops for docs/denoising.md: raw 4 spp | denoised 4 spp | raw 64 spp | reference,
one row per [[region]]-sized crop (the whole image when the EXR is small), tone-mapped with the
sRGB curve. Usage: denoise_crops.py LOW.exr HIGH.exr REF.exr OUT.png [X0,Y0,X1,Y1] (LOW with --denoise;
the crop as fractions of the image, default all of it).
Needs python3 with numpy and OpenEXR."""
import struct, sys, zlib
import numpy as np
import OpenEXR, Imath

def rgb(path, prefix=""):
    f = OpenEXR.InputFile(path)
    dw = f.header()["dataWindow"]
    w, h = dw.max.x + 1, dw.max.y + 1
    pt = Imath.PixelType(Imath.PixelType.FLOAT)
    return np.stack([np.frombuffer(f.channel(prefix + c, pt), dtype=np.float32).reshape(h, w) for c in "RGB"], -1)

def srgb(x):
    x = np.clip(x, 0.0, 1.0)
    return (np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055) * 255 + 0.5).astype(np.uint8)

def write_png(path, a):
    h, w, _ = a.shape
    raw = b"".join(b"\x00" + a[y].tobytes() for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))

low, high, ref, out = sys.argv[1:5]
images = [rgb(low), rgb(low, "denoised."), rgb(high), rgb(ref)]
if len(sys.argv) > 5:
    x0, y0, x1, y1 = (float(v) for v in sys.argv[5].split(","))
    h, w = images[0].shape[:2]
    images = [i[int(y0 * h):int(y1 * h), int(x0 * w):int(x1 * w)] for i in images]
gap = np.full((images[0].shape[0], 4, 3), 255, np.uint8)
row = np.concatenate(sum(([srgb(i), gap] for i in images), [])[:-1], 1)
write_png(out, row)
print(f"wrote {out}: raw 4 spp | denoised 4 spp | raw 64 spp | reference")
