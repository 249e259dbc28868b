set terminal pngcairo size 1375,550 enhanced font 'sans,11'
set output 'fabric_axes_H1.png'
set datafile separator ','
set key outside right
set grid
labels = "H1/phi_G=0.782 H1/phi_G=0.787 H1/phi_G=0.792 H1/phi_G=0.797 H1/phi_G=0.71 H1/phi_G=0.75 "
set multiplot layout 1,2
set logscale x
set xlabel '{/Symbol g}_w t'
set ylabel 'anisotropy a'
plot for [k=0:3] 'fabric_H1.csv' using (column(1)==k ? $3 : NaN):6 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
set ylabel '{/Symbol q}_a (degrees)'
plot for [k=0:3] 'fabric_H1.csv' using (column(1)==k ? $3 : NaN):7 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
unset multiplot
