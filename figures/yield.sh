#!/bin/sh
# yield.sh OUT.csv DIR...
#
# Fig. 2c: the yield stress of the layers in xy shear, from each run
# directory's xy.csv. The yield stress is the plateau of ds_xy, taken as the
# mean over the rows in the second half of the strain range, and is reported
# over mu p. A run with mu = 0.6 belongs to the pressure sweep; one with
# p = 101 kPa to the friction sweep (the run with both is in both).
#   sweep,p,mu,plateau_over_E,yield_over_mup,rows
set -u
out=$1
shift
tmp=$out.tmp
{
    echo "# jamfe figure data: Fig. 2c, layers, yield stress of mode xy over mu p"
    echo "# columns: sweep,p,mu,plateau_over_E,yield_over_mup,rows"
    echo "#   sweep p: mu = 0.6, p varies; sweep mu: p = 101 kPa, mu varies"
    echo "#   plateau = mean of ds_xy over the rows with F^d_xy - 1 >= half the final strain; rows = their number"
} >"$tmp"
rows=$out.rows
: >"$rows"
for d in "$@"; do
    echo "# source $d/xy.csv:" >>"$tmp"
    awk -F, -v src="$d/xy.csv" -v meta="$tmp" -v rows="$rows" '
        /^#/ {
            print "#   " substr($0, 3) >> meta
            if ($0 ~ /^# E /) { split($0, w, " "); E = w[3]; p = w[7]; mu = w[9] }
            if ($0 ~ /^# strain /) { split($0, w, " "); target = w[3] }
            next
        }
        /^mode,/ { next }
        NF > 2 && $2 >= 0.5 * target { sum += $4; n++ }
        END {
            if (n == 0) { print "yield.sh: " src ": no rows in the second half" > "/dev/stderr"; exit 1 }
            y = sum / n
            if (mu == 0.6) printf "p,%s,%s,%.10g,%.8f,%d\n", p, mu, y / E, y / (mu * p), n >> rows
            if (p == 101000) printf "mu,%s,%s,%.10g,%.8f,%d\n", p, mu, y / E, y / (mu * p), n >> rows
        }' "$d/xy.csv" || exit 1
done
echo "sweep,p,mu,plateau_over_E,yield_over_mup,rows" >>"$tmp"
sort -t, -k1,1 -k2,2g -k3,3g "$rows" >>"$tmp"
rm -f "$rows"
mv "$tmp" "$out"
