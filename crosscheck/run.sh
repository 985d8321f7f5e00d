#!/bin/sh
# make crosscheck: jamfe against CalculiX on the same RVE decks (issues 8, 16).
#
# For the layered RVE (modes xy xz yy) and the fibre arrays (square and
# staggered, R = 0 and 0.5 t; modes xy yx zx and xx < 0), exports the deck
# (jamfe --export-inp: the master cell, the image copies its contacts reach,
# the fibre locks and springs), runs CalculiX's ccx on it, converts its summed
# dependent-node reactions to nominal stress (compare.py) and prints, per
# output point, jamfe's ds_ij, CalculiX's ds_ij, their relative difference
# and both wall times; the summary table goes to $OUT/summary.md.
# crosscheck/README.md explains every difference.
#
# Environment:
#   MESH      elements per t (default 4)
#   POINTS    increments of the mode (default 10)
#   STRAIN    |F^d_ij - delta_ij| at the end of the mode (default 0.002;
#             xx runs to -STRAIN; STRAIN=0.01 POINTS=50 for the long runs)
#   PASSES    contact passes of the deck: "1" (one pass, slope 2 eps_n: the
#             deck's default), "2" (both sides slaves, as jamfe) or "1 2"
#             (default "1 2": both, one table row each)
#   GEOMS     fibre cells, geometry:R (default
#             "square:0 square:0.5 staggered:0 staggered:0.5"; "" for none)
#   FMODES    fibre modes (default "xy yx zx xx")
#   LAYERS    1 (default): also the layered RVE in MODES; 0: not
#   MODES     layered-RVE modes (default "xy xz yy")
#   LPASSES   contact passes of the layers' decks (default "1": on their
#             matching interface both give the same stresses to 1e-4)
#   ELEMENT   CalculiX element, C3D8 (default) or C3D8I
#   TIMEOUT   seconds per CalculiX run before it is stopped (default 300)
#   OUT       work directory (default build/crosscheck)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
MESH=${MESH:-4}
POINTS=${POINTS:-10}
STRAIN=${STRAIN:-0.002}
PASSES=${PASSES:-1 2}
GEOMS=${GEOMS-square:0 square:0.5 staggered:0 staggered:0.5}
FMODES=${FMODES:-xy yx zx xx}
LAYERS=${LAYERS:-1}
MODES=${MODES:-xy xz yy}
ELEMENT=${ELEMENT:-C3D8}
TIMEOUT=${TIMEOUT:-300}
OUT=${OUT:-$root/build/crosscheck}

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

# build/jamfe from the sources of this tree (rebuilt: a binary newer than the
# sources may still come from others), and a copy that another build during
# the run cannot change
mkdir -p "$OUT"
make -C "$root" -W cli/jamfe_inp_write.h build/jamfe >/dev/null
jamfe="$OUT/jamfe"
cp "$root/build/jamfe" "$jamfe"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
# CalculiX's surfaces are faceted: jamfe's too when it has the choice
surface=""
if "$jamfe" --help 2>&1 | grep -q -- '--surface'; then surface="--surface faceted"; fi

# wall clock in seconds (GNU date: a python3 start-up, 0.45 s here, would be
# counted in the interval it closes)
now() { date +%s.%N; }
rev=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo "?")
dirty=$(git -C "$root" status --porcelain -- jamfe.h cli 2>/dev/null | head -1)

summary="$OUT/summary.md"
{
    echo "crosscheck at $rev${dirty:+ (with uncommitted changes)}, $(ccx -v 2>/dev/null | grep -i version | head -1 | sed 's/^ *//'),"
    echo "mesh $MESH, $POINTS increments to F^d - 1 = +-$STRAIN, CalculiX $ELEMENT, jamfe ${surface:-(default surface)}; times in s"
    echo
    echo "| cell | mode | passes | CalculiX s^C/p (xx yy zz) | F^d-1: jamfe / CalculiX ds (rel) | | | CalculiX | jamfe | ratio | note |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|"
} >"$summary"
status=0

