set terminal pngcairo size 900,600 enhanced font 'sans,11'
set output 'kappa_H1.png'
set datafile separator ','
set key outside right
set grid
labels = "H1/phi_G=0.782 H1/phi_G=0.787 H1/phi_G=0.792 H1/phi_G=0.797 H1/phi_G=0.71 H1/phi_G=0.75 "
set xlabel '{/Symbol g}_w t'
set ylabel '{/Symbol k}'
set logscale x
plot for [k=0:3] 'series_H1.csv' using (column(1)==k ? $3 : NaN):12:($13 == $13 ? $13 : 0) with yerrorlines pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
