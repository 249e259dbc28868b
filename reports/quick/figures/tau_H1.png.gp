set terminal pngcairo size 1200,525 enhanced font 'sans,11'
set output 'tau_H1.png'
set datafile separator ','
set key outside right
set grid
set multiplot layout 1,2
set key top left
set xlabel '{/Symbol f}*_G - {/Symbol f}_G'
set ylabel '{/Symbol t}_1 {/Symbol g}_w'
set xrange [0:*]
set yrange [0:*]
plot 'steady_H1.csv' using 5:6:7 with yerrorbars pt 7 lc 'black' title '{/Symbol t}_1', 0.0455470434 + 4.31982006*x with lines lc 'red' title 'linear fit'
set xlabel '({/Symbol f}*_G - {/Symbol f}_G)^{3/2}'
set ylabel '{/Symbol t}_2 {/Symbol g}_w'
set xrange [0:*]
set yrange [0:*]
plot 'steady_H1.csv' using ($5**1.5):8:9 with yerrorbars pt 7 lc 'black' title '{/Symbol t}_2', 0.442288933 + 54.3864321*x with lines lc 'red' title 'linear fit'
unset multiplot
