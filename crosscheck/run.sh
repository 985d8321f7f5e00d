#!/bin/sh
# make crosscheck: jamfe against CalculiX on the same layered RVE (issue 8).
#
# Exports the layers RVE deck (jamfe --export-inp) for a few modes, runs
# CalculiX's ccx on each, converts its summed dependent-node reactions to
# nominal stress (compare.py) and prints, per output point, jamfe's ds_ij,
# CalculiX's ds_ij, their relative difference and both wall times.
# crosscheck/README.md explains every difference.
#
# Environment: MESH (elements per t, default 2), POINTS (increments per mode,
# default 10), STRAIN (default 0.002), ELEMENT (C3D8 or C3D8I, default C3D8),
# OUT (work directory, default build/crosscheck), MODES (default "xy xz yy").
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
MESH=${MESH:-2}
POINTS=${POINTS:-10}
STRAIN=${STRAIN:-0.002}
ELEMENT=${ELEMENT:-C3D8}
OUT=${OUT:-$root/build/crosscheck}
MODES=${MODES:-xy xz yy}

if ! command -v ccx >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ]; then
        echo "crosscheck: installing CalculiX (Debian package calculix-ccx)"
        apt-get install -y calculix-ccx >/dev/null || { apt-get update >/dev/null && apt-get install -y calculix-ccx >/dev/null; }
    else
        echo "crosscheck: CalculiX (ccx) is missing; install it with:" >&2
        echo "    sudo apt-get install -y calculix-ccx" >&2
        exit 1
    fi
fi
command -v python3 >/dev/null 2>&1 || { echo "crosscheck: python3 is required" >&2; exit 1; }

# build/jamfe (the Makefile rule does not list examples/jamfe_inp.h: force
# a rebuild when the exporter is newer than the binary)
if [ -f "$root/build/jamfe" ] && [ "$root/examples/jamfe_inp.h" -nt "$root/build/jamfe" ]; then
    make -C "$root" -W examples/jamfe.c build/jamfe >/dev/null
else
    make -C "$root" build/jamfe >/dev/null
fi
jamfe="$root/build/jamfe"
mkdir -p "$OUT"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

# wall clock in seconds (GNU date: a python3 start-up, 0.45 s here, would be
# counted in the interval it closes)
now() { date +%s.%N; }

echo "crosscheck: layers RVE, --mesh $MESH, $POINTS increments per mode, CalculiX $ELEMENT (jamfe C3D8H)"
status=0
# mode and its strain: xy (interlayer sliding: yield at mu p), xz (in-plane
# shear, elastic), yy (compression across the layers)
for mode in $MODES; do
    case $mode in
        xy | xz) a=$STRAIN ;;
        yy) a=$(echo "-$STRAIN" | sed 's/^--//') ;;   # -(-x) = x
        *) echo "crosscheck: MODES takes xy, xz, yy (got $mode)" >&2; exit 1 ;;
    esac
    deck="$OUT/layers_$mode"
    rm -f "$deck.dat" "$deck.sta"
    JAMFE_INP_ELEMENT=$ELEMENT "$jamfe" --geometry layers --mesh "$MESH" --mode "$mode" --strain "$a" \
        --points "$POINTS" --export-inp "$deck.inp" --quiet
    t0=$(now)
    (cd "$OUT" && nice -n 10 ccx -i "layers_$mode" >"layers_$mode.log" 2>&1) || true
    t1=$(now)
    nice -n 10 "$jamfe" --geometry layers --mesh "$MESH" --mode "$mode" --strain "$a" --points "$POINTS" \
        --quiet >"$deck.csv"
    t2=$(now)
    tc=$(awk "BEGIN { printf \"%.2f\", $t1 - $t0 }")
    tj=$(awk "BEGIN { printf \"%.2f\", $t2 - $t1 }")
    echo
    echo "mode $mode, F^d - 1 to $a (deck $deck.inp):"
    if grep -q "ERROR" "$deck.log"; then
        echo "  CalculiX reported an error (see $deck.log):"
        grep -A2 "ERROR" "$deck.log" | head -6 | sed 's/^/    /'
    fi
    python3 "$here/compare.py" "$deck.inp" "$deck.dat" "$deck.csv" "$mode" "$tc" "$tj" || status=1
done
exit $status
