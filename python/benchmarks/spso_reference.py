#!/usr/bin/env python3
"""Costs of SPSO's benchmark computed by the authors' own MATLAB code, in GNU
Octave, for quadplan's test of its port (tests/spso_cost.rs).

Phung and Ha's SPSO (Applied Soft Computing 107:107376, 2021) publishes its
UAV problem as MATLAB files: CreateModel.m, SphericalToCart.m, MyCost.m and
DistP2S.m (https://github.com/duongpm/SPSO). This script runs those files
unchanged on Christmas Island's DEM (maps/sites/terrain/ChrismasTerrain.tif)
and writes, for seeded decision vectors, the path nodes SphericalToCart gives
and the cost MyCost gives, to a CSV that the Rust test compares against.

Octave's imread cannot read the float32 TIFF, so the raster is read here
(its strips, little-endian float32 rows from the top) and handed to the
authors' CreateModel through an `imread` stand-in that returns it as
`single`, as MATLAB's imread does; `PlotModel` is stubbed out.

  python3 python/benchmarks/spso_reference.py --reference DIR \\
      [--out tests/fixtures/spso_reference.csv] [--count 200] [--seed 1]

DIR holds the authors' .m files. Needs `octave-cli` (Debian: apt-get install
octave). Run by hand; CI runs only the Rust test against the committed CSV.
"""

import argparse
import os
import struct
import subprocess
import sys
import tempfile

DEM = os.path.join(os.path.dirname(__file__), "..", "..", "maps", "sites", "terrain", "ChrismasTerrain.tif")


def tiff_float32_rows(path):
    """(width, height, raw little-endian float32 bytes, rows from the top) of
    an uncompressed one-band float32 TIFF."""
    data = open(path, "rb").read()
    if data[:4] != b"II*\x00":
        sys.exit(f"{path}: not a little-endian TIFF")
    (ifd,) = struct.unpack_from("<I", data, 4)
    (count,) = struct.unpack_from("<H", data, ifd)
    tags = {}
    for k in range(count):
        tag, typ, n, value = struct.unpack_from("<HHII", data, ifd + 2 + 12 * k)
        if typ == 3 and n == 1:
            value &= 0xFFFF
        tags[tag] = (typ, n, value)

    def values(tag):
        typ, n, value = tags[tag]
        if n == 1:
            return [value]
        fmt = "<" + ("H" if typ == 3 else "I") * n
        return list(struct.unpack_from(fmt, data, value))

    width, height = values(256)[0], values(257)[0]
    if values(258)[0] != 32 or values(339)[0] != 3 or values(259)[0] != 1:
        sys.exit(f"{path}: not uncompressed float32")
    raw = b"".join(data[o : o + c] for o, c in zip(values(273), values(279)))
    if len(raw) != 4 * width * height:
        sys.exit(f"{path}: {len(raw)} bytes of samples for {width} x {height}")
    return width, height, raw


DRIVER = r"""
addpath('%(reference)s');
addpath('%(stubs)s');   # in front: imread and PlotModel below shadow MATLAB's
model = CreateModel();
n = model.n;
rmax = 2*norm(model.start - model.end)/n;
AngleRange = pi/4;
dirVector = model.end - model.start;
phi0 = atan2(dirVector(2), dirVector(1));
rand('twister', %(seed)d);
fid = fopen('%(out)s', 'w');
fprintf(fid, 'cost');
for k = 1:n, fprintf(fid, ',r%%d,psi%%d,phi%%d', k, k, k); end
for k = 1:n, fprintf(fid, ',x%%d,y%%d,z%%d', k, k, k); end
fprintf(fid, '\n');
for row = 1:%(count)d
  if mod(row, 2) == 1
    # Anywhere in the box.
    r = rmax*rand(1, n); psi = AngleRange*(2*rand(1, n) - 1); phi = phi0 + AngleRange*(2*rand(1, n) - 1);
  else
    # Level-ish and steady in heading: paths that miss the threats now and then.
    r = rmax*(0.45 + 0.1*rand(1, n)); psi = 0.05*(2*rand(1, n) - 1);
    phi = (phi0 + AngleRange*(2*rand() - 1)) + 0.05*(2*rand(1, n) - 1);
  end
  sol.r = r; sol.psi = psi; sol.phi = phi;
  pos = SphericalToCart(sol, model);
  cost = MyCost(pos, model);
  fprintf(fid, '%%.17g', cost);
  for k = 1:n, fprintf(fid, ',%%.17g,%%.17g,%%.17g', r(k), psi(k), phi(k)); end
  for k = 1:n, fprintf(fid, ',%%.17g,%%.17g,%%.17g', pos.x(k), pos.y(k), pos.z(k)); end
  fprintf(fid, '\n');
end
fclose(fid);
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reference", required=True, help="folder of the authors' .m files")
    ap.add_argument("--out", default="tests/fixtures/spso_reference.csv")
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    for name in ("CreateModel.m", "SphericalToCart.m", "MyCost.m", "DistP2S.m"):
        if not os.path.exists(os.path.join(args.reference, name)):
            sys.exit(f"{args.reference}: no {name}")
    width, height, raw = tiff_float32_rows(DEM)
    with tempfile.TemporaryDirectory() as tmp:
        stubs = os.path.join(tmp, "stubs")
        os.makedirs(stubs)
        with open(os.path.join(stubs, "dem.f32"), "wb") as f:
            f.write(raw)
        with open(os.path.join(stubs, "imread.m"), "w") as f:
            f.write(
                "function H = imread(~)\n"
                f"  fid = fopen('{stubs}/dem.f32', 'r', 'ieee-le');\n"
                f"  H = fread(fid, [{width}, {height}], 'single=>single')';\n"
                "  fclose(fid);\nend\n"
            )
        with open(os.path.join(stubs, "PlotModel.m"), "w") as f:
            f.write("function PlotModel(~)\nend\n")
        out = os.path.abspath(args.out)
        os.makedirs(os.path.dirname(out), exist_ok=True)
        script = DRIVER % {
            "reference": os.path.abspath(args.reference),
            "stubs": stubs,
            "seed": args.seed,
            "count": args.count,
            "out": out,
        }
        subprocess.run(["octave-cli", "--no-gui", "--quiet", "--eval", script], check=True)
    rows = open(out).read().splitlines()[1:]
    finite = sum(1 for r in rows if r.split(",")[0] not in ("Inf", "inf"))
    print(f"wrote {out}: {len(rows)} vectors, {finite} with a finite cost")


if __name__ == "__main__":
    main()