# run_jamfe NAME MODE STRAIN JAMFE-ARGS... : jamfe's curve NAME.csv and its wall time (tj)
run_jamfe() {
    name=$1 mode=$2 a=$3
    shift 3
    t1=$(now)
    nice -n 10 "$jamfe" "$@" --mode "$mode" --strain "$a" --points "$POINTS" --quiet >"$OUT/$name.csv" || true
    t2=$(now)
    tj=$(awk "BEGIN { printf \"%.2f\", $t2 - $t1 }")
}

# run_ccx NAME MODE STRAIN PASSES CASE JAMFE-ARGS... : the deck NAME_pPASSES.inp,
# CalculiX on it, and the comparison with NAME.csv
run_ccx() {
    name=$1 mode=$2 a=$3 pass=$4 case=$5
    shift 5
    deck="$OUT/${name}_p$pass"
    rm -f "$deck.dat" "$deck.sta"
    if ! JAMFE_INP_ELEMENT=$ELEMENT JAMFE_INP_PASSES=$pass "$jamfe" "$@" --mode "$mode" --strain "$a" \
        --points "$POINTS" --export-inp "$deck.inp" --quiet; then
        echo "crosscheck: $name: the export failed" >&2
        status=1
        return
    fi
    t0=$(now)
    (cd "$OUT" && timeout "$TIMEOUT" nice -n 10 ccx -i "${name}_p$pass" >"${name}_p$pass.log" 2>&1) || true
    t1=$(now)
    tc=$(awk "BEGIN { printf \"%.2f\", $t1 - $t0 }")
    echo
    echo "$case: mode $mode, F^d - 1 to $a, $pass-pass deck ($deck.inp)"
    if grep -q "ERROR" "$deck.log"; then
        echo "  CalculiX reported an error (see $deck.log):"
        grep -A2 "ERROR" "$deck.log" | head -6 | sed 's/^/    /'
    fi
    python3 "$here/compare.py" "$deck.inp" "$deck.dat" "$OUT/$name.csv" "$mode" "$tc" "$tj" \
        --summary "$summary" --case "$case" --passes "$pass" || status=1
}

neg() { echo "-$1" | sed 's/^--//'; } # -(-x) = x

echo "crosscheck: mesh $MESH, $POINTS increments per mode, CalculiX $ELEMENT, jamfe ${surface:-default surface}, passes $PASSES"
if [ "$LAYERS" = 1 ]; then
    for mode in $MODES; do
        case $mode in
            xy | xz) a=$STRAIN ;;
            yy) a=$(neg "$STRAIN") ;; # positive F_yy opens the gap
            *) echo "crosscheck: MODES takes xy, xz, yy (got $mode)" >&2; exit 1 ;;
        esac
        run_jamfe "layers_$mode" "$mode" "$a" --geometry layers --mesh "$MESH"
        for pass in ${LPASSES:-1}; do
            run_ccx "layers_$mode" "$mode" "$a" "$pass" "layers" --geometry layers --mesh "$MESH"
        done
    done
fi
for g in $GEOMS; do
    geom=${g%%:*} R=${g#*:}
    for mode in $FMODES; do
        case $mode in
            xx | yy | zz) a=$(neg "$STRAIN") ;; # compression: positive strain opens the gaps
            *) a=$STRAIN ;;
        esac
        n="${geom}_R${R}_$mode"
        run_jamfe "$n" "$mode" "$a" --geometry "$geom" --R "$R" --mesh "$MESH" $surface
        for pass in $PASSES; do
            run_ccx "$n" "$mode" "$a" "$pass" "$geom R=$R" --geometry "$geom" --R "$R" --mesh "$MESH" $surface
        done
    done
done
echo
echo "summary ($summary):"
cat "$summary"
exit $status
