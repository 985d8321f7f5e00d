#!/bin/sh
# CalculiX's layer curves through jamfe-compare, against jamfe's reference
# curves (issue 18; reference/README.md, docs/validating.md).
#
#   sh crosscheck/reference.sh            (about 3 min on two busy cores)
#
# Part 1 (EXISTING=1, the default): the CalculiX results `make crosscheck`
# left in build/crosscheck (mesh 4, 10 increments to +-0.002, faceted
# surfaces: the layers' xy, xz, yy decks, one contact pass; the square and
# staggered fibre decks with a reference, one and two passes) are converted
# to CSV (ccx_curve.py) and compared with reference/paper-*.csv.
# Part 2 (LONG=1, the default): fresh decks to +-0.01 in POINTS increments,
# the reference's whole range, for the cases in CASES and the parameter sets
# in SETS, exported by the CLI that computed the references
# (build/reference/jamfe when it exists, else build/jamfe).
#
# Environment: MESH (4), POINTS (20), CASES ("xy yx xz yy-comp xx-comp
# yy-tens"), SETS ("paper alt"), EXISTING (1), LONG (1), REUSE (1: a curve
# already converted in OUT is compared again, CalculiX not rerun), TIMEOUT
# (600 s per CalculiX run), OUT (build/crosscheck-reference), COMPARE
# (build/jamfe-compare, built from tools/jamfe_compare.c when missing),
# APPEND (0; 1: add rows to OUT/table.md instead of starting it again).
# Writes OUT/table.md: one row per curve, the tool's summary for the mode's
# own component. The table in crosscheck/README.md:
#   sh crosscheck/reference.sh
#   EXISTING=0 APPEND=1 MESH=8 SETS=paper CASES=yy-comp TIMEOUT=1500 sh crosscheck/reference.sh
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
MESH=${MESH:-4}
POINTS=${POINTS:-20}
CASES=${CASES:-xy yx xz yy-comp xx-comp yy-tens}
SETS=${SETS:-paper alt}
EXISTING=${EXISTING:-1}
LONG=${LONG:-1}
REUSE=${REUSE:-1}
APPEND=${APPEND:-0}
TIMEOUT=${TIMEOUT:-600}
OUT=${OUT:-$root/build/crosscheck-reference}
COMPARE=${COMPARE:-$root/build/jamfe-compare}
mkdir -p "$OUT"
if [ ! -x "$COMPARE" ]; then
    gcc -std=c99 -O2 "$root/tools/jamfe_compare.c" -o "$COMPARE" -lm || exit 1
fi
jamfe=$root/build/reference/jamfe
[ -x "$jamfe" ] || jamfe=$root/build/jamfe
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
table=$OUT/table.md
if [ "$APPEND" != 1 ] || [ ! -f "$table" ]; then
    {
        echo "| CalculiX run | reference | points compared | max \\|d\\|/u | rms d/u | max \\|d\\| | in units of | worst at F^d | jamfe-compare |"
        echo "|---|---|---|---|---|---|---|---|---|"
    } >"$table"
fi

# row LABEL REF CSV MODE: jamfe-compare on the mode's component, one table row
row() {
    label=$1 ref=$2 csv=$3 mode=$4
    "$COMPARE" "$ref" "$csv" --only "$mode" >"$csv.cmp" 2>&1
    rc=$?
    case $rc in 0) verdict="agrees (0)" ;; 1) verdict="differs (1)" ;; *) verdict="bad input ($rc)" ;; esac
    awk -v label="$label" -v ref="$(basename "$ref" .csv)" -v mode="$mode" -v verdict="$verdict" '
        /^summary:/ { pts = $2 " of " $4; s = 1; next }
        s && $1 == mode {
            unit = $7; at = $8; if ($7 == "mu") { unit = "mu p"; at = $9 }
            printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", label, ref, pts, $3, $4, $5, unit, at, verdict
            done = 1 }
        END { if (!done) printf "| %s | %s | - | - | - | - | - | - | %s |\n", label, ref, verdict }' "$csv.cmp" >>"$table"
    echo "$label vs $(basename "$ref"): $verdict"
}

