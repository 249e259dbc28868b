set terminal svg size 720,480 dynamic enhanced font 'sans,12'
set output 'phi_I_default.H1.svg'
set datafile separator ','
set key outside right
set grid
labels = "default/H1/phi_G=0.782 default/H1/phi_G=0.79 default/H1/phi_G=0.798 default/H1/phi_G=0.794 default/H1/phi_G=0.8 "
set xlabel 'I_c'
set ylabel '{/Symbol f}_c'
ps=0.813; pm=0.28
gs=0.811340745; gm=0.297778407
set xrange [0:*]
plot for [k=0:2] 'series_default.H1.csv' using (column(1)==k && $8>0 ? $8 : NaN):4 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1)), 'steady_default.H1.csv' using 1:3 with points pt 6 ps 2 lc 'black' title 'steady', ps - pm*x with lines lw 2 lc 'black' title 'paper {/Symbol f}(I)', gs - gm*x with lines lw 2 dt 2 lc 'red' title 'granflow fit'
