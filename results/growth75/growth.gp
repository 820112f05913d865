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
plot "< grep ',paper,stored,' summary.csv" using 1:6:7:8 with yerrorlines title "paper's mode, stored planes, wall", \
     "< grep ',paper,computed,' summary.csv" using 1:6:7:8 with yerrorlines title "paper's mode, computed planes, wall", \
     "< grep ',default,stored,' summary.csv" using 1:6:7:8 with yerrorlines title "default mode, stored planes, wall", \
     "< grep ',default,computed,' summary.csv" using 1:6:7:8 with yerrorlines title "default mode, computed planes, wall", \
     2 with lines dt 2 title "target"
set output "memory.png"
set title "peak resident set per grid point"
set ylabel "bytes per point"
plot "< grep ',paper,stored,' summary.csv" using 1:15 with linespoints title "paper's mode, stored planes", \
     "< grep ',paper,computed,' summary.csv" using 1:15 with linespoints title "paper's mode, computed planes", \
     "< grep ',default,stored,' summary.csv" using 1:15 with linespoints title "default mode, stored planes", \
     "< grep ',default,computed,' summary.csv" using 1:15 with linespoints title "default mode, computed planes", \
     40 with lines dt 2 title "target, paper's mode", 48 with lines dt 3 title "target, default mode"
set output "crossing.png"
set title "cost per crossing (thread CPU time / crossings), 501 x 501, same view"
set ylabel "ns per crossing"
unset logscale y
plot "< grep ',paper,stored,' summary.csv" using 1:12:13:14 with yerrorlines title "paper's mode, stored planes", \
     "< grep ',paper,computed,' summary.csv" using 1:12:13:14 with yerrorlines title "paper's mode, computed planes", \
     "< grep ',default,stored,' summary.csv" using 1:12:13:14 with yerrorlines title "default mode, stored planes", \
     "< grep ',default,computed,' summary.csv" using 1:12:13:14 with yerrorlines title "default mode, computed planes"
