set terminal pngcairo size 900,600 enhanced font 'sans,11'
set output 'collapse_H1.png'
set datafile separator ','
set key outside right
set grid
labels = "H1/phi_G=0.782 H1/phi_G=0.787 H1/phi_G=0.792 H1/phi_G=0.797 H1/phi_G=0.71 H1/phi_G=0.75 "
set xlabel '{/Symbol k}'
set ylabel '{/Symbol D}{/Symbol m}'
set samples 400
plot for [k=0:3] 'collapse_H1.csv' using (column(1)==k ? $3 : NaN):4:($6 == $6 ? $6 : 0):($5 == $5 ? $5 : 0) with xyerrorbars pt 7 ps 0.6 title sprintf('%s', word(labels, k+1)), 17.2467974*x/(1+15.6295171*abs(x)) with lines lw 2 lc 'black' title '{/Symbol c} = a{/Symbol k}/(1+b|{/Symbol k}|)', (abs(x) <= 0.0554684183 ? 9.72484397*x : NaN) with lines lw 2 dt 2 lc 'red' title 'linear, small {/Symbol k}'
