# pvolvis accuracy: time per ray against colour RMSE (gnuplot accuracy.gp; outfile='x.png' to rename)
if (!exists("outfile")) outfile = 'accuracy.png'
set terminal pngcairo noenhanced size 1500,650 font ',10'
set output outfile
set multiplot layout 1,3 title 'pvolvis accuracy: speed against error (167 x 167; reference: patch, trilinear at unit/32, 64 rays per pixel; labels: the Pareto front)'
set logscale xy
set grid
set xlabel 'image time, s (1 thread)'
set ylabel 'colour RMSE against the reference'
set key bottom left
set offsets graph 0.02, graph 0.12, graph 0.05, graph 0.05
set yrange [*:1]
peers = int(system("test -s peer.dat && echo 1 || echo 0"))
peer0 = peers ? ", 'peer.dat' index 0 using 2:3 with points pt 5 ps 1.4 lc rgb '#e08000' title 'VTK (make accuracy-peer)', '' index 0 using 2:3:4 with labels offset char 0.8,-0.7 left font ',8' tc rgb '#a05000' notitle" : ""
peer1 = peers ? ", 'peer.dat' index 1 using 2:3 with points pt 5 ps 1.4 lc rgb '#e08000' title 'VTK (make accuracy-peer)', '' index 1 using 2:3:4 with labels offset char 0.8,-0.7 left font ',8' tc rgb '#a05000' notitle" : ""
peer2 = peers ? ", 'peer.dat' index 2 using 2:3 with points pt 5 ps 1.4 lc rgb '#e08000' title 'VTK (make accuracy-peer)', '' index 2 using 2:3:4 with labels offset char 0.8,-0.7 left font ',8' tc rgb '#a05000' notitle" : ""
set title 'bluntfin'
plot 'accuracy.dat' index 0 using 2:3 with points pt 7 ps 1.2 lc rgb '#3060c0' title 'modes', \
     '' index 3 using 2:3 with linespoints lw 2 pt 6 ps 2 lc rgb '#d03020' title 'Pareto front', \
     '' index 3 using 2:($3*(int(column(0))%2 ? 0.72 : 1.25)):5 with labels offset char 0.6,0 left font ',9' tc rgb '#a01010' notitle, \
     0.00392157 with lines dt 2 lc rgb '#208020' title sprintf('threshold (RMSE %.2g)', 0.00392157) @peer0
set title 'synthetic'
plot 'accuracy.dat' index 1 using 2:3 with points pt 7 ps 1.2 lc rgb '#3060c0' title 'modes', \
     '' index 4 using 2:3 with linespoints lw 2 pt 6 ps 2 lc rgb '#d03020' title 'Pareto front', \
     '' index 4 using 2:($3*(int(column(0))%2 ? 0.72 : 1.25)):5 with labels offset char 0.6,0 left font ',9' tc rgb '#a01010' notitle, \
     0.00392157 with lines dt 2 lc rgb '#208020' title sprintf('threshold (RMSE %.2g)', 0.00392157) @peer1
set title 'twisted (synthetic fallback)'
plot 'accuracy.dat' index 2 using 2:3 with points pt 7 ps 1.2 lc rgb '#3060c0' title 'modes', \
     '' index 5 using 2:3 with linespoints lw 2 pt 6 ps 2 lc rgb '#d03020' title 'Pareto front', \
     '' index 5 using 2:($3*(int(column(0))%2 ? 0.72 : 1.25)):5 with labels offset char 0.6,0 left font ',9' tc rgb '#a01010' notitle, \
     0.00392157 with lines dt 2 lc rgb '#208020' title sprintf('threshold (RMSE %.2g)', 0.00392157) @peer2
unset multiplot
