# efficiency.gp -- pvolvis model: the model's efficiency over the paper's Tables 1-3
# and the measured sweeps.  Redraw here with: gnuplot efficiency.gp
if (!exists("outfile")) outfile = 'efficiency.png'
set terminal pngcairo size 1100,600 font 'sans,10'
set output outfile
set datafile separator ','
set title 'PVOLVIS efficiency: scaling model (table3, 501 x 501) and the paper' noenhanced
set xlabel 'processors'
set ylabel 'efficiency (speed-up / p)'
set xrange [0.5:36.5]
set yrange [0:1.1]
set grid
set key outside right top
plot 'model.csv' using 1:4 every ::1 with lines lw 2 lc rgb '#1b9e77' title 'model, dynamic (m\_next)', \
     'model.csv' using 1:7 every ::1 with lines lw 2 dt 2 lc rgb '#7570b3' title 'model, static interleave', \
     'model.csv' using 1:10 every ::1 with lines lw 2 dt 3 lc rgb '#e7298a' title 'model, MPI dynamic', \
     'paper.dat' index 0 using 1:2 with linespoints pt 7 ps 1.3 lc rgb '#d95f02' title 'paper Table 1 (SGI 4D/380)' noenhanced, \
     'paper.dat' index 1 using 1:2 with linespoints pt 5 ps 1.3 lc rgb '#66a61e' title 'paper Table 2 (SGI Onyx)' noenhanced, \
     'paper.dat' index 2 using 1:2 with linespoints pt 9 ps 1.5 lc rgb '#e6ab02' title 'paper Table 3 (SGI Challenge)' noenhanced, \
     'measured.dat' index 0 using 1:2 with points pt 1 ps 1 title 'measured here (2 cores), mpi_table1' noenhanced, \
     'measured.dat' index 1 using 1:2 with points pt 2 ps 1 title 'measured here (2 cores), table1' noenhanced, \
     'measured.dat' index 2 using 1:2 with points pt 3 ps 1 title 'measured here (2 cores), table2' noenhanced, \
     'measured.dat' index 3 using 1:2 with points pt 4 ps 1 title 'measured here (2 cores), table3' noenhanced
