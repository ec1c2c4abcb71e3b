# The paper's Table 2 beside our greedy-evaluation capture rates (mean and 95% t-interval over
# seeds) at each checkpoint. Input: the checkpoints.dat that `pursuit sweep examples/table2.toml`
# leaves in OUT/plots/ (block 0 advanced, block 1 simple).
#   gnuplot -e "datafile='runs/table2/plots/checkpoints.dat'; outfile='docs/table2.png'" tools/plots/table2_vs_paper.gp
if (!exists("datafile")) datafile = 'checkpoints.dat'
if (!exists("outfile")) outfile = 'table2.png'
$paper << EOD
# checkpoint advanced simple
100 0.903 0.201
500 0.991 0.294
1000 0.994 0.352
10000 1.000 0.475
EOD
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 1000,600 noenhanced font ",10"
} else {
  set terminal png size 1000,600 noenhanced
}
set output outfile
if (!exists("plottitle")) plottitle = 'Table 2: capture rate with and without the Advanced Action Set (ours: greedy evaluation, 5 seeds)'
set title plottitle
set xlabel 'training rounds (log scale)'
set ylabel 'capture rate'
set logscale x
set xrange [70:14000]
set yrange [0:1.02]
set grid
set key outside right top
plot datafile index 0 using 1:2:3:4 with yerrorlines lw 2 pt 7 lc 1 title 'advanced, ours', \
     datafile index 1 using 1:2:3:4 with yerrorlines lw 2 pt 7 lc 2 title 'simple, ours', \
     datafile index 0 using 1:5 with linespoints lw 1 dt 3 pt 6 lc 1 title 'advanced, ours while training', \
     datafile index 1 using 1:5 with linespoints lw 1 dt 3 pt 6 lc 2 title 'simple, ours while training', \
     $paper using 1:2 with linespoints lw 2 dt 2 pt 5 lc rgb 'black' title 'advanced, paper', \
     $paper using 1:3 with linespoints lw 2 dt 2 pt 4 lc rgb 'gray40' title 'simple, paper'
