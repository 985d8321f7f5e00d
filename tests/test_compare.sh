#!/bin/sh
# Tests of jamfe-compare (tools/jamfe_compare.c, issue 18): curves with known
# differences (shifted, scaled, noisy, truncated, on another grid, total
# stress, renamed columns), bad inputs (exit 2 and a message naming the file
# and line), jamfe's own CSV as REF, --plot, and a round trip: jamfe's layers
# curves against their committed references (reference/*.csv).
#
#   sh tests/test_compare.sh            (from the repository root; about 2 s)
#
# Environment: JAMFE_COMPARE (default build/jamfe-compare), JAMFE_CLI
# (default build/jamfe; the round trip is skipped, and counted as skipped,
# when it is missing), JAMFE_TMPDIR (default build). Last line:
# "N passed, M failed"; exit status 1 when something failed.
set -u
CMP=${JAMFE_COMPARE:-build/jamfe-compare}
CLI=${JAMFE_CLI:-build/jamfe}
T=${JAMFE_TMPDIR:-build}/test_compare.$$
mkdir -p "$T" || exit 1
trap 'rm -rf "$T"' EXIT INT TERM
pass=0
fail=0
skip=0

ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -f "$T/out" ] && sed 's/^/    /' "$T/out" | tail -8; }

# expect NAME STATUS [GREP-PATTERN] -- ARGS...: the exit status of the tool
# and a pattern its output (stdout + stderr) must contain
expect() {
    name=$1 want=$2 pat=$3
    shift 4
    "$CMP" "$@" >"$T/out" 2>&1
    got=$?
    if [ "$got" != "$want" ]; then
        bad "$name: exit $got, expected $want"
    elif [ -n "$pat" ] && ! grep -q -- "$pat" "$T/out"; then
        bad "$name: output lacks '$pat'"
    else
        ok "$name"
    fi
}

# summary_value COMP FIELD: a number of the summary table (field 3 = max|d|/u,
# 5 = max|d|/scale)
summary_value() { awk -v c="$1" -v f="$2" '/^summary:/ { s = 1 } s && $1 == c { print $f; exit }' "$T/out"; }

# near NAME VALUE WANT TOL
near() {
    if awk -v v="$2" -v w="$3" -v t="$4" 'BEGIN { d = v - w; if (d < 0) d = -d; exit !(v != "" && d <= t) }'; then
        ok "$1 ($2, expected $3)"
    else
        bad "$1: $2, expected $3 +- $4"
    fi
}

if [ ! -x "$CMP" ]; then
    echo "FAIL $CMP is not built (gcc -std=c99 tools/jamfe_compare.c -o $CMP -lm)"
    echo "0 passed, 1 failed"
    exit 1
fi

# ------------------------------------------------------------ synthetic curves
# REF: 20 points F^d = 0.0005 k; ds_xy = 1000 + 1e6 F^d (u_xy = 100), ds_yy =
# -2e9 F^d (u_yy = 2e3), the other columns 0 (u = 0); mu p = 60600, E = 2e9.
awk 'BEGIN {
    print "# jamfe-reference 1"
    print "# case synthetic"
    print "# geometry layers mode xy strain 0.01 points 20"
    print "# E 2000000000 nu 0.42 p 101000 mu 0.6"
    printf "Fd"; n = split("xx xy xz yx yy yz zx zy zz", c, " ")
    for (i = 1; i <= n; i++) printf ",ds_%s,u_%s", c[i], c[i]; print ""
    for (k = 1; k <= 20; k++) {
        x = 0.0005 * k
        printf "%.17g", x
        for (i = 1; i <= n; i++) {
            v = 0; u = 0
            if (c[i] == "xy") { v = 1000 + 1e6 * x; u = 100 }
            if (c[i] == "yy") { v = -2e9 * x; u = 2e3 }
            printf ",%.17g,%.17g", v, u
        }
        print ""
    }
}' >"$T/ref.csv"

