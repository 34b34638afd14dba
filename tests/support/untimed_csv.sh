# untimed_csv FILE.csv (sourced): a sweep's CSV without its timing columns (ms_median, ms_min and
# pareto, the front, which follows the times), to compare a merged sweep with an unsharded one.
untimed_csv() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) keep[i] = $i != "ms_median" && $i != "ms_min" && $i != "pareto" }
           { line = ""; for (i = 1; i <= NF; ++i) if (keep[i]) line = line $i ","; print line }' "$1"
}
