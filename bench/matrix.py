#!/usr/bin/env python3
"""The convergence matrix (issue 17, "One answer per problem").

    make matrix [JOBS=1] [TIMEOUT=900] [QUICK=1] [ONLY=regex] [OUT=bench/matrix]
    make matrix DETERMINISM=1 [...]        (the determinism check, mesh 4 runs)

or directly (from the repository root, after `make build/jamfe`):

    python3 bench/matrix.py [--jobs N] [--timeout S] [--quick] [--only REGEX] [--cli-args '...'] ...

Runs build/jamfe over every combination of geometry (layers; square and
staggered at R = 0, 0.5, 1), mode (the 9, to +0.01; the normal modes and
the layers' shear modes also to -0.01), friction (penalty, exact) and mesh
(2, 4; 8 for square and staggered R = 0, 0.5 in the shear modes), and
writes OUT.md (header, summary with the failing runs first, the full table)
and OUT.csv (the same rows, with `#` header lines). Step C runs once per
(geometry, R, friction, mesh) with `--out DIR` and every mode starts from
its DIR/stepC.state (`--restart`). Each run is identified by a key
geometry:R:mode:strain:friction:mesh, e.g. `square:0.5:xy:0.01:exact:4`,
`layers:-:yy:-0.01:penalty:2`; ONLY is a regular expression searched in it
(`ONLY=staggered`, `ONLY=':0.5:(xy|yx):'`, `ONLY=':8$'`).

The binary is copied into the work directory (build/matrix-work/NAME/) at
the start, so a rebuild of build/jamfe while the matrix runs does not mix
two versions; the per-run CSV and stderr stay there. --commit REV (make
COMMIT=REV) builds it from `git archive REV` there instead: the committed
sources, whatever the work tree holds. OUT.md and OUT.csv are rewritten
every minute while the matrix runs and on SIGINT/SIGTERM (the running CLI
processes are killed, unfinished runs are rows "not run"), so an
interrupted matrix still leaves its table.

--determinism: for every selected mesh 4 run, the reference (as in the
matrix: from the Step C state, --newton keep, --threads 1) against four
variants run directly (Step C included): the same options (restart vs.
direct: bit-identical expected), --newton full, --threads 2, and the
LAPACK-only build (--lapack BINARY, `make UMFPACK=0`); compared by
bench/matrix_compare.py; writes OUT-determinism.md and .csv.

Python 3 standard library only.
"""
import argparse
import concurrent.futures as cf
import csv
import datetime
import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matrix_compare  # noqa: E402

MODES = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]
NORMAL = ("xx", "yy", "zz")
GEOMETRIES = [("layers", "-"), ("square", "0"), ("square", "0.5"), ("square", "1"),
              ("staggered", "0"), ("staggered", "0.5"), ("staggered", "1")]
FRICTIONS = ["penalty", "exact"]
STEPC_STRAIN = "1e-6"  # the one throw-away point of the Step C run
TOL = 1e-6
CLI_ARGS = []  # --cli-args: more CLI options for every run (Step C and modes), e.g. --line-search on
STOP = threading.Event()  # set on SIGINT/SIGTERM: the running CLI processes are killed
PROGRESS = re.compile(r"^\s+([xyz]{2})\s+F\^d - 1 = \S+\s+(\d+) increments\s+(\d+) iterations\s+(\d+) cutbacks")
COLUMNS = ["geometry", "R", "mode", "strain", "friction", "mesh", "Fd", "reached", "exit", "increments",
           "iterations", "cutbacks", "wall_s", "cpu_s", "start", "message"]
STEPC_COLUMNS = ["setup", "exit", "increments", "iterations", "sC_xx", "wall_s", "cpu_s", "restart", "message"]


class Run:
    def __init__(self, geometry, R, mode, strain, friction, mesh):
        self.geometry, self.R, self.mode, self.strain = geometry, R, mode, strain
        self.friction, self.mesh = friction, mesh
        self.key = "%s:%s:%s:%s:%s:%d" % (geometry, R, mode, strain, friction, mesh)
        self.setup = "%s:%s:%s:%d" % (geometry, R, friction, mesh)
        self.name = self.key.replace(":", "_")

    def model_args(self):
        a = ["--geometry", self.geometry]
        if self.R != "-":
            a += ["--R", self.R]
        return a + ["--friction", self.friction, "--mesh", str(self.mesh)] + CLI_ARGS

    def mode_args(self):
        return ["--mode", self.mode, "--strain", self.strain, "--points", "20"]