# theirs FILE DXY SXY DYY [STEP] [XMAX] [NOISE] [NAMES] [TOTAL]: ds_xy =
# SXY (1000 + 1e6 F^d) + DXY + NOISE sin(37 k), ds_yy = -2e9 F^d + DYY, on the
# grid F^d = STEP k up to XMAX; TOTAL = 1 writes s = ds - p on the diagonal
theirs() {
    awk -v dxy="$2" -v sxy="$3" -v dyy="$4" -v step="${5:-0.00025}" -v xmax="${6:-0.01}" -v noise="${7:-0}" \
        -v names="${8:-Fd,ds_xy,ds_yy}" -v total="${9:-0}" 'BEGIN {
        print "# a synthetic curve"
        print names
        for (k = 0; step * k <= xmax * (1 + 1e-12); k++) {
            x = step * k
            xy = sxy * (1000 + 1e6 * x) + dxy + noise * sin(37 * k)
            yy = -2e9 * x + dyy - (total ? 101000 : 0)
            printf "%.17g,%.17g,%.17g\n", x, xy, yy
        }
    }' >"$1"
}

theirs "$T/same.csv" 0 1 0
expect "identical curve agrees" 0 "AGREES" -- "$T/ref.csv" "$T/same.csv"
near "identical: max |d|/u of xy" "$(summary_value xy 3)" 0 1e-9

theirs "$T/shift1.csv" 50 1 0
expect "shifted by 0.5 u agrees" 0 "AGREES" -- "$T/ref.csv" "$T/shift1.csv" --summary
near "shifted by 0.5 u: max |d|/u" "$(summary_value xy 3)" 0.5 1e-6
near "shifted by 0.5 u: max |d|/(mu p)" "$(summary_value xy 5)" "$(awk 'BEGIN { print 50 / 60600 }')" 1e-6

theirs "$T/shift2.csv" 250 1 0
expect "shifted by 2.5 u differs" 1 "DIFFERS: 20 of 40" -- "$T/ref.csv" "$T/shift2.csv" --summary
near "shifted by 2.5 u: max |d|/u" "$(summary_value xy 3)" 2.5 1e-6
expect "shifted by 2.5 u agrees with --tol 3" 0 "AGREES" -- "$T/ref.csv" "$T/shift2.csv" --tol 3
expect "shifted by 2.5 u: --floor-shear 0.003 (182 Pa) + u covers it" 0 "AGREES" -- "$T/ref.csv" "$T/shift2.csv" \
    --floor-shear 0.003

# a normal-column shift: ds_yy off by 5e3 Pa = 2.5 u = 2.5e-6 E (u + floor = 4e3 Pa)
theirs "$T/shiftyy.csv" 0 1 5000
expect "ds_yy shifted by 2.5 u differs" 1 "DIFFERS" -- "$T/ref.csv" "$T/shiftyy.csv" --summary
near "ds_yy shifted: max |d|/u" "$(summary_value yy 3)" 2.5 1e-6
near "ds_yy shifted: max |d|/E" "$(summary_value yy 5)" 2.5e-6 1e-12
expect "ds_yy shifted: --only xy agrees" 0 "AGREES" -- "$T/ref.csv" "$T/shiftyy.csv" --only xy

# scaled: 2 % too stiff in xy: at F^d = 0.01, d = 0.02 x 11000 = 220 = 2.2 u
theirs "$T/scaled.csv" 0 1.02 0
expect "scaled by 1.02 differs" 1 "DIFFERS" -- "$T/ref.csv" "$T/scaled.csv" --summary
near "scaled by 1.02: max |d|/u (at the last point)" "$(summary_value xy 3)" 2.2 1e-6
# units: theirs in kPa, --scale 1e3 brings them back
awk -F, 'NR <= 2 { print; next } { printf "%s,%.17g,%.17g\n", $1, $2 / 1e3, $3 / 1e3 }' "$T/same.csv" >"$T/kpa.csv"
expect "kPa without --scale differs" 1 "DIFFERS" -- "$T/ref.csv" "$T/kpa.csv" --summary
expect "kPa with --scale 1e3 agrees" 0 "AGREES" -- "$T/ref.csv" "$T/kpa.csv" --scale 1e3 --summary

