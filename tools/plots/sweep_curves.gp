# Capture rate against training rounds, one curve per condition with its 95% band across seeds.
# Called by `pursuit sweep` as: gnuplot -e "datafile='curves.dat'; outfile='x.png'; names='a b'" sweep_curves.gp
# curves.dat holds one block per condition (in the order of `names`): round mean lo hi seeds;
# seedsfile (optional) each seed's curve, drawn thin beneath the means.
if (!exists("datafile")) datafile = 'curves.dat'
if (!exists("outfile")) outfile = 'capture_rate.png'
if (!exists("names")) names = 'curve'
if (!exists("plottitle")) plottitle = 'capture rate of the trailing 100 training rounds (mean and 95% t-interval over seeds)'
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 1000,600 noenhanced font ",10"
} else {
  set terminal png size 1000,600 noenhanced
}
set output outfile
set title plottitle
set xlabel 'training rounds'
set ylabel 'capture rate'
set yrange [0:1.02]
set xrange [0:*]
set grid
set key outside below center horizontal
# Room for the key under the x label (gnuplot 5.4 sets the two on top of each other otherwise).
set bmargin 5
set datafile missing ''
n = words(names)
# With seedsfile (seeds.dat: one block per condition, one line per seed): each seed thin, beneath.
if (exists("seedsfile")) {
  plot for [i=1:n] seedsfile index (i-1) using 1:2 with lines lw 0.6 lc i dt 3 notitle, \
       for [i=1:n] datafile index (i-1) using 1:3:4 with filledcurves fs transparent solid 0.18 noborder lc i notitle, \
       for [i=1:n] datafile index (i-1) using 1:2 with lines lw 2 lc i title word(names, i)
} else {
  plot for [i=1:n] datafile index (i-1) using 1:3:4 with filledcurves fs transparent solid 0.18 noborder lc i notitle, \
       for [i=1:n] datafile index (i-1) using 1:2 with lines lw 2 lc i title word(names, i)
}
