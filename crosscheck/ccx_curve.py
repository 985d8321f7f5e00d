#!/usr/bin/env python3
"""CalculiX's stress curve of an exported jamfe deck as a CSV for jamfe-compare.

usage: ccx_curve.py DECK.inp DECK.dat MODE OUT.csv

Reads the deck's header (V0, F^h, the dependent-node offsets) and the .dat
file as compare.py does, and writes one row per Step 3 increment:

    Fd,ds_xx,ds_xy,...,ds_zz

with Fd = F^d_ij - delta_ij of the mode (from CalculiX's own virtual-node
displacements) and ds = s - s^C, s^C the stress CalculiX reaches at the end
of its Step 2 (jamfe's Step C), in Pa. A '# sC' line gives that s^C.
Exit 1 when CalculiX did not finish Step 2 or wrote no Step 3 increment.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402

NAMES = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]


def main():
    if len(sys.argv) != 5:
        sys.stderr.write(__doc__)
        return 2
    deck, dat, mode, out = sys.argv[1:]
    info = compare.parse_deck(deck)
    recs = compare.parse_dat(dat, info["virt"])
    times = sorted(recs)
    endC = [t for t in times if t <= 2.0 + 1e-9]
    step3 = [t for t in times if t > 2.0 + 1e-9]
    if not endC or abs(endC[-1] - 2.0) > 1e-6 or not step3:
        sys.stderr.write("ccx_curve: %s: CalculiX did not finish Step 2 or wrote no Step 3 increment\n" % dat)
        return 1
    mi = NAMES.index(mode)
    j = mi % 3
    rC = recs[endC[-1]]
    sC = compare.stress(rC, info["dep"], info["V0"])
    Fh = info["Fh"]
    with open(out, "w") as f:
        f.write("# CalculiX curve of %s (%s), mode %s\n" % (os.path.basename(deck), os.path.basename(dat), mode))
        f.write("# sC %s\n" % " ".join("%.9g" % v for v in sC))
        f.write("Fd," + ",".join("ds_" + n for n in NAMES) + "\n")
        for t in step3:
            r = recs[t]
            P = compare.stress(r, info["dep"], info["V0"])
            fd = (r["H"][mi] - rC["H"][mi]) / Fh[4 * j]
            f.write("%.9g," % fd + ",".join("%.9g" % (P[q] - sC[q]) for q in range(9)) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
