set terminal svg size 1100,440 dynamic enhanced font 'sans,12'
set output 'fabric_axes_H1.svg'
set datafile separator ','
set key outside right
set grid
labels = "H1/P_e=100 H1/P_e=170 H1/P_e=300 H1/P_e=520 H1/P_e=900 H1/P_e=2000 "
set multiplot layout 1,2
set logscale x
set xlabel '{/Symbol g}_w t'
set ylabel 'anisotropy a'
plot for [k=0:5] 'fabric_H1.csv' using (column(1)==k ? $3 : NaN):6 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
set ylabel '{/Symbol q}_a (degrees)'
plot for [k=0:5] 'fabric_H1.csv' using (column(1)==k ? $3 : NaN):7 with linespoints pt 7 ps 0.5 title sprintf('%s', word(labels, k+1))
unset multiplot
