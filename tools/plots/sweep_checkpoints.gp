# Greedy evaluation capture rate at each checkpoint (100, 500, 1000, 10000 training rounds), one
# line per condition with 95% t-interval error bars across seeds.
# Called by `pursuit sweep` as: gnuplot -e "datafile='checkpoints.dat'; outfile='x.png'; names='a b'" sweep_checkpoints.gp
# checkpoints.dat: one block per condition: checkpoint eval_mean eval_lo eval_hi train_mean train_lo train_hi
# (a mean of -1 means no evaluation rounds were run: such points fall below the y range).
if (!exists("datafile")) datafile = 'checkpoints.dat'
if (!exists("outfile")) outfile = 'checkpoints.png'
if (!exists("names")) names = 'condition'
if (!exists("plottitle")) plottitle = 'greedy evaluation capture rate at each checkpoint (mean and 95% t-interval over seeds)'
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 1000,600 noenhanced font ",10"
} else {
  set terminal png size 1000,600 noenhanced
}
set output outfile
set title plottitle
set xlabel 'training rounds (log scale)'
set ylabel 'capture rate'
set logscale x
# The axis fits the checkpoints that were run (a little room on each side).
set autoscale x
set offsets graph 0.06, graph 0.06, 0, 0
set yrange [0:1.02]
set grid
set key outside below center horizontal
n = words(names)
plot for [i=1:n] datafile index (i-1) using 1:2:3:4 with yerrorlines lw 2 pt 7 lc i title word(names, i)
