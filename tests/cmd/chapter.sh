#!/usr/bin/env bash
# chapter.sh FRAGSED: `fragsed compare` exit statuses on hand-made files (0
# every row passes, 1 a miss, 2 a missing quantity or a malformed
# expected.tsv), and the chapter driver examples/chapter/run.sh on one tiny
# example (a 2D lattice sweep of a few seconds): it passes on an expected.tsv
# made from its own outputs, a rerun reruns no job, and it fails (exit 1,
# MISS) when one value of expected.tsv is moved far outside its tolerance;
# an example with a second part (quick-*.sweep) analyses both parts together.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
driver=$here/../../examples/chapter/run.sh
tmp=$(mktemp -d /tmp/fragsed-chapter-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
. "$here/lib.sh"
tab=$(printf '\t')
head="series${tab}quantity${tab}chapter_value${tab}chapter_err${tab}tolerance_quick${tab}tolerance_full${tab}source"

# --- compare on hand-made files
mkdir rep
cat >rep/summary.csv <<'EOF'
model,variant,init,L,D,alpha,alpha_err,tau,tau_err,flags
lattice2d,standard,dense,256,2,0.40,0.01,1.38,0.004,
EOF
printf '%s\n%s\n' "$head" "lattice2d/standard/dense${tab}alpha${tab}0.398${tab}0.005${tab}0.01${tab}0.01${tab}t" >pass.tsv
printf '%s\n%s\n' "$head" "lattice2d/standard/dense${tab}tau${tab}1.2${tab}0.01${tab}0.05${tab}0.5${tab}t" >miss.tsv
printf '%s\n%s\n' "$head" "lattice2d/standard/dense${tab}beta${tab}1${tab}-${tab}1${tab}1${tab}t" >noq.tsv
printf '%s\n%s\n' "$head" "lattice2d/standard/dense${tab}alpha${tab}0.398" >short.tsv
expect() { # expect STATUS WHAT ARGS...: fragsed compare ARGS exits STATUS
    local want=$1 what=$2
    shift 2
    "$bin" compare "$@" >out.txt 2>err.txt
    local got=$?
    [ "$got" = "$want" ] || fail "$what: exit $got, expected $want ($(cat err.txt))"
}
expect 0 "within tolerance" rep pass.tsv
grep -q 'PASS' out.txt || fail "within tolerance: no PASS in the table"
expect 1 "beyond tolerance" rep/summary.csv miss.tsv
grep -q 'MISS' out.txt || fail "beyond tolerance: no MISS in the table"
expect 0 "full size tolerance" rep miss.tsv --size full
expect 2 "missing quantity" rep noq.tsv
grep -q "quantity 'beta' is neither a column of summary.csv" err.txt || fail "missing quantity: message: $(cat err.txt)"
expect 2 "malformed expected.tsv" rep short.tsv
grep -q "short.tsv:2: 3 tab-separated fields" err.txt || fail "malformed: message: $(cat err.txt)"
expect 2 "no expected.tsv" rep nothere.tsv
expect 2 "one argument" rep
expect 2 "bad size" rep pass.tsv --size huge

# --- the driver on a tiny example
mkdir tiny
cat >tiny/quick.sweep <<'EOF'
model = lattice2d
L = 64
N = 1024
ell = 4,8,16
seeds = 1..2
cycles = 40
EOF
# First pass: a placeholder row that any value passes, to get the outputs.
printf '%s\n%s\n' "$head" "lattice2d/standard/dense${tab}alpha${tab}0${tab}-${tab}1e9${tab}1e9${tab}t" >tiny/expected.tsv
OUT=$tmp/out FRAGSED=$bin bash "$driver" quick "$tmp/tiny" >drive1.txt 2>&1 || fail "driver, first pass: $(tail -5 drive1.txt)"
sum=out/tiny/report/summary.csv
[ -f "$sum" ] || fail "driver: no $sum"
col() { # col NAME: the value of column NAME in the first row of summary.csv
    awk -F, -v n="$1" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == n) c = i } NR == 2 { print $c }' "$sum"
}
a=$(col alpha) ae=$(col alpha_err) t=$(col tau) te=$(col tau_err)
for v in "$a" "$ae" "$t" "$te"; do
    case $v in '' | nan | inf | -inf) fail "driver: unusable value '$v' in $sum" ;; esac
