# speedup.gp -- written by pvolvis sweep bluntfin_sweep; redraw in this folder with: gnuplot speedup.gp
if (!exists("outfile")) outfile = "speedup.png"
set terminal pngcairo size 800,600 enhanced font "sans,11"
set output outfile
set title "bluntfin_sweep: speed-up vs processors (data files, 256 x 256, medians of 1)" noenhanced
set xlabel "Num Procs"
set ylabel "speed-up = T(1) / T(p), elapsed"
set grid
set key top left box opaque
set xrange [0.5:3.5]
set yrange [0:3.8]
set xtics 1
# the machine's cores: counts to the right are oversubscribed
set arrow 1 from 2.5, graph 0 to 2.5, graph 1 nohead dashtype 3 lc rgb "#e7298a"
set label 1 "oversubscribed: p > 2 cores" at 2.6, graph 0.04 left textcolor rgb "#e7298a" noenhanced
plot x title "ideal" with lines dashtype 2 lc rgb "gray40", \
     "sweep.dat" using 1:2 with lines lc rgb "#1b9e77" notitle, \
     "sweep.dat" using 1:($4 == 0 ? $2 : 1/0) with points pt 7 ps 1.4 lc rgb "#1b9e77" title "this run", \
     "sweep.dat" using 1:($4 == 1 ? $2 : 1/0) with points pt 4 ps 1.6 lc rgb "#e7298a" title "this run, oversubscribed (p > 2 cores)"
