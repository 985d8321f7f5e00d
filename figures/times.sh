#!/bin/sh
# times.sh DATA: the wall and CPU time of every unit of work (DATA/<run>/time,
# DATA/<run>/cpu) and their sums per figure. With make -jN the units overlap,
# so the sums are the serial cost of each figure, not the elapsed time of the
# whole make; on a busy machine the wall times grow, the CPU times do not.
set -u
d=$1
sum() {
    cat "$@" 2>/dev/null | awk '{ s += $1 } END { printf "%.0f", s }'
}
echo "figures: wall and CPU time of each run (s):"
for f in "$d"/*/*/time; do
    r=${f%/time}
    [ -f "$f" ] && printf '  %-26s %8s %8s\n' "${r#"$d"/}" "$(cat "$f")" "$(cat "$r/cpu" 2>/dev/null)"
done
for fig in "fig2ab layers-*" "fig2c fig2c" "fig2d fig2d" "fig4 square-*" "fig6 staggered-*"; do
    # shellcheck disable=SC2086 # (split into the figure and its run pattern)
    set -- $fig
    # shellcheck disable=SC2086
    echo "figures: $1: wall $(sum "$d"/$2/*/time) s, CPU $(sum "$d"/$2/*/cpu) s (sums over its runs)"
done