done
# The example's own outputs as the chapter's values, tolerance 3 errors.
tol() { awk -v e="$1" 'BEGIN { printf "%.6g", 3 * e + 1e-9 }'; }
{
    echo "$head"
    echo "lattice2d/standard/dense${tab}alpha${tab}$a${tab}$ae${tab}$(tol "$ae")${tab}$(tol "$ae")${tab}own"
    echo "lattice2d/standard/dense${tab}tau${tab}$t${tab}$te${tab}$(tol "$te")${tab}$(tol "$te")${tab}own"
} >tiny/expected.tsv
stamp=$(stat -c %Y out/runs/*/model=lattice2d_ell=4_seed=1/packing.xyz)
OUT=$tmp/out FRAGSED=$bin bash "$driver" quick "$tmp/tiny" >drive2.txt 2>&1 || fail "driver on its own outputs: exit $? ($(tail -5 drive2.txt))"
grep -q 'tiny: PASS' drive2.txt || fail "driver on its own outputs: no 'tiny: PASS' line"
[ "$(grep -c PASS out/tiny/compare.txt)" = 2 ] || fail "driver: compare.txt lacks two PASS rows"
[ "$(stat -c %Y out/runs/*/model=lattice2d_ell=4_seed=1/packing.xyz)" = "$stamp" ] || fail "driver rerun: a finished job ran again"
grep -q '^## tiny' out/results.md || fail "driver: results.md lacks the example"
# Doctored: alpha moved far outside (by 1, many tolerances).
far=$(awk -v a="$a" 'BEGIN { printf "%.6g", a + 1 }')
sed -i "2s/${tab}$a${tab}/${tab}$far${tab}/" tiny/expected.tsv
grep -q "$far" tiny/expected.tsv || fail "test setup: the doctored value is not in expected.tsv"
OUT=$tmp/out FRAGSED=$bin bash "$driver" quick "$tmp/tiny" >drive3.txt 2>&1
rc=$?
[ "$rc" = 1 ] || fail "driver on a doctored expected.tsv: exit $rc, expected 1"
grep -q 'tiny: MISS' drive3.txt || fail "driver on a doctored expected.tsv: no 'tiny: MISS' line"
grep -q 'alpha .*MISS' out/tiny/compare.txt || fail "doctored: the alpha row is not a MISS"
# A second part (quick-*.sweep): a second L, analysed with the first; the
# finite-size ratio at the largest ell run at both L.
mkdir two
cp tiny/quick.sweep two/quick.sweep
printf 'model = lattice2d\nL = 128\nN = 2048\nell = 8,16\nseeds = 1..2\ncycles = 40\n' >two/quick-L128.sweep
printf '%s\n%s\n' "$head" "lattice2d/standard/dense${tab}large_over_small_L${tab}1${tab}-${tab}1${tab}1${tab}t" >two/expected.tsv
OUT=$tmp/out FRAGSED=$bin bash "$driver" quick "$tmp/two" >drive4.txt 2>&1 || fail "driver, two parts: $(tail -5 drive4.txt)"
[ "$(grep -c '^== two (quick)' drive4.txt)" = 2 ] || fail "driver, two parts: not two sweeps run"
grep -q 'at ell = 16: L = 128 over L = 64' out/two/compare.txt || fail "two parts: no ratio at ell = 16 ($(cat out/two/compare.txt))"
grep -q '^lattice2d,standard,dense,128,' out/two/report/summary.csv || fail "two parts: the L = 128 series is not in the report"
grep -q '^lattice2d,standard,dense,64,' out/two/report/summary.csv || fail "two parts: the L = 64 series is not in the report"

# An unknown example is bad input.
OUT=$tmp/out FRAGSED=$bin bash "$driver" quick no-such-example >/dev/null 2>&1
[ $? = 2 ] || fail "driver: an unknown example must exit 2"

[ "$fails" = 0 ] && echo "chapter: all checks passed"
exit $((fails > 0))
