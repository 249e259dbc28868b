set terminal svg size 720,480 dynamic enhanced font 'sans,12'
set output 'collapse_H1.svg'
set datafile separator ','
set key outside right
set grid
labels = "H1/P_e=100 H1/P_e=170 H1/P_e=300 H1/P_e=520 H1/P_e=900 H1/P_e=2000 "
set xlabel '{/Symbol k}'
set ylabel '{/Symbol D}{/Symbol m}'
set samples 400
plot for [k=0:5] 'collapse_H1.csv' using (column(1)==k ? $3 : NaN):4:($6 == $6 ? $6 : 0):($5 == $5 ? $5 : 0) with xyerrorbars pt 7 ps 0.6 title sprintf('%s', word(labels, k+1)), 15.7143871*x/(1+15.3294765*abs(x)) with lines lw 2 lc 'black' title '{/Symbol c} = a{/Symbol k}/(1+b|{/Symbol k}|)', (abs(x) <= 0.0498398375 ? 10.3885144*x : NaN) with lines lw 2 dt 2 lc 'red' title 'linear, small {/Symbol k}'
