# Fig. 2c: layers, yield stress of mode xy over mu p, against the pressure
# p (mu = 0.6) and against the friction coefficient mu (p = 101 kPa).
name = 'fig2c'
W = 1100
H = 480
load 'style.gp'
C = 'out/fig2c.csv'
set multiplot layout 1, 2 title '(c) yield stress of the layers in F^d_{xy} shear'
set yrange [0:1.5]
set ytics 0.25
set format y '%g'
set format x '%g'
set ylabel 's_{yield} / ({/Symbol m} p)'
set key bottom right box opaque

set title 'against p ({/Symbol m} = 0.6)'
set xlabel 'p (kPa)'
set xrange [0:110]
plot 1 with lines dt 2 lc rgb '#000000' title 's_{yield} = {/Symbol m} p (paper)', \
     C using (strcol(1) eq 'p' ? $2 / 1000 : NaN):5 with linespoints pt 7 ps 1.5 lw 2 lc rgb c_xx title 'jamfe'

set title 'against {/Symbol m} (p = 101 kPa)'
set xlabel '{/Symbol m}'
set xrange [0:0.9]
plot 1 with lines dt 2 lc rgb '#000000' title 's_{yield} = {/Symbol m} p (paper)', \
     C using (strcol(1) eq 'mu' ? $3 : NaN):5 with linespoints pt 5 ps 1.5 lw 2 lc rgb c_yy title 'jamfe'
unset multiplot
