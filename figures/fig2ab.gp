# Fig. 2a-b: layers, nominal stress change / E against F^d, super-cell
# (lines) and master cell only (markers); inset: the pre-yield regime of
# the sliding modes xy and yx.
name = 'fig2ab'
W = 1400
H = 620
load 'style.gp'
A = 'out/fig2a.csv'
B = 'out/fig2b.csv'
mup = 0.6 * 5.05e-5   # mu p / E
# markers at the points of the +-0.01 runs only (multiples of 5e-4; the zoom
# runs near the origin are drawn in the inset)
onmain(x) = (q = x / 5e-4, abs(q - floor(q + 0.5)) < 1e-6)
mk(s, m) = onmain(column(3)) ? selm(s, m) : NaN

set multiplot
set xlabel 'F^d_{ij} - {/Symbol d}_{ij}'
set xrange [-0.0105:0.0105]
set xtics 0.005
set format x '%g'

# (a) normal modes xx, yy
set origin 0, 0
set size 0.5, 1
set title '(a) normal modes F^d_{xx}, F^d_{yy}'
set ylabel 's_{ij} / E'
set key bottom right box opaque
plot A using 3:(selm('super', 'xx')) with lines lw 4 lc rgb c_xx title 'xx  super-cell', \
     A using 3:(mk('master', 'xx')) with points pt 6 ps 1.2 lc rgb c_xx title 'xx  master RVE', \
     A using 3:(selm('super', 'yy')) with lines lw 2 lc rgb c_yy title 'yy  super-cell', \
     A using 3:(mk('master', 'yy')) with points pt 4 ps 1.2 lc rgb c_yy title 'yy  master RVE'

# (b) shear modes xy, xz, yx
set origin 0.5, 0
set title '(b) shear modes F^d_{xy}, F^d_{xz}, F^d_{yx}'
set key bottom right box opaque
plot B using 3:(selm('super', 'xz')) with lines lw 2 lc rgb c_xz title 'xz  super-cell', \
     B using 3:(mk('master', 'xz')) with points pt 8 ps 1.2 lc rgb c_xz title 'xz  master RVE', \
     B using 3:(selm('super', 'xy')) with lines lw 2 lc rgb c_xy title 'xy  super-cell', \
     B using 3:(mk('master', 'xy')) with points pt 6 ps 1.2 lc rgb c_xy title 'xy  master RVE', \
     B using 3:(selm('super', 'yx')) with lines lw 2 lc rgb c_yx title 'yx  super-cell', \
     B using 3:(mk('master', 'yx')) with points pt 4 ps 1.2 lc rgb c_yx title 'yx  master RVE'

# inset of (b): zoom on the origin, where xy and yx yield at mu p
set origin 0.585, 0.53
set size 0.2, 0.34
unset title
unset key
set xrange [0:0.001]
set yrange [0:4e-5]
set xtics 0.0005 font ',9'
set ytics 1e-5 font ',9'
set xlabel 'zoom: F^d - {/Symbol d}' font ',9' offset 0, 0.5
set ylabel ''
set object 1 rectangle from graph 0, 0 to graph 1, 1 behind fc rgb '#ffffff' fs solid noborder
set label 1 '{/Symbol m}p' at graph 0.85, first mup * 1.12 font ',9'
plot mup with lines dt 2 lc rgb '#000000', \
     B using 3:(selm('super', 'xz')) with lines lw 2 lc rgb c_xz, \
     B using 3:(selm('super', 'xy')) with lines lw 2 lc rgb c_xy, \
     B using 3:(selm('master', 'xy')) with points pt 6 ps 0.8 lc rgb c_xy, \
     B using 3:(selm('super', 'yx')) with lines lw 2 lc rgb c_yx, \
     B using 3:(selm('master', 'yx')) with points pt 4 ps 0.8 lc rgb c_yx
unset multiplot
