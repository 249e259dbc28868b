set terminal pngcairo size 900,600 enhanced font 'sans,11'
set output 'phi_I_H1.png'
set datafile separator ','
set key outside right
set grid
labels = "H1/phi_G=0.782 H1/phi_G=0.787 H1/phi_G=0.792 H1/phi_G=0.797 H1/phi_G=0.71 H1/phi_G=0.75 "
set xlabel 'I_c'
set ylabel '{/Symbol f}_c'
ps=0.813; pm=0.28
gs=0.810540169; gm=0.296175331
set xrange [0:*]
plot for [k=0:3] 'series_H1.csv' using (column(1)==k && $8>0 ? $8 : NaN):4 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1)), 'steady_H1.csv' using 1:3 with points pt 6 ps 2 lc 'black' title 'steady', ps - pm*x with lines lw 2 lc 'black' title 'paper {/Symbol f}(I)', gs - gm*x with lines lw 2 dt 2 lc 'red' title 'granflow fit'