# noisy: +-30 (0.3 u) of noise on a grid twice as fine: max |d|/u <= 0.3
theirs "$T/noisy.csv" 0 1 0 0.00025 0.01 30
expect "noise of 0.3 u agrees" 0 "AGREES" -- "$T/ref.csv" "$T/noisy.csv" --summary
near "noise of 0.3 u: max |d|/u <= 0.3" "$(summary_value xy 3)" 0.15 0.15
theirs "$T/noisy2.csv" 0 1 0 0.00025 0.01 300
expect "noise of 3 u differs" 1 "DIFFERS" -- "$T/ref.csv" "$T/noisy2.csv" --summary

# another grid (0.0003 steps: every reference point interpolated); linear
# curves, so the interpolation is exact
theirs "$T/grid.csv" 0 1 0 0.0003 0.0102
expect "other grid, linear curve: agrees" 0 "AGREES" -- "$T/ref.csv" "$T/grid.csv" --summary
near "other grid: max |d|/u" "$(summary_value xy 3)" 0 1e-6

# truncated: theirs stops at 0.005: 10 of 20 points compared, no extrapolation
theirs "$T/trunc.csv" 0 1 0 0.00025 0.005
expect "truncated at 0.005: 10 of 20 points" 0 "10 of 20 reference points" -- "$T/ref.csv" "$T/trunc.csv" --summary
theirs "$T/trunc2.csv" 0 1 0 0.00025 0.00495
expect "truncated at 0.00495: 9 of 20 points (0.005 not extrapolated)" 0 "9 of 20 reference points" -- \
    "$T/ref.csv" "$T/trunc2.csv" --summary

# total stress: s = ds - p on the diagonal
theirs "$T/total.csv" 0 1 0 0.00025 0.01 0 "Fd,ds_xy,ds_yy" 1
expect "total s without --total differs" 1 "DIFFERS" -- "$T/ref.csv" "$T/total.csv" --summary
expect "total s with --total agrees" 0 "AGREES" -- "$T/ref.csv" "$T/total.csv" --total --summary
expect "total s with --total --offset yy=-101000 agrees" 0 "AGREES" -- "$T/ref.csv" "$T/total.csv" --total \
    --offset yy=-101000 --summary

# renamed columns, blank-separated, decreasing F^d
awk -F, 'NR == 1 { print; next } NR == 2 { print "strain   S12   S22"; next } { r[NR] = $1 "   " $2 "   " $3 }
    END { for (i = NR; i > 2; i--) print r[i] }' "$T/same.csv" >"$T/renamed.txt"
expect "renamed columns (--fd, --col), blanks, decreasing F^d" 0 "AGREES" -- "$T/ref.csv" "$T/renamed.txt" \
    --fd strain --col xy=S12 --col yy=S22 --summary
expect "renamed columns without --col: no stress column" 2 "renamed.txt:2: no stress column" -- "$T/ref.csv" \
    "$T/renamed.txt" --fd strain
# F^d_ij itself instead of F^d_ij - delta_ij
awk -F, 'NR <= 2 { print; next } { printf "%.17g,%s,%s\n", $1 + 1, $2, $3 }' "$T/same.csv" >"$T/fd1.csv"
expect "F^d written as 1 + strain: --fd-offset 1" 0 "AGREES" -- "$T/ref.csv" "$T/fd1.csv" --fd-offset 1 --summary

# ------------------------------------------------------------ bad inputs: exit 2
expect "unreadable THEIRS" 2 "nothere.csv: cannot open" -- "$T/ref.csv" "$T/nothere.csv"
expect "unreadable REF" 2 "noref.csv: cannot open" -- "$T/noref.csv" "$T/same.csv"
printf '# x\nFd,ds_xy\n0.001,1\n0.002,2\n0.0015,3\n' >"$T/nonmono.csv"
expect "F^d not monotone: file and line" 2 "nonmono.csv:5: F^d (column 'Fd') is not strictly monotone" -- \
    "$T/ref.csv" "$T/nonmono.csv"
