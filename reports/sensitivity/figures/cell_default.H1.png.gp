set terminal pngcairo size 1125,581 enhanced font 'sans,11'
set output 'cell_default.H1.png'
set size ratio -1
unset key
set xlabel 'x / d'
set ylabel 'y / d'
set xrange [-1:46]
set yrange [-1:23.3264658]
set arrow from 0,0 to 0,22.3264658 nohead dt 2 lc 'black'
set arrow from 45,0 to 45,22.3264658 nohead dt 2 lc 'black'
plot 'cell_default.H1.dat' using 1:2:3:4 with circles lc rgb variable fs solid 0.7 border
