set terminal pngcairo size 800,560
set output outfile
set datafile separator ','
set title 'Cost growth: time against pixels covered x walls per ray (2 threads)'
set xlabel 'pixels covered x walls per ray'
set ylabel 'seconds (median of 5)'
set key left top
set logscale xy
f(x) = 2.12643e-07*x + 1.0514
plot 'growth.csv' using (strcol(1) eq 'image' ? $3 : 1/0):4 every ::1 with points pt 7 ps 1.5 title 'image sizes 125..2001', \
     'growth.csv' using (strcol(1) eq 'grid' ? $3 : 1/0):4 every ::1 with points pt 5 ps 1.5 title 'synthetic grids 20^3..160^3', \
     f(x) with lines lw 2 title sprintf('linear fit, R^2 = 0.9335')
