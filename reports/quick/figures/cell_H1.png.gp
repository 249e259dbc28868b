set terminal pngcairo size 1125,592 enhanced font 'sans,11'
set output 'cell_H1.png'
set size ratio -1
unset key
set xlabel 'x / d'
set ylabel 'y / d'
set xrange [-1:46]
set yrange [-1:23.7800786]
set arrow from 0,0 to 0,22.7800786 nohead dt 2 lc 'black'
set arrow from 45,0 to 45,22.7800786 nohead dt 2 lc 'black'
plot 'cell_H1.dat' using 1:2:3:4 with circles lc rgb variable fs solid 0.7 border
