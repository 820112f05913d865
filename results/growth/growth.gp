set terminal pngcairo size 800,560
set datafile separator ","
set key top left
set logscale x
set grid
set xlabel "grid points"
set output "setup.png"
set title "set-up (read, field, face planes, mode data, item buffer) on 2 threads, median of rounds"
set ylabel "seconds"
set logscale y
plot "< grep ',paper,' summary.csv" using 1:5:6:7 with yerrorlines title "paper's mode, wall", \
     "< grep ',default,' summary.csv" using 1:5:6:7 with yerrorlines title "default mode, wall", \
     "< grep ',paper,' summary.csv" using 1:9 with linespoints title "paper's mode, CPU", \
     "< grep ',default,' summary.csv" using 1:9 with linespoints title "default mode, CPU"
set output "memory.png"
set title "peak resident set per grid point"
set ylabel "bytes per point"
unset logscale y
plot "< grep ',paper,' summary.csv" using 1:14 with linespoints title "paper's mode", \
     "< grep ',default,' summary.csv" using 1:14 with linespoints title "default mode", \
     40 with lines dt 2 title "target, paper's mode", 48 with lines dt 3 title "target, default mode"
set output "crossing.png"
set title "cost per crossing (thread CPU time / crossings), 501 x 501, same view"
set ylabel "ns per crossing"
plot "< grep ',paper,' summary.csv" using 1:11:12:13 with yerrorlines title "paper's mode", \
     "< grep ',default,' summary.csv" using 1:11:12:13 with yerrorlines title "default mode"
