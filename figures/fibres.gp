# Figs. 4 and 6 (loaded by fig4.gp and fig6.gp, which set name, geo, fig
# and label): (a) the three RVEs, z = 0 cross-section of the computed
# meshes, R = 0 (gray), 0.5 t (blue), t (orange), each with its 8 in-plane
# neighbours (lighter) and the cell outline; (b)-(j) s_ij / E against
# F^d_ij - delta_ij for the 9 modes, with a zoom on the pre-yield regime of
# the shear modes. A cross marks the last point of a run that stopped
# (no convergence beyond it), a circle one that its time budget stopped.
W = 1500
H = 1780
load 'style.gp'

modes = 'xx xy xz yx yy yz zx zy zz'
letters = 'b c d e f g h i j'
Rs = 'R0 R0.5 R1'
array Rl[3] = ['R = 0', 'R = 0.5 t', 'R = t']
array col[3] = [c_R0, c_R05, c_R1]
array tint[3] = ['#d9d9d9', '#b4c8ec', '#fbd2aa']
mup = 0.6 * 5.05e-5   # mu p / E
top = 0.2             # height of row (a)

set multiplot title sprintf("Fig. %s: %s, p = 101 kPa, {/Symbol m} = 0.6 (jamfe, mesh 4 per t)\n{/*0.8 insets: zoom on F^d up to 10^{-3}, dashed {/Symbol m}p; a cross marks where a run stopped (no convergence beyond), a circle where its time budget ended it}", fig, label) font ',15'

# ---- (a) the RVEs
set datafile separator whitespace
unset grid
unset key
set size ratio -1
do for [k = 1:3] {
    f = sprintf('data/sketch/%s-%s.dat', geo, word(Rs, k))
    stats f using 1:($4 == 13 ? $2 : NaN) nooutput
    y0 = STATS_min_y
    y1 = STATS_max_y
    stats f using ($4 == 13 ? $1 : NaN):2 nooutput
    x0 = STATS_min_x
    x1 = STATS_max_x
    set object 1 rectangle from x0, y0 to x1, y1 front fs empty border lc rgb '#000000' lw 2 dt 2
    if (geo eq 'staggered') {
        # the paper's RVE: the parallelogram through four fibre centres
        c = x1 - x0
        set object 3 polygon from x0, y0 to x0 + c, y0 to x0 + 1.5 * c, y0 + c to x0 + 0.5 * c, y0 + c to x0, y0 \
            front fs empty border lc rgb '#000000' lw 1.5 dt 3
    }
    set origin (k - 1) / 3.0, 1 - top - 0.045
    set size 1 / 3.0, top
    set title sprintf('%s%s', k == 1 ? (geo eq 'staggered' ? "(a) RVEs (dashed: jamfe's cell,\ndotted: the paper's), " : '(a) RVEs (dashed: master cell), ') : '', Rl[k])
    set xrange [x0 - 0.35 * (x1 - x0):x1 + 0.35 * (x1 - x0)]
    set yrange [y0 - 0.35 * (y1 - y0):y1 + 0.35 * (y1 - y0)]
    unset tics
    unset border
    plot f using 1:2:($4 == 13 ? 1 : NaN) with polygons fs solid 1.0 border lc rgb '#303030' fc rgb col[k], \
         f using 1:2:($4 != 13 ? 1 : NaN) with polygons fs solid 1.0 border lc rgb '#a0a0a0' fc rgb tint[k]
    unset object 1
    unset object 3
}

# ---- (b)-(j) the 9 modes
set datafile separator comma
set size noratio
set border
set tics
set grid
set format y '%h'
set format x '%g'
set xtics 0.005
set autoscale y
pw = 1 / 3.0
ph = (1 - top - 0.05) / 3.0
do for [k = 1:9] {
    m = word(modes, k)
    normal = m[1:1] eq m[2:2]
    f = sprintf('out/%s%s.csv', name, word(letters, k))
    row = (k - 1) / 3
    colm = (k - 1) % 3
    set origin colm * pw, (2 - row) * ph
    set size pw, ph
    set title sprintf('(%s) F^d_{%s}', word(letters, k), m)
    set xlabel sprintf(normal ? 'F^d_{%s} - 1' : 'F^d_{%s}', m) font '' offset 0, 0.3
    set ylabel sprintf('s_{%s} / E', m) offset 1, 0
    set xrange [normal ? -0.0105 : 0 : 0.0105]
    # shear panels: head room above the curves for the inset
    set autoscale y
    stats f using 3:4 nooutput
    lo = STATS_min_y < 0 ? STATS_min_y : 0
    hi = STATS_max_y
    if (normal) {
        set yrange [lo - 0.05 * (hi - lo):hi + 0.05 * (hi - lo)]
    } else {
        set yrange [lo - 0.03 * (hi - lo):hi + 0.95 * (hi - lo)]
    }
    if (k == 1) {
        set key bottom right box opaque
    } else {
        unset key
    }
    plot for [r = 1:3] f using 3:(sel(word(Rs, r))) with lines lw 2 lc rgb col[r] title Rl[r], \
         for [r = 1:3] f using 3:(ends(word(Rs, r))) with points pt 2 ps 2.5 lw 3 lc rgb col[r], \
         for [r = 1:3] f using 3:(budg(word(Rs, r))) with points pt 6 ps 2.5 lw 3 lc rgb col[r]
    if (!normal) {
        # inset: the pre-yield regime, F^d - 1 up to 1e-3
        set origin colm * pw + 0.5 * pw, (2 - row) * ph + 0.5 * ph
        set size 0.46 * pw, 0.41 * ph
        unset title
        unset key
        set xrange [0:0.001]
        set yrange [0:*]
        set xtics 0.001 font ',9'
        set mxtics 2
        set ytics font ',9'
        set xlabel 'zoom' font ',9' offset 0, 0.8
        set ylabel ''
        set object 2 rectangle from graph 0, 0 to graph 1, 1 behind fc rgb '#ffffff' fs solid noborder
        plot mup with lines dt 2 lc rgb '#000000', \
             for [r = 1:3] f using 3:(sel(word(Rs, r))) with linespoints pt 7 ps 0.4 lw 1.5 lc rgb col[r], \
             for [r = 1:3] f using 3:(ends(word(Rs, r))) with points pt 2 ps 2 lw 3 lc rgb col[r], \
             for [r = 1:3] f using 3:(budg(word(Rs, r))) with points pt 6 ps 2 lw 3 lc rgb col[r]
        unset object 2
        set xtics 0.005 font ''
        set ytics font ''
    }
}
unset multiplot
