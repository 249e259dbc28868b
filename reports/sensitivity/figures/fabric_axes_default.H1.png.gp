set terminal pngcairo size 1375,550 enhanced font 'sans,11'
set output 'fabric_axes_default.H1.png'
set datafile separator ','
set key outside right
set grid
labels = "default/H1/phi_G=0.782 default/H1/phi_G=0.79 default/H1/phi_G=0.798 default/H1/phi_G=0.794 default/H1/phi_G=0.8 "
set multiplot layout 1,2
set logscale x
set xlabel '{/Symbol g}_w t'
set ylabel 'anisotropy a'
plot for [k=0:2] 'fabric_default.H1.csv' using (column(1)==k ? $3 : NaN):6 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
set ylabel '{/Symbol q}_a (degrees)'
plot for [k=0:2] 'fabric_default.H1.csv' using (column(1)==k ? $3 : NaN):7 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
unset multiplot
