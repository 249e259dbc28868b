set terminal pngcairo size 900,600 enhanced font 'sans,11'
set output 'mu_I_H1.png'
set datafile separator ','
set key outside right
set grid
labels = "H1/phi_G=0.782 H1/phi_G=0.787 H1/phi_G=0.792 H1/phi_G=0.797 H1/phi_G=0.71 H1/phi_G=0.75 "
set xlabel 'I_c'
set ylabel '{/Symbol m}_c'
mu1=0.277; mu2=0.85; I0=0.364
g1=0.260467059; g2=0.808064128; gI0=0.247778924
set xrange [0:*]
set yrange [0:*]
plot for [k=0:3] 'series_H1.csv' using (column(1)==k && $8>0 ? $8 : NaN):6 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1)), 'steady_H1.csv' using 1:2 with points pt 6 ps 2 lc 'black' title 'steady', mu1 + (mu2-mu1)/(1+I0/x) with lines lw 2 lc 'black' title 'paper {/Symbol m}(I)', g1 + (g2-g1)/(1+gI0/x) with lines lw 2 dt 2 lc 'red' title 'granflow fit'
