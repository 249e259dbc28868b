set terminal pngcairo size 900,600 enhanced font 'sans,11'
set output 'collapse_default.H1.png'
set datafile separator ','
set key outside right
set grid
labels = "default/H1/phi_G=0.782 default/H1/phi_G=0.79 default/H1/phi_G=0.798 default/H1/phi_G=0.794 default/H1/phi_G=0.8 "
set xlabel '{/Symbol k}'
set ylabel '{/Symbol D}{/Symbol m}'
set samples 400
plot for [k=0:2] 'collapse_default.H1.csv' using (column(1)==k ? $3 : NaN):4:($6 == $6 ? $6 : 0):($5 == $5 ? $5 : 0) with xyerrorbars pt 7 ps 0.6 title sprintf('%s', word(labels, k+1)), 15.5887935*x/(1+14.6573565*abs(x)) with lines lw 2 lc 'black' title '{/Symbol c} = a{/Symbol k}/(1+b|{/Symbol k}|)', (abs(x) <= 0.0431545378 ? 9.47109844*x : NaN) with lines lw 2 dt 2 lc 'red' title 'linear, small {/Symbol k}'
