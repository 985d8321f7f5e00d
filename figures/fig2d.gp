# Fig. 2d: the deformed super-cell of the layers for each of the 5
# independent modes at F^d_ij = delta_ij + 0.01 (top) and - 0.01 (bottom),
# drawn from the computed meshes (data/fig2d/*/<mode>.dat, written by
# build/snapshot). The master RVE is dark, its images light (the 7 images
# in front of the master are cut away so that it shows); the two shades
# tell the layers apart. y (the stacking direction) points up.
name = 'fig2d'
W = 1600
H = 760
load 'style.gp'
set datafile separator whitespace
# the displacement from the end of Step C is magnified (see the headers)
scale = system("sed -n 's/.*magnified \\([0-9.e+]*\\) times.*/\\1/p' data/fig2d/plus/xy.dat | head -1")

modes = 'xx yy xy xz yx'
set view equal xyz
set view 62, 28, 1.45
unset border
unset tics
unset grid
unset key
set xyplane 0
set style fill solid 1.0
set pm3d depthorder border lc rgb '#303030' lw 0.4
set lmargin 0
set rmargin 0
set tmargin 0
set bmargin 0
# colour group: master cell (image 13) or not, and the layer's parity
# (block 2 of a cell and block 1 of the cell above are one layer)
group(b, i) = 2 * (int(i) == 13) + (int(i) / 3 % 3 + int(b)) % 2
g(k) = group(column(4), column(5)) == k ? column(2) : NaN

set multiplot title sprintf("(d) super-cell at F^d_{ij} = {/Symbol d}_{ij} {/Symbol \261} 0.01: master RVE dark, images light (the octant in front of the master cut away)\ndisplacement from the end of Step C magnified %s times; y (stacking direction) up", scale)
do for [row = 0:1] {
    dir = row == 0 ? 'plus' : 'minus'
    sgn = row == 0 ? '+' : '-'
    do for [k = 1:5] {
        m = word(modes, k)
        f = sprintf('data/fig2d/%s/%s.dat', dir, m)
        set origin (k - 1) * 0.2, 0.46 * (1 - row)
        set size 0.2, 0.46
        set label 1 sprintf('F^d_{%s} = %s0.01', m, m[1:1] eq m[2:2] ? '1 '.sgn.' ' : sgn) at screen (k - 0.5) * 0.2, 0.46 * (1 - row) + 0.43 center font ',13'
        splot f using 1:(-$3):(g(0)) with polygons fc rgb '#e8e8e8', \
              f using 1:(-$3):(g(1)) with polygons fc rgb '#c4c4c4', \
              f using 1:(-$3):(g(2)) with polygons fc rgb '#8a8a8a', \
              f using 1:(-$3):(g(3)) with polygons fc rgb '#5a5a5a'
    }
}
unset multiplot
