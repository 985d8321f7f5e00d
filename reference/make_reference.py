#!/usr/bin/env python3
"""Reference curves with uncertainties (issue 18): reference/<case>.csv.

    python3 reference/make_reference.py --list [--sets paper,alt] [--geoms layers]
    python3 reference/make_reference.py --case paper-layers-xy [--jamfe build/jamfe]
            [--work build/reference] [--out reference] [--assemble-only]
    python3 reference/make_reference.py --table [--out reference]

(`make -f reference/reference.mk reference` runs every selected case, one
make target each, so `make -jN` runs N cases at once; reference/README.md.)

A case is a parameter set, a cell and one mode with the sign of its strain:
  <set>-layers-<mode>[-tens|-comp]            e.g. paper-layers-xy, alt-layers-yy-comp
  <set>-<square|staggered>-R<r>-<mode>[-...]  e.g. paper-square-R0.5-xy
Shear modes run to +0.01 only (the cells are mirror-symmetric, so a shear
curve is odd: s(-g) = -s(g)); normal modes run to +0.01 (-tens) and -0.01
(-comp). Every run writes 20 equally spaced points.

For a case the script runs build/jamfe

  base         the library's defaults, meshes 2, 4, 8 elements per t;
  normal-exact --normal exact    (augmented Lagrangian instead of the penalty)
  slip-half    --slip-tol 0.00025 (half the default elastic slip)
  newton-full  --newton full     (a factorisation at every iteration)

(the variants on the meshes of VARIANT_MESHES below), and per output point
and stress component ds_ij:

  * Richardson extrapolation of the base runs f2, f4, f8 when the observed
    order p = log2((f4 - f2) / (f8 - f4)) is supported: monotone convergence
    ((f4 - f2)(f8 - f4) > 0, |f8 - f4| < |f4 - f2|) and P_MIN <= p <= P_MAX.
    Value f8 + (f8 - f4) / (2^p - 1), discretisation uncertainty
    1.25 |f8 - f4| / (2^p - 1) (Roache's grid convergence index, safety 1.25).
  * Converged (|f4 - f2| and |f8 - f4| below the round-off floor): f8, u = |f8 - f4|.
  * Fast (|f8 - f4| 2^P_MAX < |f4 - f2|, monotone or not: mesh 2 is outside
    the asymptotic range): f8, u = 3 |f8 - f4| (the largest of the point and
    its two neighbours).
  * Otherwise the finest mesh f8 with u = max(3 |f8 - f4|, |f4 - f2|)
    (the GCI's safety 3 for an unknown order).
  * The settings spread: per variant the same estimate from its own meshes
    when it has all three (extrapolated against extrapolated), else its
    finest mesh against the base run on that mesh; the largest over the
    variants.
  * u_ij = discretisation + spread.

Runs are cached in WORK/<case>/<run>.csv (with .err and .meta: command, exit
status, wall and CPU time); --assemble-only rebuilds the CSV from the cache.
A run is stopped after --timeout seconds (default 1800; its rows are kept).
Python 3 standard library only.
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import time

COMP = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]
NORMAL = ("xx", "yy", "zz")
SETS = {
    # the paper's parameters (Table 1: E 2 GPa, nu 0.42, p 101 kPa, mu 0.6)
    "paper": {"E": 2e9, "nu": 0.42, "p": 101e3, "mu": 0.6},
    # a softer, more compressible membrane at a lower vacuum and friction:
    # p/E five times the paper's, so the pre-stress and the geometric
    # nonlinearity weigh more, and mu p is a quarter of the paper's
    "alt": {"E": 200e6, "nu": 0.3, "p": 50e3, "mu": 0.3},
}
MESHES = (2, 4, 8)
STRAIN = 0.01
POINTS = 20
P_MIN, P_MAX = 0.5, 4.0
VARIANTS = [("normal-exact", ["--normal", "exact"]),
            ("slip-half", ["--slip-tol", "0.00025"]),
            ("newton-full", ["--newton", "full"])]
# meshes each variant runs on, per cell kind. The exact normal law runs on
# all three meshes of the layers, so that the penalty's compliance (order h)
# is compared after both extrapolations; the slip tolerance only matters
# where the layers slide and is compared at mesh 4; mesh 8 with --newton
# full took 353 s for one layers mode (20 s with kept factorisations). The
# fibres follow the same plan (a variant on mesh 4 alone, compared with the
# base run on mesh 4, counted the penalty's whole compliance at mesh 4 on
# top of the extrapolation that removes it: 3.9 % of the square R = 0
# compressive stress instead of about 1 %).
VARIANT_MESHES = {
    "layers": {"normal-exact": (2, 4, 8), "slip-half": (4,), "newton-full": (4,)},
    "fibres": {"normal-exact": (2, 4, 8), "slip-half": (4,), "newton-full": (4,)},
}
GEOMS = ["layers", "square-R0", "square-R0.5", "square-R1",
         "staggered-R0", "staggered-R0.5", "staggered-R1"]


def modes_of(geom):
    """The independent modes of a cell, each with its strain sign(s)."""
    if geom == "layers":  # stacked in y, isotropic in x-z: zz = xx, zx = xz, zy = xy, yz = yx
        modes = ["xx", "yy", "xy", "yx", "xz"]
    else:  # the square array's extra symmetries are not used: all nine
        modes = COMP
    out = []
    for m in modes:
        if m in NORMAL:
            out += [m + "-tens", m + "-comp"]
        else:
            out.append(m)
    return out


def all_cases(sets, geoms):
    return ["%s-%s-%s" % (s, g, m) for s in sets for g in geoms for m in modes_of(g)]


def parse_case(case):
    m = re.match(r"^(paper|alt)-(layers|square-R[0-9.]+|staggered-R[0-9.]+)-([xyz]{2})(-tens|-comp)?$", case)
    if not m:
        raise SystemExit("make_reference: unknown case %r (see --list)" % case)
    pset, geom, mode, sign = m.group(1), m.group(2), m.group(3), m.group(4) or ""
    if (mode in NORMAL) != bool(sign):
        raise SystemExit("make_reference: %r: normal modes take -tens or -comp, shear modes neither" % case)
    if geom == "layers":
        gargs, kind = ["--geometry", "layers"], "layers"
    else:
        g, r = geom.split("-R")
        gargs, kind = ["--geometry", g, "--R", r], "fibres"
    strain = -STRAIN if sign == "-comp" else STRAIN
    par = SETS[pset]
    margs = ["--E", repr(par["E"]), "--nu", repr(par["nu"]), "--p", repr(par["p"]), "--mu", repr(par["mu"])]
    return {"case": case, "set": pset, "geom": geom, "mode": mode, "strain": strain, "kind": kind,
            "args": gargs + margs + ["--mode", mode, "--strain", repr(strain), "--points", str(POINTS)],
            "par": par}


# ------------------------------------------------------------------ runs
def read_jamfe_csv(path):
    """{point index: (Fd, [9 ds])} and the metadata lines of a jamfe CSV."""
    rows, meta = {}, []
    if not os.path.exists(path):
        return rows, meta
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                meta.append(line[1:].strip())
                continue
            w = line.strip().split(",")
            if len(w) < 11 or w[0] == "mode":
                continue
            fd = float(w[1])
            k = int(round(abs(fd) / STRAIN * POINTS))
            rows[k] = (fd, [float(x) for x in w[2:11]])
    return rows, meta


def run(jamfe, workdir, name, args, log, timeout):
    """Run jamfe once (cached): WORK/name.csv, .err, .meta."""
    csv, err, meta = [os.path.join(workdir, name + e) for e in (".csv", ".err", ".meta")]
    if os.path.exists(meta):
        with open(meta) as f:
            info = dict(line.rstrip("\n").split(" ", 1) for line in f if " " in line)
        return info
    cmd = [jamfe] + args + ["--quiet"]
    t0 = time.time()
    r0 = os.times()
    with open(csv + ".tmp", "w") as fo, open(err, "w") as fe:
        p = subprocess.Popen(cmd, stdout=fo, stderr=fe, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            rc = "timeout"
    r1 = os.times()
    wall = time.time() - t0
    cpu = (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system)
    os.replace(csv + ".tmp", csv)
    info = {"command": " ".join(["jamfe"] + args), "exit": str(rc), "wall": "%.1f" % wall, "cpu": "%.1f" % cpu}
    with open(meta, "w") as f:
        for k, v in info.items():
            f.write("%s %s\n" % (k, v))
    log("  %-22s exit %s, %.1f s (CPU %.1f s)" % (name, rc, wall, cpu))
    return info


# ------------------------------------------------------------------ estimates
def scale_of(comp, par):
    return par["E"] if comp in NORMAL else par["mu"] * par["p"]


def floor_of(comp, par):
    """Round-off floor: differences below it count as converged."""
    return 1e-10 * par["E"] if comp in NORMAL else 1e-8 * par["mu"] * par["p"]


def extrapolate(f2, f4, f8, floor, d2_near=None):
    """(value, u_disc, kind, p) at one point and component. d2_near: the
    largest |f8 - f4| at this point and its neighbours on the curve."""
    d1, d2 = f4 - f2, f8 - f4
    if d2_near is None:
        d2_near = abs(d2)
    if abs(d1) <= floor and abs(d2) <= floor:
        return f8, abs(d2), "converged", None
    p = None
    if d1 != 0 and d2 != 0 and d1 * d2 > 0 and abs(d2) < abs(d1):
        p = math.log(abs(d1) / abs(d2)) / math.log(2.0)
        if P_MIN <= p <= P_MAX:
            c = d2 / (2.0 ** p - 1.0)
            return f8 + c, 1.25 * abs(c), "richardson", p
    if abs(d2) * 2.0 ** P_MAX < abs(d1):
        # meshes 4 and 8 agree far better than any supported order predicts
        # from mesh 2 (monotone or not): mesh 2 is outside the asymptotic
        # range; the 4-8 difference, at this point and its neighbours (a
        # crossing at one point is no evidence), with the safety factor 3
        return f8, 3.0 * max(abs(d2), d2_near), "fast", p
    return f8, max(3.0 * abs(d2), abs(d1)), "finest", p


def assemble(c, workdir, outdir, runs_info, jamfe_version, log):
    par, mode = c["par"], c["mode"]
    base = {m: read_jamfe_csv(os.path.join(workdir, "base-m%d.csv" % m))[0] for m in MESHES}
    keys = sorted(set.intersection(*[set(base[m]) for m in MESHES]))
    var = {}
    for vname, _ in VARIANTS:
        vm = VARIANT_MESHES[c["kind"]][vname]
        var[vname] = {m: read_jamfe_csv(os.path.join(workdir, "%s-m%d.csv" % (vname, m)))[0] for m in vm}
    rows = []
    stats = {q: {"richardson": 0, "converged": 0, "fast": 0, "finest": 0, "p": []} for q in COMP}
    spread_missing = {v: 0 for v, _ in VARIANTS}
    spread_partial = {v: 0 for v, _ in VARIANTS}
    worst = {q: (0.0, None) for q in COMP}  # largest u / scale and where
    d2 = [[abs(base[8][k][1][qi] - base[4][k][1][qi]) for k in keys] for qi in range(9)]
    for ki, k in enumerate(keys):
        fd = base[MESHES[-1]][k][0]
        row = [fd]
        for qi, q in enumerate(COMP):
            fl = floor_of(q, par)
            f2, f4, f8 = (base[m][k][1][qi] for m in MESHES)
            near = max(d2[qi][max(0, ki - 1):ki + 2])
            val, ud, kind, p = extrapolate(f2, f4, f8, fl, near)
            st = stats[q]
            st[kind] += 1
            if kind == "richardson":
                st["p"].append(p)
            spread = 0.0
            for vname, _ in VARIANTS:
                vr = var[vname]
                have = [m for m in sorted(vr) if k in vr[m]]
                if not have:
                    spread_missing[vname] += 1 if qi == 0 else 0
                    continue
                if tuple(have) == MESHES:
                    vv = extrapolate(*(vr[m][k][1][qi] for m in MESHES), fl)[0]
                    spread = max(spread, abs(vv - val))
                else:
                    # one mesh (by design, or the variant's other runs
                    # stopped before this point): against the base run there
                    if len(have) < len(vr):
                        spread_partial[vname] += 1 if qi == 0 else 0
                    m = max(have)
                    spread = max(spread, abs(vr[m][k][1][qi] - base[m][k][1][qi]))
            u = ud + spread
            if u / scale_of(q, par) > worst[q][0]:
                worst[q] = (u / scale_of(q, par), fd)
            row += [val, u]
        rows.append(row)
    # observed orders, whole curve: the norms of the mesh-to-mesh differences
    glob = {}
    for qi, q in enumerate(COMP):
        n1 = math.sqrt(sum((base[4][k][1][qi] - base[2][k][1][qi]) ** 2 for k in keys))
        n2 = math.sqrt(sum((base[8][k][1][qi] - base[4][k][1][qi]) ** 2 for k in keys))
        glob[q] = math.log(n1 / n2) / math.log(2.0) if n1 > 0 and n2 > 0 else None
    path = os.path.join(outdir, c["case"] + ".csv")
    tmp = path + ".tmp"
    reached = {m: (max(base[m]) * STRAIN / POINTS if base[m] else 0.0) for m in MESHES}
    with open(tmp, "w") as f:
        w = f.write
        w("# jamfe-reference 1\n")
        w("# case %s\n" % c["case"])
        w("# jamfe %s\n" % jamfe_version)
        w("# geometry %s mode %s strain %g points %d (F^d_ij - delta_ij of the mode; ds = s - s^C, "
          "the change from the end of Step C, nominal stress in the units of E)\n"
          % (c["geom"], mode, c["strain"], POINTS))
        w("# E %r nu %r p %r mu %r\n" % (par["E"], par["nu"], par["p"], par["mu"]))
        w("# meshes %s (elements per t)\n" % " ".join(str(m) for m in MESHES))
        for name, info in runs_info:
            w("# run %s: %s (exit %s, wall %s s, CPU %s s)\n" % (name, info["command"], info["exit"],
                                                                 info["wall"], info["cpu"]))
        w("# reached F^d: %s\n" % ", ".join("mesh %d %g" % (m, reached[m]) for m in MESHES))
        for vname, n in spread_missing.items():
            if n:
                w("# variant %s: missing at %d of %d points (no spread there)\n" % (vname, n, len(keys)))
        for vname, n in spread_partial.items():
            if n:
                w("# variant %s: a run stopped early; at %d of %d points compared on the finest mesh that "
                  "reached them, against the base run on that mesh\n" % (vname, n, len(keys)))
        w("# estimate: Richardson where the observed order is in [%g, %g] with monotone convergence, "
          "u = 1.25 |f8 - f4| / (2^p - 1); converged (both differences below the round-off floor): f8, "
          "u = |f8 - f4|; fast (|f8 - f4| 2^%g < |f4 - f2|): f8, u = 3 |f8 - f4| (the largest at the point and "
          "its neighbours); else finest: f8, u = max(3 |f8 - f4|, |f4 - f2|); "
          "plus the largest spread over the variants %s\n" % (P_MIN, P_MAX, P_MAX, ", ".join(v for v, _ in VARIANTS)))
        for q in COMP:
            st = stats[q]
            ps = sorted(st["p"])
            prange = ("p %.2f..%.2f (median %.2f)" % (ps[0], ps[-1], ps[len(ps) // 2])) if ps else "p -"
            g = ("%.2f" % glob[q]) if glob[q] is not None else "-"
            w("# order ds_%s: whole curve %s; points: richardson %d (%s), converged %d, fast %d, finest %d; "
              "largest u %.3g %s at F^d %s\n"
              % (q, g, st["richardson"], prange, st["converged"], st["fast"], st["finest"], worst[q][0],
                 "E" if q in NORMAL else "mu p", ("%g" % worst[q][1]) if worst[q][1] is not None else "-"))
        w("Fd," + ",".join("ds_%s,u_%s" % (q, q) for q in COMP) + "\n")
        for row in rows:
            w(",".join("%.17g" % x for x in row) + "\n")
    os.replace(tmp, path)
    log("%s: %d points, written to %s" % (c["case"], len(rows), path))
    return path


def jamfe_version(jamfe):
    """'0.1.0 (binary sha256 ..., built ..., tree at git ...)': the binary is
    a copy made at the start of `make reference`, so the tree's commit is
    only where it was run, not necessarily what it was built from."""
    import datetime
    import hashlib
    try:
        v = subprocess.run([jamfe, "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        v = "?"
    v = re.sub(r"^jamfe ", "", v)
    try:
        with open(jamfe, "rb") as f:
            sha = hashlib.sha256(f.read()).hexdigest()[:16]
        built = datetime.datetime.utcfromtimestamp(os.path.getmtime(jamfe)).strftime("%Y-%m-%d %H:%M UTC")
    except OSError:
        sha, built = "?", "?"
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        rev = subprocess.run(["git", "-C", here, "describe", "--always", "--dirty"], capture_output=True,
                             text=True).stdout.strip()
    except OSError:
        rev = ""
    return "%s (binary sha256 %s, copied %s; work tree at git %s)" % (v, sha, built, rev or "?")


def do_case(a):
    c = parse_case(a.case)
    workdir = os.path.join(a.work, c["case"])
    os.makedirs(workdir, exist_ok=True)
    os.makedirs(a.out, exist_ok=True)
    log = (lambda s: None) if a.quiet else (lambda s: print(s, flush=True))
    jamfe = os.path.abspath(a.jamfe)
    vfile = os.path.join(workdir, "version")
    if not a.assemble_only:
        if not os.access(jamfe, os.X_OK):
            raise SystemExit("make_reference: %s is not an executable (make build/jamfe)" % jamfe)
        with open(vfile, "w") as f:
            f.write(jamfe_version(jamfe) + "\n")
    version = open(vfile).read().strip() if os.path.exists(vfile) else "?"
    t0 = time.time()
    log("%s: runs in %s" % (c["case"], workdir))
    plan = [("base-m%d" % m, c["args"] + ["--mesh", str(m)]) for m in MESHES]
    for vname, vargs in VARIANTS:
        for m in VARIANT_MESHES[c["kind"]][vname]:
            plan.append(("%s-m%d" % (vname, m), c["args"] + ["--mesh", str(m)] + vargs))
    infos = []
    for name, args in plan:
        if a.assemble_only:
            mp = os.path.join(workdir, name + ".meta")
            if not os.path.exists(mp):
                raise SystemExit("make_reference: %s: no cached run %s" % (c["case"], mp))
            with open(mp) as f:
                info = dict(line.rstrip("\n").split(" ", 1) for line in f if " " in line)
        else:
            info = run(jamfe, workdir, name, args, log, a.timeout)
        infos.append((name, info))
    if any(read_jamfe_csv(os.path.join(workdir, "base-m%d.csv" % m))[0] == {} for m in MESHES):
        raise SystemExit("make_reference: %s: a base run wrote no rows (see %s/*.err)" % (c["case"], workdir))
    assemble(c, workdir, a.out, infos, version, log)
    log("%s: %.1f s" % (c["case"], time.time() - t0))


# ------------------------------------------------------------------ the README table
def table(a):
    """One markdown row per case found in OUT: how converged, run time."""
    print("| case | points | reached F^d (mesh 2 / 4 / 8) | ds_ij of the mode: points Richardson / converged / "
          "fast / finest; whole-curve order | its largest u | its u / \\|ds\\| at the last point | largest u, "
          "other shear columns | largest u, other normal columns | CPU s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in sorted(os.listdir(a.out)):
        if not name.endswith(".csv"):
            continue
        case = name[:-4]
        try:
            c = parse_case(case)
        except SystemExit:
            continue
        meta, rows = [], []
        with open(os.path.join(a.out, name)) as f:
            for line in f:
                if line.startswith("#"):
                    meta.append(line[1:].strip())
                elif not line.startswith("Fd"):
                    rows.append([float(x) for x in line.split(",")])
        par = c["par"]
        cpu = sum(float(m) for m in re.findall(r"CPU ([0-9.]+) s\)", "\n".join(meta)))
        reached = next((l.split(": ", 1)[1] for l in meta if l.startswith("reached")), "-")
        reached = " / ".join(x.split()[-1] for x in reached.split(", "))
        mline = next((l for l in meta if l.startswith("order ds_%s:" % c["mode"])), "")
        mm = re.search(r"whole curve (\S+); points: richardson (\d+) \((.*)\), converged (\d+), fast (\d+), "
                       r"finest (\d+)", mline)
        conv = ("%s / %s / %s / %s; %s" % (mm.group(2), mm.group(4), mm.group(5), mm.group(6), mm.group(1))
                if mm else "-")
        mi = COMP.index(c["mode"])

        def worst(qs):
            best = (0.0, "", 0.0)
            for q in qs:
                qi = COMP.index(q)
                for r in rows:
                    v = r[2 + 2 * qi] / scale_of(q, par)
                    if v >= best[0]:
                        best = (v, q, r[0])
            return best
        wm = worst([c["mode"]])
        unit = "E" if c["mode"] in NORMAL else "mu p"
        last = rows[-1] if rows else None
        rel = ("%.2g" % (last[2 + 2 * mi] / abs(last[1 + 2 * mi]))) if last and last[1 + 2 * mi] != 0 else "-"
        ws = worst([q for q in COMP if q not in NORMAL and q != c["mode"]])
        wn = worst([q for q in NORMAL if q != c["mode"]])
        print("| %s | %d | %s | %s | %.2g %s (F^d %g) | %s | %.2g mu p (ds_%s) | %.2g E (ds_%s) | %.0f |"
              % (case, len(rows), reached, conv, wm[0], unit, wm[2], rel, ws[0], ws[1], wn[0], wn[1], cpu))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case")
    ap.add_argument("--list", action="store_true", help="print the case names (for make)")
    ap.add_argument("--table", action="store_true", help="the convergence table of the CSVs in --out")
    ap.add_argument("--sets", default="paper,alt")
    ap.add_argument("--geoms", default=",".join(GEOMS), help="comma-separated, e.g. layers,square-R0")
    ap.add_argument("--jamfe", default=os.path.join(root, "build", "jamfe"))
    ap.add_argument("--work", default=os.path.join(root, "build", "reference"))
    ap.add_argument("--out", default=here)
    ap.add_argument("--assemble-only", action="store_true", help="rebuild the CSV from the cached runs")
    ap.add_argument("--timeout", type=float, default=1800, help="seconds per jamfe run before it is stopped")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    if a.list:
        sets = [s for s in a.sets.split(",") if s]
        geoms = [g for g in a.geoms.split(",") if g]
        for s in sets:
            if s not in SETS:
                raise SystemExit("make_reference: unknown set %r (paper, alt)" % s)
        for g in geoms:
            if g not in GEOMS:
                raise SystemExit("make_reference: unknown cell %r (%s)" % (g, ", ".join(GEOMS)))
        print(" ".join(all_cases(sets, geoms)))
    elif a.table:
        table(a)
    elif a.case:
        do_case(a)
    else:
        ap.error("give --case, --list or --table")


if __name__ == "__main__":
    main()
