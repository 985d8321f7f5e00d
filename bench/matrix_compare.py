#!/usr/bin/env python3
"""Compare the CSV rows of two jamfe runs (bench/matrix.py's determinism check).

    python3 bench/matrix_compare.py REF.csv OTHER.csv [--tol 1e-6]

Reads the CLI's output (the `#` metadata lines, the header
mode,Fd,s_xx,...,s_zz,increments,iterations and one row per point) and
reports

    d = max over rows of  max_j |ds_j - ds_ref,j| / max(max_j |ds_ref,j|, mu p)

(j over the 9 stress columns: each row's error against the size of that
row's stress, the criterion of issue 17; before 2026-12-22 each column was
scaled by its own |ds_ref,j|, which counted the round-off in a component
that vanishes, 0.3 Pa in s_xy beside s_xx = -2.6e7 Pa, against mu p alone:
that stricter figure is reported too, as d_col), with mu p from REF's
metadata line `# E .. nu .. p P mu MU` (0.6 x 101e3 Pa
when that line is missing), the row (its F^d - 1) and column where it is
reached, whether every compared number is bit-identical (the same decimal
text: the CLI prints 17 significant digits, so equal text is equal bits),
and where the rows stop matching (a different row count, or a row whose
F^d differs). Exit status 0 if the rows match and d <= tol, 1 otherwise.

With --mirror, also d for OTHER mirrored: the sign of the components odd
under a reflection x -> -x, y -> -y or z -> -z that leaves the mode's own
component unchanged is flipped, and the smallest d over those reflections
is reported. A run whose rows match the reference only that way took the
mirror image of its branch: a component that vanishes in the symmetric
answer (the transverse shear of a compression, say) got the other sign.
Python 3 standard library only.
"""
import argparse
import re
import sys

STRESS = ["s_xx", "s_xy", "s_xz", "s_yx", "s_yy", "s_yz", "s_zx", "s_zy", "s_zz"]
HEADER = ["mode", "Fd"] + STRESS + ["increments", "iterations"]
MU_P_DEFAULT = 0.6 * 101e3


def read_rows(path):
    """(rows, meta) of a CLI output: rows are lists of strings (13 fields);
    meta holds 'mu', 'p' and 'threads' when the metadata lines give them."""
    rows, meta = [], {}
    try:
        f = open(path, encoding="utf-8", errors="replace")
    except OSError:
        return rows, meta
    with f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("#"):
                m = re.match(r"#\s*E\s+\S+\s+nu\s+\S+\s+p\s+(\S+)\s+mu\s+(\S+)", line)
                if m:
                    meta["p"], meta["mu"] = float(m.group(1)), float(m.group(2))
                m = re.match(r"#\s*BLAS threads\s+(\d+)", line)
                if m:
                    meta["threads"] = int(m.group(1))
                continue
            fields = line.split(",")
            if fields == HEADER or len(fields) != len(HEADER):
                continue  # the header, or a torn last line of a killed run
            try:
                [float(x) for x in fields[1:]]
            except ValueError:
                continue
            rows.append(fields)
    return rows, meta


def mu_p(meta):
    if "mu" in meta and "p" in meta:
        return meta["mu"] * meta["p"]
    return MU_P_DEFAULT


def odd(col, axis):
    """Does stress component col (s_ij) change sign under axis -> -axis?"""
    return (col[2] == axis) != (col[3] == axis)


def mirrored(ref_rows, rows, mup):
    """(d, axis) of the best reflection of rows (see the module text), or
    (None, None) when no reflection leaves the mode's component unchanged."""
    best = (None, None)
    if not rows:
        return best
    own = "s_" + rows[0][0]
    for axis in "xyz":
        if odd(own, axis):
            continue
        flip = [r[:2] + ["%r" % (-float(v)) if odd(col, axis) else v for col, v in zip(STRESS, r[2:11])] + r[11:]
                for r in rows]
        d = compare(ref_rows, flip, mup)["worst"]
        if best[0] is None or d < best[0]:
            best = (d, axis)
    return best


def compare(ref_rows, rows, mup):
    """A dict: worst (d), worst_fd, worst_col, worst_colscale (d_col), bitwise (all compared numbers
    identical), n_ref, n, matched (rows compared), mismatch (text or '')."""
    out = {"worst": 0.0, "worst_fd": "", "worst_col": "", "worst_colscale": 0.0, "bitwise": True,
           "n_ref": len(ref_rows), "n": len(rows), "matched": 0, "mismatch": ""}
    for i, (a, b) in enumerate(zip(ref_rows, rows)):
        fa, fb = float(a[1]), float(b[1])
        if a[0] != b[0] or abs(fa - fb) > 1e-12 * max(abs(fa), 1e-300):
            out["mismatch"] = "row %d: F^d - 1 = %s against %s" % (i + 1, b[1], a[1])
            break
        out["matched"] += 1
        if a[1:11] != b[1:11]:
            out["bitwise"] = False
        scale = max([abs(float(v)) for v in a[2:11]] + [mup])
        for j, col in enumerate(STRESS):
            x, y = float(a[2 + j]), float(b[2 + j])
            d = abs(y - x) / scale
            if d > out["worst"]:
                out["worst"], out["worst_fd"], out["worst_col"] = d, a[1], col
            out["worst_colscale"] = max(out["worst_colscale"], abs(y - x) / max(abs(x), mup))
    if not out["mismatch"] and len(ref_rows) != len(rows):
        out["mismatch"] = "%d rows against %d" % (len(rows), len(ref_rows))
    return out


def compare_files(ref_path, path):
    ref_rows, meta = read_rows(ref_path)
    rows, _ = read_rows(path)
    return compare(ref_rows, rows, mu_p(meta))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("ref")
    ap.add_argument("other")
    ap.add_argument("--tol", type=float, default=1e-6)
    ap.add_argument("--mirror", action="store_true", help="also compare OTHER's mirror images (module text)")
    a = ap.parse_args()
    ref_rows, meta = read_rows(a.ref)
    rows, _ = read_rows(a.other)
    c = compare(ref_rows, rows, mu_p(meta))
    print("rows %d (reference %d), compared %d; mu p = %g" % (c["n"], c["n_ref"], c["matched"], mu_p(meta)))
    print("max |ds - ds_ref| / max(|ds_ref| of the row, mu p) = %.3g%s" % (
        c["worst"], " at F^d - 1 = %s, %s" % (c["worst_fd"], c["worst_col"]) if c["worst_col"] else ""))
    print("(each column against its own |ds_ref| or mu p: %.3g)" % c["worst_colscale"])
    print("bit-identical" if c["bitwise"] and not c["mismatch"] else
          ("not bit-identical" + ("; " + c["mismatch"] if c["mismatch"] else "")))
    ok = not c["mismatch"] and c["worst"] <= a.tol and c["n_ref"] > 0
    print("within %g: %s" % (a.tol, "yes" if ok else "no"))
    if a.mirror:
        d, axis = mirrored(ref_rows, rows, mu_p(meta))
        print("mirrored: no reflection keeps the mode" if d is None else
              "mirrored (%s -> -%s): %.3g%s" % (axis, axis, d, " (a mirror image)" if d <= a.tol else ""))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