def matrix():
    runs = []
    for geometry, R in GEOMETRIES:
        for mode in MODES:
            shear = mode not in NORMAL
            strains = ["0.01"]
            if not shear or geometry == "layers":
                strains.append("-0.01")
            for strain in strains:
                for friction in FRICTIONS:
                    meshes = [2, 4]
                    if geometry != "layers" and R in ("0", "0.5") and shear:
                        meshes.append(8)
                    for mesh in meshes:
                        runs.append(Run(geometry, R, mode, strain, friction, mesh))
    return runs


def sh(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False).stdout.rstrip()
    except OSError:
        return ""


def execute(cmd, out_path, err_path, timeout):
    """Run cmd (stdout, stderr to files) in its own process group; returns
    (exit status or 'timeout', wall seconds, CPU seconds (user + system))."""
    t0 = time.monotonic()
    with open(out_path, "w") as fo, open(err_path, "w") as fe:
        p = subprocess.Popen(cmd, stdout=fo, stderr=fe, start_new_session=True)
        nap, rc, cpu = 0.002, None, 0.0
        while rc is None:
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid == p.pid:
                p.returncode = os.waitstatus_to_exitcode(status)
                rc, cpu = p.returncode, ru.ru_utime + ru.ru_stime
                if rc < 0:
                    rc = "signal %d" % -rc
                break
            if STOP.is_set():
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                _, status, ru = os.wait4(p.pid, 0)
                p.returncode = os.waitstatus_to_exitcode(status)
                rc, cpu = "interrupted", ru.ru_utime + ru.ru_stime
                break
            if time.monotonic() - t0 > timeout:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                _, status, ru = os.wait4(p.pid, 0)
                p.returncode = os.waitstatus_to_exitcode(status)
                rc, cpu = "timeout", ru.ru_utime + ru.ru_stime
                break
            time.sleep(nap)
            nap = min(2 * nap, 0.05)
    return rc, time.monotonic() - t0, cpu


def last_line(path):
    try:
        with open(path, errors="replace") as f:
            lines = [l.rstrip("\n") for l in f if l.strip()]
    except OSError:
        return ""
    return lines[-1].strip() if lines else ""


def parse_progress(err_path):
    """Sum of the cutbacks of the progress lines (one per converged point),
    or None if there is no progress line at all."""
    total, seen = 0, False
    try:
        with open(err_path, errors="replace") as f:
            for line in f:
                m = PROGRESS.match(line)
                if m:
                    total += int(m.group(4))
                    seen = True
    except OSError:
        return None
    return total if seen else None


def summarise(run, res, stepc_msg=None):
    rc, wall, cpu, out_path, err_path, start = (res["exit"], res["wall"], res["cpu"], res["csv"], res["err"],
                                                res["start"])
    rows, _ = matrix_compare.read_rows(out_path)
    fd = rows[-1][1] if rows else "0"
    fd_text = "%.6g" % float(fd)
    target = float(run.strain)
    reached = rc == 0 and abs(float(fd) - target) <= 1e-9 * abs(target)
    cut = parse_progress(err_path)
    if cut is None:
        cut = 0 if not rows else ""
    msg = ""
    if stepc_msg is not None:
        msg = stepc_msg
    elif rc == "timeout":
        tail = last_line(err_path)
        msg = "killed after %s s (timeout)%s" % (TIMEOUT_S, "; last stderr: " + tail if tail else "")
    elif rc != 0 or not reached:
        msg = last_line(err_path)
    return {"geometry": run.geometry, "R": run.R, "mode": run.mode, "strain": run.strain,
            "friction": run.friction, "mesh": run.mesh, "Fd": fd_text, "reached": "yes" if reached else "no",
            "exit": rc, "increments": sum(int(r[11]) for r in rows),
            "iterations": sum(int(r[12]) for r in rows), "cutbacks": cut, "wall_s": "%.2f" % wall,
            "cpu_s": "%.2f" % cpu, "start": start, "message": msg}


TIMEOUT_S = 900


class Runner:
    def __init__(self, jobs):
        self.pool = cf.ThreadPoolExecutor(max_workers=jobs)
        self.lock = threading.Lock()
        self.done = 0
        self.total = 0

    def note(self, text):
        with self.lock:
            self.done += 1
            print("[%d/%d] %s" % (self.done, self.total, text), flush=True)


