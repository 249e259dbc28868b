set terminal pngcairo size 900,600 enhanced font 'sans,11'
set output 'mu_I_default.H1.png'
set datafile separator ','
set key outside right
set grid
labels = "default/H1/phi_G=0.782 default/H1/phi_G=0.79 default/H1/phi_G=0.798 default/H1/phi_G=0.794 default/H1/phi_G=0.8 "
set xlabel 'I_c'
set ylabel '{/Symbol m}_c'
mu1=0.277; mu2=0.85; I0=0.364
g1=0.277255577; g2=4.67008176; gI0=2.83248907
set xrange [0:*]
set yrange [0:*]
plot for [k=0:2] 'series_default.H1.csv' using (column(1)==k && $8>0 ? $8 : NaN):6 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1)), 'steady_default.H1.csv' using 1:2 with points pt 6 ps 2 lc 'black' title 'steady', mu1 + (mu2-mu1)/(1+I0/x) with lines lw 2 lc 'black' title 'paper {/Symbol m}(I)', g1 + (g2-g1)/(1+gI0/x) with lines lw 2 dt 2 lc 'red' title 'granflow fit'