if [ "$EXISTING" = 1 ]; then
    # deck (under build/crosscheck), mode, reference case
    for e in layers_xy_p1:xy:layers-xy layers_xz_p1:xz:layers-xz layers_yy_p1:yy:layers-yy-comp \
        square_R0_xy_p1:xy:square-R0-xy square_R0_xy_p2:xy:square-R0-xy \
        square_R0_yx_p1:yx:square-R0-yx square_R0_yx_p2:yx:square-R0-yx \
        square_R0_zx_p1:zx:square-R0-zx square_R0_zx_p2:zx:square-R0-zx \
        square_R0_xx_p1:xx:square-R0-xx-comp square_R0_xx_p2:xx:square-R0-xx-comp \
        staggered_R0_xy_p2:xy:staggered-R0-xy staggered_R0_yx_p2:yx:staggered-R0-yx \
        staggered_R0_zx_p2:zx:staggered-R0-zx staggered_R0_xx_p2:xx:staggered-R0-xx-comp \
        square_R0.5_xy_p2:xy:square-R0.5-xy square_R0.5_zx_p2:zx:square-R0.5-zx \
        square_R0.5_xx_p2:xx:square-R0.5-xx-comp \
        staggered_R0.5_xy_p2:xy:staggered-R0.5-xy staggered_R0.5_yx_p2:yx:staggered-R0.5-yx \
        staggered_R0.5_zx_p2:zx:staggered-R0.5-zx staggered_R0.5_xx_p2:xx:staggered-R0.5-xx-comp; do
        d=${e%%:*} rest=${e#*:}
        m=${rest%%:*} rc=${rest#*:}
        deck=$root/build/crosscheck/$d
        ref=$root/reference/paper-$rc.csv
        if [ ! -f "$deck.dat" ] || [ ! -f "$ref" ]; then
            echo "crosscheck/reference.sh: $deck.dat or $ref missing (make crosscheck; make reference)"
            continue
        fi
        sign=""; [ "$m" = xx ] || [ "$m" = yy ] && sign=-
        python3 "$here/ccx_curve.py" "$deck.inp" "$deck.dat" "$m" "$OUT/existing_$d.csv" &&
            row "make crosscheck: $(echo "$d" | sed 's/_p1$/, 1 pass/; s/_p2$/, 2 passes/; s/_/ /g'), mesh 4, 10 incr. to ${sign}0.002" \
                "$ref" "$OUT/existing_$d.csv" "$m"
    done
fi

if [ "$LONG" = 1 ]; then
    command -v ccx >/dev/null 2>&1 || { echo "crosscheck/reference.sh: ccx missing (apt-get install calculix-ccx)"; exit 1; }
    for set in $SETS; do
        case $set in
            paper) par="--E 2e9 --nu 0.42 --p 101e3 --mu 0.6" ;;
            alt) par="--E 200e6 --nu 0.3 --p 50e3 --mu 0.3" ;;
            *) echo "crosscheck/reference.sh: SETS takes paper, alt" >&2; exit 1 ;;
        esac
        for c in $CASES; do
            m=${c%%-*}
            case $c in *-comp) a=-0.01 ;; *) a=0.01 ;; esac
            name=${set}_layers_${c}_m$MESH
            ref=$root/reference/$set-layers-$c.csv
            [ -f "$ref" ] || { echo "crosscheck/reference.sh: $ref missing (make reference)"; continue; }
            if [ "$REUSE" = 1 ] && [ -s "$OUT/$name.csv" ] && [ -s "$OUT/$name.time" ]; then
                row "$set: layers $c, mesh $MESH, $POINTS incr. to $a ($(cat "$OUT/$name.time") s)" "$ref" \
                    "$OUT/$name.csv" "$m"
                continue
            fi
            # shellcheck disable=SC2086
            if ! JAMFE_INP_PASSES=1 "$jamfe" --geometry layers --mesh "$MESH" $par --mode "$m" --strain "$a" \
                --points "$POINTS" --export-inp "$OUT/$name.inp" --quiet; then
                echo "$name: the export failed"
                continue
            fi
            rm -f "$OUT/$name.dat"
            t0=$(date +%s)
            (cd "$OUT" && timeout "$TIMEOUT" nice -n 10 ccx -i "$name" >"$name.log" 2>&1) || true
            t1=$(date +%s)
            echo $((t1 - t0)) >"$OUT/$name.time"
            if python3 "$here/ccx_curve.py" "$OUT/$name.inp" "$OUT/$name.dat" "$m" "$OUT/$name.csv"; then
                row "$set: layers $c, mesh $MESH, $POINTS incr. to $a ($((t1 - t0)) s)" "$ref" "$OUT/$name.csv" "$m"
            else
                echo "| $set: layers $c, mesh $MESH | $(basename "$ref" .csv) | - | - | - | - | - | - | CalculiX stopped |" >>"$table"
            fi
        done
    done
fi
echo
cat "$table"