def run_stepc(binary, setup_run, work, timeout):
    d = os.path.join(work, "stepC", setup_run.setup.replace(":", "_"))
    if os.path.isdir(d):
        shutil.rmtree(d)
    cmd = [binary] + setup_run.model_args() + ["--mode", "xx", "--strain", STEPC_STRAIN, "--points", "1",
                                               "--out", d]
    os.makedirs(os.path.join(work, "stepC"), exist_ok=True)
    rc, wall, cpu = execute(cmd, d + ".out", d + ".err", timeout)
    state = os.path.join(d, "stepC.state")
    inc = it = sc = ""
    try:
        with open(os.path.join(d, "xx.csv")) as f:
            for line in f:
                m = re.match(r"#\s*stepC increments (\d+) iterations (\d+)", line)
                if m:
                    inc, it = m.group(1), m.group(2)
                m = re.match(r"#\s*sC\s+(\S+)", line)
                if m:
                    sc = "%.9g" % float(m.group(1))
    except OSError:
        pass
    ok = os.path.isfile(state)
    msg = "" if ok else (("killed after %s s (timeout)" % timeout) if rc == "timeout" else last_line(d + ".err"))
    return {"setup": setup_run.setup, "state": state if ok else None, "exit": rc, "wall_s": "%.2f" % wall,
            "cpu_s": "%.2f" % cpu, "increments": inc, "iterations": it, "sC_xx": sc, "message": msg}


def run_mode(binary, run, state, work, timeout, extra=(), tag="ref", direct=False):
    base = os.path.join(work, "runs", run.name + ("" if tag == "ref" else "." + tag))
    cmd = [binary] + run.model_args() + run.mode_args() + list(extra)
    res = {"csv": base + ".csv", "err": base + ".err", "start": "direct" if direct else "restart",
           "refused": ""}
    res["exit"], res["wall"], res["cpu"] = execute(cmd + ([] if direct else ["--restart", state]), res["csv"],
                                                   res["err"], timeout)
    if not direct and res["exit"] == 2:
        # exit 2 (bad input) with the same options as a valid run: the CLI
        # refused the state file. Run this mode directly (Step C included).
        res["refused"] = last_line(res["err"])
        os.replace(res["err"], base + ".restart.err")
        res["exit"], res["wall"], res["cpu"] = execute(cmd, res["csv"], res["err"], timeout)
        res["start"] = "direct"
    return res


def build_commit(rev, src, lapack):
    """The CLI built from `git archive rev` under src (and the LAPACK-only
    CLI with lapack); returns their paths."""
    os.makedirs(src)
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    tree = subprocess.run(["git", "archive", rev], stdout=subprocess.PIPE, check=True).stdout
    subprocess.run(["tar", "-x", "-C", src], input=tree, check=True)
    subprocess.run(["make", "-C", src, "build/jamfe"], env=env, check=True)
    if lapack:
        subprocess.run(["make", "-C", src, "UMFPACK=0", "BUILD=build/lapack", "build/lapack/jamfe"], env=env,
                       check=True)
    return os.path.join(src, "build", "jamfe"), os.path.join(src, "build", "lapack", "jamfe")


def git_info(rev=""):
    if rev:
        commit = sh(["git", "rev-parse", "--short", rev]) or rev
        return commit, "the CLI built from `git archive %s`: the committed sources, whatever the work tree " \
                       "held" % rev
    commit = sh(["git", "rev-parse", "--short", "HEAD"]) or "unknown"
    dirty_all = sh(["git", "status", "--porcelain", "--untracked-files=no"])
    src = ["jamfe.h", "cli/", "Makefile"]  # cli/: jamfe.c, jamfe_inp_read.h, jamfe_inp_write.h
    dirty_src = sh(["git", "status", "--porcelain", "--untracked-files=no", "--"] + src)
    if not dirty_all:
        dirty = "clean tree"
    elif dirty_src:
        files = ", ".join(l[3:] for l in dirty_src.splitlines())
        dirty = "dirty tree; the CLI's sources differ from the commit (%s)" % files
    else:
        dirty = "dirty tree, but not in the CLI's sources (%s)" % ", ".join(src)
    return commit, dirty


def machine():
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%d cores (%s)" % (os.cpu_count() or 0, model or "unknown CPU")


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()[:16]


def fmt_time(s):
    s = float(s)
    if s < 120:
        return "%.1f s" % s
    if s < 7200:
        return "%.1f min" % (s / 60)
    return "%.2f h" % (s / 3600)


