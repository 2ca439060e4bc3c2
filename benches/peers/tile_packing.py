#!/usr/bin/env python3
"""A big packing of the peer benchmark's material without a settle: copies of a settled packing.

Tiles a settled packing of the wall cube [0, L]^3 (a LAMMPS data file from LIGGGHTS
``write_data``, e.g. ``data/settled20k.data``) NX x NY x NZ times into one box and writes the
result as a LAMMPS data file that LIGGGHTS (``decks/in.liggghts`` with ``-var Lx/Ly/Lz``) and
pavegrid's runner (``benches/peer_runner.rs``, which reads ``box=`` from the title line) both read,
so the two codes run the very same packing. 5 x 5 x 2 copies of the 20k packing = 1,000,000 balls.

    python3 benches/peers/tile_packing.py benches/peers/data/settled20k.data \\
        benches/peers/data/tiled1m.data --length 0.467087742 --tile 5 5 2

Where the copies go:

* along x and y, copy (i, j) is shifted by (i L, j L): the copies' side walls coincide and are
  dropped, so a grain that leaned on a side wall now leans on the grains of the next copy (the
  wall overlaps, up to ~0.05 mm, become grain-grain overlaps of up to their sum);
* along z, copy k is shifted by k H, H = max(z + r) - min(z - r), the height of the settled
  packing (below L: the packing does not fill its cube): the lowest grain of a copy touches the
  level of the highest grain of the copy below, so the copies start without overlaps and without
  the cube's empty top between them;
* the walls are the six planes of the whole box [0, NX L] x [0, NY L] x [0, (NZ - 1) H + L].

Atoms keep their type, diameter, density, image flags and velocities (the source's text, not
re-rounded); positions are the source's plus the shift. Copy c (c = i + NX (j + NY k)) gives atom
id c * max_id + id, and the copies are written one after the other, each in the source's atom order
(LIGGGHTS keeps the file order until its first atom sort, so each copy is as local in memory as the
source; pavegrid reorders balls along a Morton curve at its first rebuild anyway).

The file (~250 MB for 1M balls) is made on demand, not committed: ``benches/peers/data/`` is
git-ignored (``compare.py --sizes 1m`` makes it from ``settled20k.data``). Only the standard
library is used.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path


@dataclass
class Packing:
    """The atoms of a data file: per atom the split Atoms line and its Velocities text."""

    atoms: list[list[str]]  # id type diameter density x y z [ix iy iz]
    vels: dict[int, str]  # id -> "vx vy vz wx wy wz" as written
    source: Path


def read_packing(path: Path) -> Packing:
    atoms: list[list[str]] = []
    vels: dict[int, str] = {}
    declared = None
    sec = "header"
    with path.open() as f:
        f.readline()  # title
        for raw in f:
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            if line[0].isalpha():
                sec = {"Atoms": "atoms", "Velocities": "vels"}.get(line.split()[0], "other")
                continue
            w = line.split()
            if sec == "header" and len(w) == 2 and w[1] == "atoms":
                declared = int(w[0])
            elif sec == "atoms":
                if len(w) < 7:
                    raise SystemExit(f"{path}: Atoms line `{line}`: expected id type diameter density x y z")
                atoms.append(w)
            elif sec == "vels":
                vels[int(w[0])] = " ".join(w[1:7])
    if not atoms:
        raise SystemExit(f"{path}: no Atoms section")
    if declared is not None and declared != len(atoms):
        raise SystemExit(f"{path}: header declares {declared} atoms, the Atoms section has {len(atoms)}")
    return Packing(atoms, vels, path)


def packing_height(p: Packing) -> float:
    """max(z + r) - min(z - r) over the atoms."""
    top = max(float(a[6]) + 0.5 * float(a[2]) for a in p.atoms)
    bottom = min(float(a[6]) - 0.5 * float(a[2]) for a in p.atoms)
    return top - bottom


def tiled_box(length: float, height: float, tile: tuple[int, int, int]) -> tuple[float, float, float]:
    nx, ny, nz = tile
    return (nx * length, ny * length, (nz - 1) * height + length)


def write_tiled(p: Packing, out: Path, length: float, tile: tuple[int, int, int]) -> tuple[float, float, float]:
    """Writes the tiled packing to `out` (through a temporary file); returns the box."""
    nx, ny, nz = tile
    if min(tile) < 1:
        raise SystemExit(f"--tile {nx} {ny} {nz}: every count must be >= 1")
    height = packing_height(p)
    if not 0.0 < height <= length * (1 + 1e-9) + 1e-3:
        raise SystemExit(f"the packing's height {height} does not fit its cube side {length}")
    box = tiled_box(length, height, tile)
    for a in p.atoms:
        x = [float(a[4]), float(a[5]), float(a[6])]
        if any(not (0.0 <= c <= length) for c in x):
            raise SystemExit(f"atom {a[0]} at {x} lies outside the cube [0, {length}]^3")
    max_id = max(int(a[0]) for a in p.atoms)
    ncopies = nx * ny * nz
    n = ncopies * len(p.atoms)
    margin = 1e-3  # as gen_packing.py: the simulation box a little larger than the wall box
    tmp = out.with_name(out.name + ".tmp")
    with tmp.open("w") as f:
        f.write(
            f"LAMMPS data file: {p.source.name} tiled "
            f"{nx}x{ny}x{nz} by tile_packing.py box={box[0]!r},{box[1]!r},{box[2]!r} "
            f"L={length!r} H={height!r}\n\n"
        )
        f.write(f"{n} atoms\n2 atom types\n\n")
        for lo, hi in zip("xyz", box):
            f.write(f"{-margin!r} {hi + margin!r} {lo}lo {lo}hi\n")
        f.write("\nAtoms\n\n")
        for k in range(nz):
            for j in range(ny):
                for i in range(nx):
                    c = i + nx * (j + ny * k)
                    ox, oy, oz = i * length, j * length, k * height
                    base = c * max_id
                    f.writelines(
                        f"{base + int(a[0])} {a[1]} {a[2]} {a[3]} {float(a[4]) + ox!r} "
                        f"{float(a[5]) + oy!r} {float(a[6]) + oz!r}{' ' if len(a) > 7 else ''}"
                        f"{' '.join(a[7:10])}\n"
                        for a in p.atoms
                    )
        if p.vels:
            f.write("\nVelocities\n\n")
            for c in range(ncopies):
                base = c * max_id
                f.writelines(f"{base + int(a[0])} {p.vels[int(a[0])]}\n" for a in p.atoms if int(a[0]) in p.vels)
    tmp.replace(out)
    return box


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("source", type=Path, help="settled packing of the cube [0, L]^3 (LAMMPS data file)")
    ap.add_argument("out", type=Path, help="the tiled data file to write")
    ap.add_argument("--length", type=float, required=True, help="the source's wall cube side L (m)")
    ap.add_argument("--tile", type=int, nargs=3, metavar=("NX", "NY", "NZ"), default=(5, 5, 2))
    a = ap.parse_args(argv)
    p = read_packing(a.source)
    box = write_tiled(p, a.out, a.length, tuple(a.tile))
    n = len(p.atoms) * a.tile[0] * a.tile[1] * a.tile[2]
    print(f"TILED {a.out} N={n} box={box[0]!r},{box[1]!r},{box[2]!r} H={packing_height(p)!r}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
