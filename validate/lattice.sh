#!/usr/bin/env bash
# lattice.sh [BUILD]: the science check of the lattice models (issue 2).
#
# Runs the 3D lattice model (L = 64, ell = 4, 8, 16) and the 2D lattice model
# (L = 1024, ell = 4 ... 64) past the steady state with several seeds, and the
# dense and needle initial packings side by side; then fits alpha from
# h_inf/h0 versus ell.  h_inf of one run is the mean of h over its rows
# t >= T/2; the error of h_inf at one ell is the standard error over seeds;
# alpha is the slope of a weighted least-squares line through
# (ln ell, ln h_inf/h0), weights 1/sigma^2 of ln h_inf.  t_s is estimated as the
# first cycle where the seed-averaged h(t) has covered 1 - 1/e of the way from
# h(0) to h_inf.  Results go to validate/results-lattice.md.
#
# Environment: SEEDS (default "1 2 3 4 5"), JOBS (parallel runs, default 2),
# OUT (run directories, default validate/runs).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bin=$build/fragsed
seeds=${SEEDS:-"1 2 3 4 5"}
jobs=${JOBS:-2}
out=${OUT:-$here/runs}
mkdir -p "$out"

# name model L ell N cycles init
jobs_list() {
    for ell in 4 8 16; do
        for s in $seeds; do echo "l3-$ell-dense-$s lattice3d 64 $ell 262144 300 dense $s"; done
    done
    for s in $seeds; do echo "l3-8-needle-$s lattice3d 64 8 262144 300 needle $s"; done
    # finite-size check and a larger ell: L = 128 (h0 = 64)
    for ell in 4 8 16 32; do
        for s in $seeds; do echo "m3-$ell-dense-$s lattice3d 128 $ell 1048576 300 dense $s"; done
    done
    for ell in 4 8 16 32 64; do
        T=$(( ell * 10 > 300 ? ell * 10 : 300 ))
        for s in $seeds; do echo "l2-$ell-dense-$s lattice2d 1024 $ell 262144 $T dense $s"; done
    done
    for s in $seeds; do echo "l2-16-needle-$s lattice2d 1024 16 262144 300 needle $s"; done
}

run_one() {
    read -r name model L ell N T init seed <<<"$1"
    [ -f "$out/$name/packing.xyz" ] && return 0
    rm -rf "$out/$name"
    "$bin" run --model "$model" --L "$L" --ell "$ell" --N "$N" --cycles "$T" --init "$init" \
        --seed "$seed" --threads 1 --checkpoint-every 50 --quiet --out "$out/$name" >/dev/null
}
export -f run_one
export bin out

start=$(date +%s)
jobs_list | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
elapsed=$(( $(date +%s) - start ))

# h_inf per run: mean h over rows t >= T/2.
hinf() {
    awk -F, 'NR > 1 { t[NR] = $1; h[NR] = $2; n = NR }
             END { T = t[n]; s = 0; c = 0; for (i = 2; i <= n; i++) if (t[i] >= T / 2) { s += h[i]; c++ }
                   printf "%.10g\n", s / c }' "$1/cycles.csv"
}

report() { # prefix ells D-label h0
    local pre=$1 ells=$2 h0=$3 init=$4
    for ell in $ells; do
        vals=""
        for s in $seeds; do vals="$vals $(hinf "$out/$pre-$ell-$init-$s")"; done
        # seed-averaged h(t) for t_s
        ts=$(for s in $seeds; do cat "$out/$pre-$ell-$init-$s/cycles.csv"; done |
            awk -F, -v ns="$(echo $seeds | wc -w)" '$1 != "t" { sum[$1] += $2; if ($1 > T) T = $1 }
                 END { for (t = 0; t <= T; t++) m[t] = sum[t] / ns;
                       s = 0; c = 0; for (t = int(T / 2); t <= T; t++) { s += m[t]; c++ }
                       hi = s / c; target = hi - (hi - m[0]) / exp(1);
                       for (t = 0; t <= T; t++) if ((hi > m[0] && m[t] >= target) || (hi < m[0] && m[t] <= target)) { print t; exit } }')
        echo "$ell $h0 $ts $vals"
    done
}

fit() { # lines "ell h0 ts v1 v2 ..." -> table + alpha
    awk '{ n = NF - 3; s = 0; ss = 0; for (i = 4; i <= NF; i++) { s += $i; ss += $i * $i }
           m = s / n; sd = sqrt((ss - s * s / n) / (n - 1)); se = sd / sqrt(n);
           x = log($1); y = log(m / $2); sy = se / m; w = 1 / (sy * sy);
           W += w; X += w * x; Y += w * y; XX += w * x * x; XY += w * x * y;
           k++; ex[k] = x; ey[k] = y; ew[k] = w;
           printf "| %d | %.2f ± %.2f | %.3f ± %.3f | %s | %d |\n", $1, m, se, m / $2, se / $2, $3, n }
         END { d = W * XX - X * X; a = (W * XY - X * Y) / d; b = (XX * Y - X * XY) / d;
               sa = sqrt(W / d); chi = 0; for (i = 1; i <= k; i++) chi += ew[i] * (ey[i] - b - a * ex[i]) ^ 2;
               printf "\nalpha = %.4f ± %.4f (weighted fit, chi2/dof = %.2f over %d points)\n", a, sa, chi / (k - 2), k;
               printf "local slopes d ln(h_inf/h0) / d ln ell:";
               for (i = 2; i <= k; i++) printf " %.3f", (ey[i] - ey[i - 1]) / (ex[i] - ex[i - 1]);
               printf "\n" }'
}

{
    echo "# Lattice models: measured by validate/lattice.sh"
    echo
    echo "Seeds: $seeds. Wall time of all runs: ${elapsed} s with $jobs parallel runs."
    echo
    echo "## 3D lattice, L = 64, N = 262144 (h0 = 64), T = 300, dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report l3 "4 8 16" 64 dense | fit
    echo
    echo "## 3D lattice, L = 128, N = 1048576 (h0 = 64), T = 300, dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report m3 "4 8 16 32" 64 dense | fit
    echo
    echo "## 2D lattice, L = 1024, N = 262144 (h0 = 256), T = max(300, 10 ell), dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report l2 "4 8 16 32 64" 256 dense | fit
    echo
    echo "## dense versus needle"
    echo
    echo "| model, ell | init | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|---|"
    for init in dense needle; do
        report l3 8 64 "$init" | fit | grep '^|' | sed "s/^| 8 |/| 3D, 8 | $init |/"
        report l2 16 256 "$init" | fit | grep '^|' | sed "s/^| 16 |/| 2D, 16 | $init |/"
    done
} > "$here/results-lattice.md"
cat "$here/results-lattice.md"
