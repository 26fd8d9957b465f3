# lib.sh: shared pieces of the validation scripts (sourced).
#
# run_one "NAME MODEL L ELL N T INIT SEED [FLAGS...]": one run into $out/NAME
# (skipped when finished, resumed when interrupted), its summary in
# $out/NAME.summary.  hinf DIR: mean h over rows t >= T/2.  report PREFIX ELLS H0
# INIT: lines "ell h0 t_s h_inf(seed 1) h_inf(seed 2) ...", where t_s is the
# first cycle at which the seed-averaged h(t) has covered 1 - 1/e of the way
# from h(0) to h_inf.  fit: a table row per ell and the weighted fit of
# ln(h_inf/h0) against ln ell (weights 1/sigma^2 from the scatter between
# seeds), with the local slopes.
# Needs: bin (fragsed), out (run directories), seeds.

run_one() {
    local name model L ell N T init seed extra
    read -r name model L ell N T init seed extra <<<"$1"
    [ -f "$out/$name/packing.xyz" ] && return 0
    if [ -f "$out/$name/checkpoint" ]; then   # interrupted earlier: continue it
        "$bin" run --resume "$out/$name" --threads 1 --quiet >"$out/$name.summary" && return 0
    fi
    rm -rf "$out/$name"
    # shellcheck disable=SC2086
    "$bin" run --model "$model" --L "$L" --ell "$ell" --N "$N" --cycles "$T" --init "$init" \
        --seed "$seed" --threads 1 --checkpoint-every 50 --quiet --out "$out/$name" $extra \
        >"$out/$name.summary"
}
export -f run_one
export bin out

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
           m = s / n; sd = n > 1 ? sqrt((ss - s * s / n) / (n - 1)) : 0; se = sd / sqrt(n);
           # one seed: no scatter to weigh by, so equal weights (an unweighted fit)
           x = log($1); y = log(m / $2); sy = se / m; w = sy > 0 ? 1 / (sy * sy) : 1;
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

