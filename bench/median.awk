# median.awk: the median of a[1..n] (sorts a in place; n >= 1), for the awk
# programs of bench/ab_cycle.sh and bench/targets.sh (each puts this file's
# text before its own program).
function median(a, n,   i, j, x) {
    for (i = 2; i <= n; i++)
        for (j = i; j > 1 && a[j - 1] + 0 > a[j] + 0; j--) { x = a[j]; a[j] = a[j - 1]; a[j - 1] = x }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
}
