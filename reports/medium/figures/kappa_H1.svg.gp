set terminal svg size 720,480 dynamic enhanced font 'sans,12'
set output 'kappa_H1.svg'
set datafile separator ','
set key outside right
set grid
labels = "H1/P_e=100 H1/P_e=170 H1/P_e=300 H1/P_e=520 H1/P_e=900 H1/P_e=2000 "
set xlabel '{/Symbol g}_w t'
set ylabel '{/Symbol k}'
set logscale x
plot for [k=0:5] 'series_H1.csv' using (column(1)==k ? $3 : NaN):12:($13 == $13 ? $13 : 0) with yerrorlines pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
