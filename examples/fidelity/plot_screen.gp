# The screening of the fidelity study: each reading's greedy capture rate at the last checkpoint,
# for the three conditions, one panel per world. Input: summarise.py --dat FILE (block 0: the first
# sweep folder given, block 1: the second).
#   python3 examples/fidelity/summarise.py runs/fid-screen-base runs/fid-screen-paper --dat /tmp/screen.dat
#   gnuplot -e "datafile='/tmp/screen.dat'; outfile='docs/results/fidelity_screen.png'" examples/fidelity/plot_screen.gp
if (!exists("datafile")) datafile = 'screen.dat'
if (!exists("outfile")) outfile = 'fidelity_screen.png'
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 1400,900 noenhanced font ",10"
} else {
  set terminal png size 1400,900 noenhanced
}
set output outfile
set multiplot layout 2,1 title 'Screening: one reading at a time (greedy capture rate after 2,000 rounds, mean of seeds 1-5)'
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set yrange [0:1.05]
set grid ytics
set ylabel 'capture rate'
set xtics rotate by -30 nomirror
set key outside right top
set title "today's world (600 x 600, far range 200, N = 500)"
plot datafile index 0 using 2:xtic(1) title 'advanced' lc rgb '#1f77b4', \
     '' index 0 using 3 title 'simple' lc rgb '#ff7f0e', \
     '' index 0 using 4 title 'advanced, no formation' lc rgb '#2ca02c'
set title 'paper-like world (400 x 400, far range 400, N = 1000)'
plot datafile index 1 using 2:xtic(1) title 'advanced' lc rgb '#1f77b4', \
     '' index 1 using 3 title 'simple' lc rgb '#ff7f0e', \
     '' index 1 using 4 title 'advanced, no formation' lc rgb '#2ca02c'
unset multiplot