printf 'Fd,ds_xy\n0.001,1\n0.001,2\n' >"$T/dup.csv"
expect "repeated F^d: file and line" 2 "dup.csv:3: F^d" -- "$T/ref.csv" "$T/dup.csv"
printf 'Fd,ds_xy\n0.001,1\n0.002,nan\n0.003,3\n' >"$T/nan.csv"
expect "NaN: file and line" 2 "nan.csv:3: column 'ds_xy': nan" -- "$T/ref.csv" "$T/nan.csv"
printf 'Fd,ds_xy\n0.001,1\n0.002,abc\n' >"$T/text.csv"
expect "not a number: file and line" 2 "text.csv:3: column 'ds_xy': 'abc' is not a number" -- "$T/ref.csv" "$T/text.csv"
printf 'Fd,ds_xy\n0.001,1\n0.002\n' >"$T/short.csv"
expect "missing field: file and line" 2 "short.csv:3: 1 fields, the header (line 1) has 2" -- "$T/ref.csv" "$T/short.csv"
printf 'Fd,sigma\n0.001,1\n0.002,2\n' >"$T/nocol.csv"
expect "missing stress column" 2 "nocol.csv:1: no stress column" -- "$T/ref.csv" "$T/nocol.csv"
expect "missing --col column" 2 "nocol.csv:1: no column 'tau'" -- "$T/ref.csv" "$T/nocol.csv" --col xy=tau
expect "missing --only column" 2 "nocol.csv:1: no column for xy" -- "$T/ref.csv" "$T/nocol.csv" --only xy
printf 'strain,ds_xy\n0.001,1\n0.002,2\n' >"$T/nofd.csv"
expect "missing F^d column" 2 "nofd.csv:1: no column 'F'" -- "$T/ref.csv" "$T/nofd.csv" --fd F
printf 'Fd,ds_xy\n0.02,1\n0.03,2\n' >"$T/far.csv"
expect "ranges do not overlap" 2 "far.csv:2-3: F^d range \[0.02, 0.03\] does not overlap" -- "$T/ref.csv" "$T/far.csv"
printf 'Fd,ds_xy\n0.00051,1\n0.00099,2\n' >"$T/between.csv"
expect "overlap without a reference point" 2 "no reference point inside" -- "$T/ref.csv" "$T/between.csv"
printf '# only a comment\n' >"$T/empty.csv"
expect "no header" 2 "empty.csv:1: no header line" -- "$T/ref.csv" "$T/empty.csv"
printf 'Fd,ds_xy\n' >"$T/norows.csv"
expect "no data rows" 2 "norows.csv:1: no data rows" -- "$T/ref.csv" "$T/norows.csv"
grep -v '^# E' "$T/ref.csv" >"$T/nometa.csv"
expect "REF without E, p, mu" 2 "nometa.csv:.*: no metadata line '# E .. nu .. p .. mu ..'" -- "$T/nometa.csv" \
    "$T/same.csv"
expect "REF without E, p, mu, given as options" 0 "AGREES" -- "$T/nometa.csv" "$T/same.csv" --E 2e9 --p 101e3 \
    --mu 0.6 --summary
expect "unknown option" 2 "unknown option --frobnicate" -- "$T/ref.csv" "$T/same.csv" --frobnicate
expect "--offset without --total" 2 "--offset needs --total" -- "$T/ref.csv" "$T/same.csv" --offset xx=1
expect "bad --scale" 2 "--scale: 'x' is not a number" -- "$T/ref.csv" "$T/same.csv" --scale x
printf 'mode,Fd,s_xy\nxy,0.001,1\nxx,0.001,2\n' >"$T/modes.csv"
expect "several modes without --mode" 2 "modes.csv:3: rows of several modes" -- "$T/modes.csv" "$T/same.csv" \
    --E 2e9 --p 1e5 --mu 0.6
expect "no usage without files" 2 "usage: jamfe-compare" --

