# efficiency.gp -- written by pvolvis sweep bluntfin_sweep; redraw in this folder with: gnuplot efficiency.gp
if (!exists("outfile")) outfile = "efficiency.png"
set terminal pngcairo size 800,600 enhanced font "sans,11"
set output outfile
set title "bluntfin_sweep: efficiency vs processors (data files, 256 x 256, medians of 1)" noenhanced
set xlabel "Num Procs"
set ylabel "efficiency = speed-up / p"
set grid
set key bottom left box opaque
set xrange [0.5:3.5]
set yrange [0:1.1]
set xtics 1
# the machine's cores: counts to the right are oversubscribed
set arrow 1 from 2.5, graph 0 to 2.5, graph 1 nohead dashtype 3 lc rgb "#e7298a"
set label 1 "oversubscribed: p > 2 cores" at 2.6, graph 0.96 left textcolor rgb "#e7298a" noenhanced
plot 1 title "ideal" with lines dashtype 2 lc rgb "gray40", \
     "sweep.dat" using 1:3 with lines lc rgb "#1b9e77" notitle, \
     "sweep.dat" using 1:($4 == 0 ? $3 : 1/0) with points pt 7 ps 1.4 lc rgb "#1b9e77" title "this run", \
     "sweep.dat" using 1:($4 == 1 ? $3 : 1/0) with points pt 4 ps 1.6 lc rgb "#e7298a" title "this run, oversubscribed (p > 2 cores)"