def md_table(rows, cols, names=None):
    names = names or cols
    out = ["| " + " | ".join(names) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        out.append("| " + " | ".join(str(r[c]).replace("|", "\\|") for c in cols) + " |")
    return "\n".join(out)


def write_csv(path, meta, rows, cols):
    with open(path, "w", newline="") as f:
        for k, v in meta:
            f.write("# %s: %s\n" % (k, v))
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({c: r[c] for c in cols})


def read_csv(path):
    meta, lines = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("# "):
                k, _, v = line[2:].rstrip("\n").partition(": ")
                meta.append((k, v))
            else:
                lines.append(line)
    return meta, list(csv.DictReader(lines))


def header_lines(meta):
    return ["- **%s**: %s" % (k, v) for k, v in meta]


def write_matrix_md(path, meta, rows, stepc, notes):
    ok = [r for r in rows if str(r["exit"]) == "0" and r["reached"] == "yes"]
    pending = [r for r in rows if r["exit"] == "not run"]
    bad = [r for r in rows if not (str(r["exit"]) == "0" and r["reached"] == "yes") and r["exit"] != "not run"]
    L = ["# The convergence matrix", "",
         "Written by `bench/matrix.py` (`make matrix`; the script's docstring explains the knobs). "
         "Do not edit by hand: rerun it.", ""]
    L += header_lines(meta)
    for n in notes:
        L += ["", n]
    L += ["", "Columns: `Fd` is F^d - 1 of the last CSV row (0 if none); `reached`: exit 0 and Fd equal to the "
          "target strain; `exit`: the CLI's exit status (0 done, 2 bad input, 3 no convergence, 1 other) or "
          "`timeout`; `increments`, `iterations`: sums of the CSV's columns (Step D only: every mode starts "
          "from the Step C state of its (geometry, R, friction, mesh), table at the end); `cutbacks`: the "
          "sum of the cutbacks of the CLI's progress lines on stderr, one per converged point (the cutbacks "
          "spent in a point that did not converge are not printed by the CLI, so a failed run's count "
          "misses its last attempt); `wall_s`, `cpu_s`: wall and CPU (user + system) time of the Step D run "
          "(process start, model build and reading the state included; with other work on the machine the "
          "CPU time is the steadier measure); `start`: `restart` (from the Step C state) or `direct` (the "
          "CLI refused the state, exit 2: the mode ran on its own, Step C included); `message`: the last line of the CLI's stderr for a run that did not "
          "reach its target.", ""]
    L += ["## Summary", "",
          "**%d of %d runs reached their target with exit 0**; %d did not%s." % (
              len(ok), len(rows), len(bad), "; %d not run" % len(pending) if pending else ""), ""]
    # per (geometry R, friction, mesh)
    groups = {}
    for r in rows:
        g = (r["geometry"], r["R"], r["friction"], str(r["mesh"]))
        groups.setdefault(g, [0, 0, 0.0, 0.0])
        if r["exit"] == "not run":
            continue
        groups[g][1] += 1
        groups[g][2] += float(r["wall_s"])
        groups[g][3] += float(r.get("cpu_s") or 0)
        if r in ok:
            groups[g][0] += 1
    grows = [{"geometry": g[0], "R": g[1], "friction": g[2], "mesh": g[3], "reached": "%d / %d" % (v[0], v[1]),
              "wall": fmt_time(v[2]), "cpu": fmt_time(v[3])} for g, v in groups.items()]
    L += [md_table(grows, ["geometry", "R", "friction", "mesh", "reached", "wall", "cpu"],
                   ["geometry", "R", "friction", "mesh", "reached", "wall (sum)", "CPU (sum)"]), ""]
    if bad:
        L += ["### Runs that did not reach their target", "",
              md_table(bad, COLUMNS), ""]
    L += ["## Full table", "", md_table(rows, COLUMNS), ""]
    if stepc:
        L += ["## Step C runs", "",
              "One per (geometry, R, friction, mesh): `--out DIR --mode xx --strain %s --points 1` (the one "
              "point of Step D is thrown away; DIR/stepC.state is written before it). `wall_s`, `cpu_s` "
              "include that point; `sC_xx`: s^C_xx of the metadata (-p when Step C reached its "
              "pressure exactly; the CLI's --restart refuses a state whose s^C_xx differs from -p by more "
              "than 1e-9 p)." % STEPC_STRAIN, "",
              md_table(stepc, STEPC_COLUMNS), ""]
    with open(path, "w") as f:
        f.write("\n".join(L))


def sort_key(r):
    g = [x[0] for x in GEOMETRIES].index(r["geometry"])
    return (g, r["R"], MODES.index(r["mode"]), -float(r["strain"]), FRICTIONS.index(r["friction"]), int(r["mesh"]))


def main():
    global TIMEOUT_S
    ap = argparse.ArgumentParser(description="the convergence matrix (bench/matrix.md)")
    ap.add_argument("--jamfe", default="build/jamfe")
    ap.add_argument("--lapack", default="", help="the LAPACK-only CLI (make UMFPACK=0), for --determinism")
    ap.add_argument("--jobs", type=int, default=int(os.environ.get("JOBS", "1") or 1))
    ap.add_argument("--timeout", type=float, default=float(os.environ.get("TIMEOUT", "900") or 900))
    ap.add_argument("--quick", action="store_true", help="mesh 2, penalty only")
    ap.add_argument("--only", default="", help="regular expression searched in the run key")
    ap.add_argument("--out", default="", help="output basename (default bench/matrix; build/matrix-quick "
                                              "with --quick)")
    ap.add_argument("--determinism", action="store_true")
    ap.add_argument("--commit", default="", help="build the CLI (and with --determinism the LAPACK-only CLI) "
                                                 "from `git archive COMMIT` in the work directory instead of "
                                                 "using --jamfe/--lapack: the committed sources, whatever the "
                                                 "work tree holds")
    ap.add_argument("--note", action="append", default=[], help="a paragraph for the header (repeatable)")
    ap.add_argument("--report-only", action="store_true", help="rewrite OUT.md from OUT.csv (with --note)")
    ap.add_argument("--command", default="", help="the command to record in the header")
    ap.add_argument("--list", action="store_true", help="print the selected keys and exit")
    ap.add_argument("--cli-args", default="", help="more CLI options for every run, e.g. '--line-search on'")
    a = ap.parse_args()
    CLI_ARGS[:] = a.cli_args.split()
    TIMEOUT_S = a.timeout
    out = a.out or ("build/matrix-quick" if a.quick else "bench/matrix")

    if a.report_only:
        meta, rows = read_csv(out + ".csv")
        stepc = []
        if os.path.isfile(out + "-stepC.csv"):
            _, stepc = read_csv(out + "-stepC.csv")
        write_matrix_md(out + ".md", meta, rows, stepc, a.note)
        print("wrote %s.md from %s.csv" % (out, out))
        return 0

    runs = matrix()
    full_count = len(runs)
    if a.quick:
        runs = [r for r in runs if r.mesh == 2 and r.friction == "penalty"]
    if a.only:
        rx = re.compile(a.only)
        runs = [r for r in runs if rx.search(r.key)]
    if a.determinism:
        runs = [r for r in runs if r.mesh == 4]
    if a.list:
        for r in runs:
            print(r.key)
        print("%d of %d runs" % (len(runs), full_count), file=sys.stderr)
        return 0
    if not runs:
        print("matrix: no run selected", file=sys.stderr)
        return 2
    if not a.commit and not os.access(a.jamfe, os.X_OK):
        print("matrix: %s not found (make build/jamfe)" % a.jamfe, file=sys.stderr)
        return 2
    if a.determinism and not a.commit and not (a.lapack and os.access(a.lapack, os.X_OK)):
        print("matrix: --determinism needs --lapack BINARY (make UMFPACK=0 BUILD=build/lapack build/lapack/jamfe)",
              file=sys.stderr)
        return 2

    name = os.path.basename(out) + ("-determinism" if a.determinism else "")
    work = os.path.join("build", "matrix-work", name)
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(os.path.join(work, "runs"))
    if a.commit:
        a.jamfe, a.lapack = build_commit(a.commit, os.path.join(work, "src"), a.determinism)
    binary = os.path.join(work, "jamfe")
    shutil.copy2(a.jamfe, binary)
    lapack = ""
    if a.determinism:
        lapack = os.path.join(work, "jamfe-lapack")
        shutil.copy2(a.lapack, lapack)

    commit, dirty = git_info(a.commit)
    t_start = time.monotonic()
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load0 = os.getloadavg()
    version = sh([binary, "--version"]).splitlines()
    knobs = "JOBS=%d TIMEOUT=%g%s%s%s%s" % (a.jobs, a.timeout, " QUICK=1" if a.quick else "",
                                             (" ONLY='%s'" % a.only) if a.only else "",
                                             (" COMMIT=%s" % a.commit) if a.commit else "",
                                             (" CLI_ARGS='%s'" % a.cli_args) if a.cli_args else "")
    command = a.command or ("python3 bench/matrix.py " + " ".join(sys.argv[1:]))

    setups = {}
    for r in runs:
        setups.setdefault(r.setup, []).append(r)
    R = Runner(a.jobs)
    # reference runs, plus 4 variants each with --determinism, plus the Step C runs
    R.total = len(runs) * (5 if a.determinism else 1) + len(setups)
    results, stepc_rows, refused = {}, [], {}
    variants = [("direct", binary, []), ("full", binary, ["--newton", "full"]),
                ("threads2", binary, ["--threads", "2"]), ("lapack", lapack, [])] if a.determinism else []
    tags = [t for t, _, _ in variants]
    futures = {}

    def submit_modes(sc, group):
        for r in group:
            if sc["state"] is None:
                continue
            futures[R.pool.submit(run_mode, binary, r, sc["state"], work, a.timeout)] = ("mode", r, "ref")
            for tag, b, extra in variants:
                futures[R.pool.submit(lambda r=r, b=b, extra=extra, tag=tag:
                                      run_mode(b, r, None, work, a.timeout, extra, tag, direct=True))] = \
                    ("mode", r, tag)

    def write_reports(status):
        """Write OUT.md/.csv (or OUT-determinism.*) from what has finished;
        status: 'finished', 'running' or 'interrupted'."""
        total = time.monotonic() - t_start
        load1 = os.getloadavg()
        n_done = sum(1 for v in results.values() if v["exit"] not in ("not run", "interrupted"))
        partial = len(runs) != full_count or a.determinism or status != "finished"
        meta = [("command", "`%s` (%s%s)" % (command, knobs, " DETERMINISM=1" if a.determinism else "")),
                ("machine", "%s; niceness %d; load average %.2f at the start, %.2f at the %s (1 min; other "
                            "work shares the cores)" % (machine(), os.nice(0), load0[0], load1[0],
                                                        "end" if status == "finished" else "last update")),
                ("jamfe", "commit %s (%s); `%s`; binary sha256 %s" % (commit, dirty,
                                                                     version[0] if version else "?",
                                                                     sha256(binary)))]
        if a.determinism:
            meta.append(("LAPACK-only binary", "sha256 %s" % sha256(lapack)))
        meta += [("date", "started %s" % started),
                 ("total time", "%s wall%s for %d runs and %d Step C runs; their CPU time %s" % (
                     fmt_time(total), "" if status == "finished" else " so far", n_done, len(stepc_rows),
                     fmt_time(sum(float(v["cpu_s"]) for v in results.values()) +
                              sum(float(sc["cpu_s"]) for sc in stepc_rows))))]
        if status != "finished":
            meta.append(("status", "**%s: %d of %d runs done**" % (
                "INTERRUPTED" if status == "interrupted" else "STILL RUNNING", n_done,
                len(runs) * (1 + len(variants)))))
        if a.determinism:
            n4 = sum(1 for r in matrix() if r.mesh == 4)
            meta.append(("selection", "the matrix's %d mesh 4 runs" % n4 if len(runs) == n4 else
                         "**PARTIAL: %d of the matrix's %d mesh 4 runs** (%s)" % (len(runs), n4, knobs)))
        else:
            meta.append(("selection", "**PARTIAL: %d of the matrix's %d runs** (%s)" % (len(runs), full_count, knobs)
                         if len(runs) != full_count else "the full matrix, %d runs" % full_count))
        for sc in stepc_rows:
            sc["restart"] = ("refused, modes ran directly: " + refused[sc["setup"]]) \
                if sc["setup"] in refused else ("used" if sc["state"] else "-")
        n_direct = sum(1 for v in (results.get((r.key, "ref")) for r in runs) if v and v["start"] == "direct")
        if n_direct:
            meta.append(("restart refused", "the CLI refused the Step C state of %d setup(s) (exit 2; Step C "
                                            "table): their %d runs ran directly, Step C included in their "
                                            "times (`start` direct)" % (len(refused), n_direct)))
        stepc_sorted = sorted(stepc_rows, key=lambda s: list(setups).index(s["setup"]))
        if not a.determinism:
            rows = sorted((results.get((r.key, "ref")) or not_run(r, status) for r in runs), key=sort_key)
            os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
            write_csv(out + ".csv", meta, rows, COLUMNS)
            write_csv(out + "-stepC.csv", meta, stepc_sorted, STEPC_COLUMNS)
            write_matrix_md(out + ".md", meta, rows, stepc_sorted, a.note)
            return rows
        write_determinism(out, meta, runs, results, tags, a.note)
        return None

    def on_term(*_):
        raise KeyboardInterrupt()
    signal.signal(signal.SIGTERM, on_term)
    status = "finished"
    last_write = time.monotonic()
    try:
        for s, group in setups.items():
            futures[R.pool.submit(run_stepc, binary, group[0], work, a.timeout)] = ("stepc", s, None)
        while futures:
            done, _ = cf.wait(list(futures), timeout=5, return_when=cf.FIRST_COMPLETED)
            for fu in done:
                kind, obj, tag = futures.pop(fu)
                if kind == "stepc":
                    sc = fu.result()
                    if sc["exit"] == "interrupted":
                        continue
                    stepc_rows.append(sc)
                    R.note("Step C %s: exit %s, %s s%s" % (obj, sc["exit"], sc["wall_s"],
                                                           "" if sc["state"] else ", no state: " + sc["message"]))
                    if sc["state"] is None:
                        for r in setups[obj]:
                            results[(r.key, "ref")] = summarise(
                                r, {"exit": "stepC", "wall": 0.0, "cpu": 0.0, "csv": "", "err": "", "start": "-"},
                                "Step C failed (exit %s): %s" % (sc["exit"], sc["message"]))
                            for _ in range(1 + len(variants)):
                                R.note("%s: skipped (Step C failed)" % r.key)
                    submit_modes(sc, setups[obj])
                else:
                    res = fu.result()
                    if res["exit"] == "interrupted":
                        continue
                    row = summarise(obj, res)
                    row["csv"], row["err"] = res["csv"], res["err"]
                    results[(obj.key, tag)] = row
                    if res["refused"]:
                        refused.setdefault(obj.setup, res["refused"])
                    R.note("%s%s: exit %s, Fd %s, %s s%s" % (obj.key, "" if tag == "ref" else " [%s]" % tag,
                                                            res["exit"], row["Fd"], row["wall_s"],
                                                            " (restart refused: ran directly)" if res["refused"]
                                                            else ""))
            if time.monotonic() - last_write > 60:  # a report that survives an interruption
                write_reports("running")
                last_write = time.monotonic()
    except KeyboardInterrupt:
        status = "interrupted"
        STOP.set()
        R.pool.shutdown(wait=True, cancel_futures=True)
        print("matrix: interrupted; writing what has finished", file=sys.stderr)
    R.pool.shutdown()
    total = time.monotonic() - t_start
    rows = write_reports(status)
    if rows is not None:
        ok = sum(1 for r in rows if str(r["exit"]) == "0" and r["reached"] == "yes")
        print("%d of %d runs reached their target with exit 0; %s; wrote %s.md, %s.csv" % (
            ok, len(rows), fmt_time(total), out, out))
    else:
        print("%s; wrote %s-determinism.md, .csv" % (fmt_time(total), out))
    return 0 if status == "finished" else 130


def not_run(r, status):
    return {"geometry": r.geometry, "R": r.R, "mode": r.mode, "strain": r.strain, "friction": r.friction,
            "mesh": r.mesh, "Fd": "", "reached": "no", "exit": "not run", "increments": "", "iterations": "",
            "cutbacks": "", "wall_s": "0", "cpu_s": "0", "start": "-",
            "message": "not run yet" if status == "running" else "not run (the matrix was interrupted)"}


def write_determinism(out, meta, runs, results, tags, notes):
    drows = []
    worst = {t: (0.0, "") for t in tags}
    for r in sorted(runs, key=lambda r: sort_key({"geometry": r.geometry, "R": r.R, "mode": r.mode,
                                                  "strain": r.strain, "friction": r.friction, "mesh": r.mesh})):
        ref = results.get((r.key, "ref"))
        if ref is None:
            drows.append(dict({"key": r.key, "ref_exit": "not run", "ref_rows": ""}, **{t: "-" for t in tags}))
            continue
        d = {"key": r.key, "ref_exit": ref["exit"], "ref_rows": 0}
        ref_rows, ref_meta = matrix_compare.read_rows(ref.get("csv", ""))
        d["ref_rows"] = len(ref_rows)
        if ref.get("start") == "direct":
            d["ref_exit"] = "%s (ran directly: restart refused)" % ref["exit"]
        mup = matrix_compare.mu_p(ref_meta)
        for tag in tags:
            v = results.get((r.key, tag))
            if v is None:
                d[tag] = "not run" if str(ref["exit"]) != "stepC" else "skipped (Step C failed)"
                continue
            rows, meta_v = matrix_compare.read_rows(v["csv"])
            c = matrix_compare.compare(ref_rows, rows, mup)
            txt = "bit-identical" if c["bitwise"] and not c["mismatch"] and c["n"] else "%.2g" % c["worst"]
            if c["worst_col"] and not c["bitwise"]:
                txt += " (%s at %s)" % (c["worst_col"], "%.6g" % float(c["worst_fd"]))
            if c["mismatch"]:
                txt += "; " + c["mismatch"]
            if str(v["exit"]) != str(ref["exit"]):
                txt += "; exit %s" % v["exit"]
            if tag == "threads2" and meta_v.get("threads") not in (None, 2):
                txt += "; BLAS threads %s" % meta_v.get("threads")
            ok = not c["mismatch"] and c["worst"] <= TOL and str(v["exit"]) == str(ref["exit"]) and c["n"] > 0
            if not ok and not c["mismatch"] and c["n"] > 0:
                dm, axis = matrix_compare.mirrored(ref_rows, rows, mup)
                if dm is not None and dm <= TOL:  # the other branch of a symmetric problem
                    txt += "; mirror image (%s -> -%s): %.2g" % (axis, axis, dm)
                    d[tag + "_mirror"] = "yes"
            d[tag] = txt + ("" if ok else " **FAIL**")
            d[tag + "_worst"] = "%.3g" % c["worst"]
            d[tag + "_ok"] = "yes" if ok else "no"
            d[tag + "_colok"] = "yes" if ok and c["worst_colscale"] <= TOL else "no"
            if c["worst"] > worst[tag][0]:
                worst[tag] = (c["worst"], r.key)
        drows.append(d)
    with open(out + "-determinism.csv", "w", newline="") as f:
        for k, v in meta:
            f.write("# %s: %s\n" % (k, v))
        cols = ["key", "ref_exit", "ref_rows"] + sum(([t, t + "_worst", t + "_ok"] for t in tags), [])
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n", extrasaction="ignore")
        w.writeheader()
        for d in drows:
            w.writerow({c: str(d.get(c, "")).replace(" **FAIL**", "") for c in cols})
    L = ["# Determinism check of the convergence matrix", "",
         "Written by `bench/matrix.py --determinism` (`make matrix DETERMINISM=1`). Each mesh 4 run of the "
         "matrix (the reference: Step D from the Step C state, `--newton keep`, `--threads 1`, the UMFPACK "
         "build) against four variants, each run directly (Step C included): `direct` (the same options: "
         "restart vs. direct, bit-identical expected), `full` (`--newton full`), `threads2` "
         "(`--threads 2`), `lapack` (the CLI built with `make UMFPACK=0`). Each cell is "
         "max |ds - ds_ref| / max(|ds_ref|, mu p) over the rows both have, |ds_ref| the largest of the row's 9 "
         "stress components (mu p from the reference's metadata), with the column and F^d - 1 where it is "
         "reached; `bit-identical` when every "
         "number has the same 17 digits; **FAIL** when it exceeds %g, the rows stop matching (count or "
         "F^d) or the exit status differs." % TOL, ""]
    L += header_lines(meta)
    for n in notes:
        L += ["", n]
    L += ["", "## Worst per variant", ""]
    for t in tags:
        n_ok = sum(1 for d in drows if d.get(t + "_ok") == "yes")
        n_cmp = sum(1 for d in drows if t + "_ok" in d)
        n_mir = sum(1 for d in drows if d.get(t + "_mirror") == "yes")
        n_col = sum(1 for d in drows if d.get(t + "_colok") == "yes")
        L.append("- `%s`: %d of %d compared runs within %g (and the same rows and exit status); worst %.3g (%s)%s; "
                 "%d within %g with each column scaled by its own |ds_ref| (or mu p)"
                 % (t, n_ok, n_cmp, TOL, worst[t][0], worst[t][1] or "-",
                    "; %d of the others are mirror images of the reference (matrix_compare.py --mirror)" % n_mir if n_mir else "",
                    n_col, TOL))
    L += ["", "## Per run", "", md_table(drows, ["key", "ref_exit", "ref_rows"] + tags,
                                         ["run", "ref exit", "ref rows"] + tags), ""]
    with open(out + "-determinism.md", "w") as f:
        f.write("\n".join(L))


if __name__ == "__main__":
    sys.exit(main())
