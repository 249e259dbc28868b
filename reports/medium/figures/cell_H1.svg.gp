set terminal svg size 900,456 dynamic enhanced font 'sans,12'
set output 'cell_H1.svg'
set size ratio -1
unset key
set xlabel 'x / d'
set ylabel 'y / d'
set xrange [-1:46]
set yrange [-1:22.8133339]
set arrow from 0,0 to 0,21.8133339 nohead dt 2 lc 'black'
set arrow from 45,0 to 45,21.8133339 nohead dt 2 lc 'black'
plot 'cell_H1.dat' using 1:2:3:4 with circles lc rgb variable fs solid 0.7 border
