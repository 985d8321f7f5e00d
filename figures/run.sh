#!/bin/sh
# run.sh JAMFE DIR "MODES" [jamfe options...]
#
# One unit of work of the figure sweep: the CLI runs Step C once and then
# every mode in MODES, each branching from that state, into DIR (DIR/<mode>.csv
# with the metadata header, DIR/stepC.state). Progress goes to DIR/run.log.
#
# The CLI stops at the first mode that does not converge (exit 3, the rows
# it reached kept). The modes after it were not run, so they are run in a
# new process until every mode has its CSV; that process starts from the
# restart file DIR/stepC.state (--restart) when the CLI has the option, else
# it recomputes Step C (same model, same state).
#
# BUDGET (environment, seconds, 0 = none): CPU time allowed to one mode
# (CPU, not wall time, so that a busy machine does not change the result).
# A mode still running after it is stopped (the CLI is killed; the rows it
# reached are kept, as the CLI writes each row when it converges) and the
# remaining modes go on in a new process.
#
# DIR/stopped lists the modes that stopped early, "mode convergence" or
# "mode budget"; DIR/time and DIR/cpu are the wall and CPU time of the
# unit; DIR/done marks it complete.
set -u
jamfe=$1 dir=$2 todo=$3
shift 3
budget=${BUDGET:-0}
rm -rf "$dir"
mkdir -p "$dir"
log=$dir/run.log
: >"$dir/stopped"
t0=$(date +%s.%N)
echo "figures: $dir: started ($*)"
n=0 restart=""
"$jamfe" --help 2>/dev/null | grep -q -e '--restart' && can_restart=1 || can_restart=0
while [ -n "$todo" ]; do
    n=$((n + 1))
    part=$dir/run.$n.log
    echo "== $jamfe $* --mode $todo --out $dir $restart" >"$part"
    # shellcheck disable=SC2086
    "$jamfe" "$@" --mode $todo --out "$dir" $restart >>"$part" 2>&1 &
    pid=$!
    cur="" since=0 why=convergence
    if [ "$budget" -gt 0 ]; then
        while kill -0 $pid 2>/dev/null; do
            sleep 1
            m=$(sed -n 's/^jamfe: mode \([a-z]*\) to .*/\1/p' "$part" | tail -n 1)
            now=$(ps -o times= -p $pid 2>/dev/null | tr -d ' ') # CPU seconds of the CLI
            [ -n "$now" ] || continue
            if [ "$m" != "$cur" ]; then
                cur=$m since=$now
            elif [ -n "$cur" ] && [ $((now - since)) -gt "$budget" ]; then
                echo "figures: $dir: mode $cur over the budget of $budget CPU s: stopped" | tee -a "$part"
                kill $pid 2>/dev/null
                why=budget
                break
            fi
        done
    fi
    wait $pid 2>/dev/null
    rc=$?
    cat "$part" >>"$log"
    rm -f "$part"
    [ $rc -eq 0 ] && break
    if [ $rc -ne 3 ] && [ $why != budget ]; then
        echo "figures: $dir: jamfe failed with status $rc (see $log)" >&2
        exit 1
    fi
    left="" last=""
    for m in $todo; do
        if [ -f "$dir/$m.csv" ]; then last=$m; else left="$left $m"; fi
    done
    [ -n "$last" ] && echo "$last $why" >>"$dir/stopped" # the last mode written is the one that stopped
    left=${left# }
    if [ "$left" = "$todo" ]; then # nothing written: Step C itself failed
        echo "figures: $dir: no mode could be run (see $log)" >&2
        exit 1
    fi
    todo=$left
    [ "$can_restart" -eq 1 ] && [ -f "$dir/stepC.state" ] && restart="--restart $dir/stepC.state"
done
t1=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f\n", b - a }' >"$dir/time"
# CPU time of the CLI processes (user + system of this shell's children)
times >"$dir/cpu" # (a builtin in a pipe would run in a subshell and see no children)
awk 'END { s = 0; for (i = 1; i <= 2; i++) { split($i, w, "m"); s += w[1] * 60 + w[2] } printf "%.1f\n", s }' "$dir/cpu" >"$dir/cpu.tmp"
mv "$dir/cpu.tmp" "$dir/cpu"
st=$(tr '\n' ' ' <"$dir/stopped")
echo "figures: $dir: done in $(cat "$dir/time") s (CPU $(cat "$dir/cpu") s)${st:+ (stopped early: $st)}"
touch "$dir/done"
