# Shared style of the figures. Each script sets name, W, H (pixels) and
# loads this file; the caller chooses the format: gnuplot -e "fmt='svg'"
# (png, svg or pdf).
if (!exists("fmt")) fmt = 'png'
if (fmt eq 'svg') {
    set terminal svg size W, H font 'DejaVu Sans,12' background '#ffffff' enhanced
} else { if (fmt eq 'pdf') {
    set terminal pdfcairo size W / 100.0, H / 100.0 font 'DejaVu Sans,9' background '#ffffff' enhanced
} else {
    set terminal pngcairo size W, H font 'DejaVu Sans,12' background '#ffffff' enhanced
}}
set output sprintf('out/%s.%s', name, fmt)
set encoding utf8
set datafile separator comma
set datafile commentschars '#'

# the paper's colours for R = 0, 0.5 t, t: gray, blue, orange
c_R0 = '#7f7f7f'
c_R05 = '#1f5fbf'
c_R1 = '#f07f10'
# modes of the layer figures
c_xx = '#1f5fbf'
c_yy = '#d62728'
c_xy = '#2ca02c'
c_xz = '#9467bd'
c_yx = '#f07f10'

set style line 1 lw 2
set border lw 1
set grid lc '#dddddd' lw 1
set format y '%h'
set format x '%h'
set key noautotitle

# the panel CSVs: series,mode,Fd,s_over_E,end
sel(s) = strcol(1) eq s ? column(4) : NaN
selm(s, m) = (strcol(1) eq s && strcol(2) eq m) ? column(4) : NaN
ends(s) = (strcol(1) eq s && column(5) == 1) ? column(4) : NaN
endsm(s, m) = (strcol(1) eq s && strcol(2) eq m && column(5) == 1) ? column(4) : NaN
budg(s) = (strcol(1) eq s && column(5) == 2) ? column(4) : NaN