# ------------------------------------------------------------ jamfe's own CSV as REF
awk 'BEGIN {
    print "# jamfe 0.1.0"
    print "# E 2000000000 nu 0.42 p 101000 mu 0.6"
    print "mode,Fd,s_xx,s_xy,s_xz,s_yx,s_yy,s_yz,s_zx,s_zy,s_zz,increments,iterations"
    for (k = 1; k <= 20; k++) { x = 0.0005 * k; printf "xy,%.17g,0,%.17g,0,0,%.17g,0,0,0,0,1,3\n", x, 1000 + 1e6 * x, -2e9 * x }
}' >"$T/jamfe.csv"
expect "jamfe CSV as REF: uncertainty unknown" 0 "uncertainty unknown" -- "$T/jamfe.csv" "$T/same.csv"
expect "jamfe CSV as REF: 0.5 u shift (50 Pa < 1e-3 mu p) agrees" 0 "AGREES" -- "$T/jamfe.csv" "$T/shift1.csv"
expect "jamfe CSV as REF: 250 Pa shift differs on the floor" 1 "DIFFERS" -- "$T/jamfe.csv" "$T/shift2.csv"
"$CMP" "$T/jamfe.csv" "$T/shift2.csv" --summary >"$T/out" 2>&1
if [ "$(summary_value xy 3)" = unknown ]; then ok "jamfe CSV as REF: max |d|/u reported as unknown"; else
    bad "jamfe CSV as REF: max |d|/u '$(summary_value xy 3)', expected unknown"; fi
expect "jamfe CSV as THEIRS (mode column, s_ij names)" 0 "AGREES" -- "$T/ref.csv" "$T/jamfe.csv" --summary

# ------------------------------------------------------------ --plot
if command -v gnuplot >/dev/null 2>&1; then
    expect "--plot writes a PNG" 0 "plot: " -- "$T/ref.csv" "$T/noisy.csv" --plot "$T/p.png" --summary
    if [ -s "$T/p.png" ] && [ ! -e "$T/p.png.gp" ]; then ok "--plot: $T/p.png written, scratch files removed"; else
        bad "--plot: no PNG or scratch files left"; fi
else
    expect "--plot without gnuplot: skipped with a message" 0 "gnuplot is not installed" -- "$T/ref.csv" \
        "$T/noisy.csv" --plot "$T/p.png" --summary
fi

# ------------------------------------------------------------ round trip
# jamfe's layers curves against the committed references (the paper's
# parameters): xy at mesh 4 agrees (the plateau is mesh-independent past the
# first point); yy in compression at mesh 2 differs (the penalty's compliance
# lowers the modulus by 6 % there, docs/validating.md), also with
# --normal exact at mesh 2 it agrees.
if [ -x "$CLI" ] && [ -f reference/paper-layers-xy.csv ]; then
    "$CLI" --geometry layers --mesh 4 --mode xy --strain 0.01 --points 20 --quiet >"$T/l4xy.csv" 2>/dev/null
    expect "round trip: jamfe layers xy mesh 4 against reference/paper-layers-xy.csv" 0 "AGREES" -- \
        reference/paper-layers-xy.csv "$T/l4xy.csv" --summary
    "$CLI" --geometry layers --mesh 4 --mode xz --strain 0.01 --points 20 --quiet >"$T/l4xz.csv" 2>/dev/null
    expect "round trip: jamfe layers xz mesh 4 against reference/paper-layers-xz.csv" 0 "AGREES" -- \
        reference/paper-layers-xz.csv "$T/l4xz.csv" --summary
    "$CLI" --geometry layers --mesh 2 --mode yy --strain -0.01 --points 20 --quiet >"$T/l2yy.csv" 2>/dev/null
    expect "round trip: penalty yy mesh 2 (6 % compliant) differs from reference/paper-layers-yy-comp.csv" 1 \
        "DIFFERS" -- reference/paper-layers-yy-comp.csv "$T/l2yy.csv" --summary --only yy
    "$CLI" --geometry layers --mesh 2 --mode yy --strain -0.01 --points 20 --normal exact --quiet \
        >"$T/l2yye.csv" 2>/dev/null
    expect "round trip: --normal exact yy mesh 2 agrees with reference/paper-layers-yy-comp.csv" 0 "AGREES" -- \
        reference/paper-layers-yy-comp.csv "$T/l2yye.csv" --summary --only yy
else
    skip=$((skip + 1))
    echo "SKIP round trip ($CLI or reference/paper-layers-xy.csv missing)"
fi

if [ "$skip" -gt 0 ]; then echo "$pass passed, $fail failed ($skip skipped)"; else echo "$pass passed, $fail failed"; fi
[ "$fail" -eq 0 ]
