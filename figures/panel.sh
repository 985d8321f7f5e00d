#!/bin/sh
# panel.sh OUT.csv "TITLE" "MODES" SERIES=DIR[,DIR...] ...
#
# Gathers the curves of one figure panel into one CSV, the data the picture
# is drawn from: for each series (a label such as R0.5 or master) and each
# mode ij in MODES, the rows of DIR/ij.csv of every listed run directory
# (a tension run, a compression run, a zoomed run near the origin), with
#   series,mode,Fd,s_over_E,end
# Fd = F^d_ij - delta_ij, s_over_E = ds_ij / E (the stress component of the
# mode itself), end = 1 on the last row of a run that stopped before its
# target strain for want of convergence, 2 where it was stopped by the time
# budget (run.sh, BUDGET). The origin (Fd = 0, ds = 0 by
# definition of ds) is added to every curve. Rows are sorted by series, mode
# and Fd. The '#' header repeats the metadata of every source CSV (version,
# command, parameters, mesh, F^h).
set -u
out=$1 title=$2 modes=$3
shift 3
tmp=$out.tmp
{
    echo "# jamfe figure data: $title"
    echo "# columns: series,mode,Fd,s_over_E,end"
    echo "#   Fd = F^d_ij - delta_ij of the mode ij; s_over_E = ds_ij / E, ds = s - s^C the change of nominal"
    echo "#   stress from the end of Step C; end = 1: the run stopped here (no convergence beyond this point),"
    echo "#   end = 2: the run was stopped here by its time budget (it had converged so far)"
    echo "#   the origin row (0, 0) of each curve holds by definition of ds"
} >"$tmp"
rows=$out.rows
: >"$rows"
for spec in "$@"; do
    series=${spec%%=*}
    dirs=$(echo "${spec#*=}" | tr ',' ' ')
    for m in $modes; do
        found=0
        for d in $dirs; do
            f=$d/$m.csv
            [ -f "$f" ] || continue
            found=1
            why=$(sed -n "s/^$m //p" "$d/stopped" 2>/dev/null)
            awk -F, -v why="$why" -v series="$series" -v mode="$m" -v src="$f" -v meta="$tmp" -v rows="$rows" '
                BEGIN {
                    split("xx xy xz yx yy yz zx zy zz", names, " ")
                    for (k = 1; k <= 9; k++) if (names[k] == mode) col = k + 2
                    print "# source " src " (series " series ", mode " mode "):" >> meta
                }
                /^#/ {
                    print "#   " substr($0, 3) >> meta
                    if ($0 ~ /^# E /) { split($0, w, " "); E = w[3] }
                    if ($0 ~ /^# strain /) { split($0, w, " "); target = w[3] }
                    next
                }
                /^mode,/ { next }
                NF > 2 { n++; fd[n] = $2; s[n] = $col }
                END {
                    stopped = n == 0 || (fd[n] - target) ^ 2 > (1e-9 * target) ^ 2
                    code = !stopped ? 0 : why == "budget" ? 2 : 1
                    for (k = 1; k <= n; k++)
                        printf "%s,%s,%s,%.10g,%d\n", series, mode, fd[k], s[k] / E, k == n ? code : 0 >> rows
                    if (stopped)
                        print "#   -> stopped at F^d - 1 = " (n ? fd[n] : 0) " before the target " target \
                            (code == 2 ? " (time budget)" : " (no convergence)") >> meta
                }' "$f"
        done
        [ $found -eq 1 ] && echo "$series,$m,0,0,0" >>"$rows"
    done
done
echo "series,mode,Fd,s_over_E,end" >>"$tmp"
sort -t, -k1,1 -k2,2 -k3,3g "$rows" >>"$tmp"
rm -f "$rows"
mv "$tmp" "$out"
