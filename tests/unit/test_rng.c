/* test_rng.c: keyed streams are reproducible, distinct per key, and uniform. */
#include "testutil.h"
#include "rng.h"

#include <math.h>

static void same_key_same_stream(void **st)
{
    (void)st;
    fs_rng a = fs_rng_key(7, 3, FS_RNG_PLACE, 11), b = fs_rng_key(7, 3, FS_RNG_PLACE, 11);
    for (int i = 0; i < 1000; i++)
        assert_true(fs_rng_next(&a) == fs_rng_next(&b));
}

static void keys_differ(void **st)
{
    (void)st;
    /* Changing any one component of the key changes the first output. */
    uint64_t base = fs_rng_next(&(fs_rng){fs_rng_key(7, 3, 2, 11).s});
    uint64_t v[4] = {fs_rng_key(8, 3, 2, 11).s, fs_rng_key(7, 4, 2, 11).s,
                     fs_rng_key(7, 3, 1, 11).s, fs_rng_key(7, 3, 2, 12).s};
    for (int i = 0; i < 4; i++) {
        fs_rng r = {v[i]};
        assert_true(fs_rng_next(&r) != base);
    }
    /* Swapping cycle and index must not give the same stream. */
    assert_true(fs_rng_key(1, 2, 3, 4).s != fs_rng_key(1, 4, 3, 2).s);
}

static void below_is_uniform(void **st)
{
    (void)st;
    /* Chi-square over 7 bins, 70000 draws: 6 degrees of freedom, the 0.999
     * quantile is 22.46; with the fixed seed the test is deterministic. */
    enum { K = 7, N = 70000 };
    long count[K] = {0};
    fs_rng r = fs_rng_key(42, 0, FS_RNG_TEST, 0);
    for (int i = 0; i < N; i++) {
        uint64_t x = fs_rng_below(&r, K);
        assert_true(x < K);
        count[x]++;
    }
    double chi = 0, e = (double)N / K;
    for (int k = 0; k < K; k++)
        chi += (count[k] - e) * (count[k] - e) / e;
    assert_true(chi < 22.46);
}

static void uniform_in_unit_interval(void **st)
{
    (void)st;
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 1);
    double sum = 0;
    const int n = 100000;
    for (int i = 0; i < n; i++) {
        double u = fs_rng_uniform(&r);
        assert_true(u >= 0 && u < 1);
        sum += u;
    }
    /* mean 1/2, standard error 1/sqrt(12 n) = 9.1e-4: allow 5 sigma */
    assert_true(fabs(sum / n - 0.5) < 5 * 9.2e-4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_key_same_stream),
        cmocka_unit_test(keys_differ),
        cmocka_unit_test(below_is_uniform),
        cmocka_unit_test(uniform_in_unit_interval),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
