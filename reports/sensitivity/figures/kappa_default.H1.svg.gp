set terminal svg size 720,480 dynamic enhanced font 'sans,12'
set output 'kappa_default.H1.svg'
set datafile separator ','
set key outside right
set grid
labels = "default/H1/phi_G=0.782 default/H1/phi_G=0.79 default/H1/phi_G=0.798 default/H1/phi_G=0.794 default/H1/phi_G=0.8 "
set xlabel '{/Symbol g}_w t'
set ylabel '{/Symbol k}'
set logscale x
plot for [k=0:2] 'series_default.H1.csv' using (column(1)==k ? $3 : NaN):12:($13 == $13 ? $13 : 0) with yerrorlines pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
