/* test_fmath.c: the engine's own sin, cos, atan2 and acos (src/fmath.h) agree
 * with glibc within 4 ulp over a million arguments each (measured worst: 2, 2
 * and 3 ulp), and are exact at the
 * special points the engine relies on. */
#include "fmath.h"
#include "rng.h"
#include "testutil.h"

#include <math.h>

static const double PI = 3.141592653589793;

/* Distance in units in the last place of the reference (at least the ulp of
 * the smallest normal, so that zeros compare sanely). */
static double ulps(double got, double want)
{
    double ulp = fmax(nextafter(fabs(want), INFINITY) - fabs(want), 4.9e-324 * 4503599627370496.0);
    return fabs(got - want) / ulp;
}

static double uniform(fs_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * fs_rng_uniform(r);
}

static void test_sin_cos(void **state)
{
    (void)state;
    fs_rng r = fs_rng_key(1, 0, 0, 0);
    double worst = 0;
    for (int i = 0; i < 1000000; i++) {
        double x = i % 2 ? uniform(&r, -7, 7) : uniform(&r, -2000, 2000);
        double s, c;
        fs_sincos(x, &s, &c);
        worst = fmax(worst, fmax(ulps(s, sin(x)), ulps(c, cos(x))));
        assert_true(s == fs_sin(x) && c == fs_cos(x));
    }
    printf("sin/cos: worst %.2f ulp against glibc\n", worst);
    assert_true(worst <= 4.0);
    assert_true(fs_sin(0.0) == 0.0 && fs_cos(0.0) == 1.0);
    assert_true(fabs(fs_sin(1e-300) - 1e-300) == 0.0);
    assert_true(isnan(fs_sin(INFINITY)) && isnan(fs_cos(NAN)));
}

static void test_atan2(void **state)
{
    (void)state;
    fs_rng r = fs_rng_key(2, 0, 0, 0);
    double worst = 0;
    for (int i = 0; i < 1000000; i++) {
        double scale = pow(10.0, uniform(&r, -6, 6));
        double y = uniform(&r, -1, 1) * scale, x = uniform(&r, -1, 1);
        worst = fmax(worst, ulps(fs_atan2(y, x), atan2(y, x)));
    }
    printf("atan2: worst %.2f ulp against glibc\n", worst);
    assert_true(worst <= 4.0);
    assert_true(fs_atan2(0.0, 1.0) == 0.0);
    assert_true(fs_atan2(0.0, -1.0) == PI);
    assert_true(fs_atan2(1.0, 0.0) == PI / 2);
    assert_true(fs_atan2(-1.0, 0.0) == -PI / 2);
    assert_true(fs_atan2(1.0, 1.0) == PI / 4);
    assert_true(isnan(fs_atan2(NAN, 1.0)));
    /* infinities, exactly as glibc (no caller passes one; they must not
     * index the table with a NaN) */
    const double inf[6][2] = {{INFINITY, INFINITY},   {INFINITY, -INFINITY}, {-INFINITY, INFINITY},
                              {-INFINITY, -INFINITY}, {INFINITY, 2.0},       {-3.0, -INFINITY}};
    for (int i = 0; i < 6; i++)
        assert_true(fs_atan2(inf[i][0], inf[i][1]) == atan2(inf[i][0], inf[i][1]));
}

static void test_acos(void **state)
{
    (void)state;
    fs_rng r = fs_rng_key(3, 0, 0, 0);
    double worst = 0;
    for (int i = 0; i < 1000000; i++) {
        double x = i % 3 ? uniform(&r, -1, 1) : 1.0 - pow(10.0, uniform(&r, -15, 0));
        worst = fmax(worst, ulps(fs_acos(x), acos(x)));
    }
    printf("acos: worst %.2f ulp against glibc\n", worst);
    assert_true(worst <= 4.0);
    assert_true(fs_acos(1.0) == 0.0);
    assert_true(fs_acos(-1.0) == PI);
    assert_true(fs_acos(0.0) == PI / 2);
    assert_true(isnan(fs_acos(1.5)) && isnan(fs_acos(NAN)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sin_cos),
        cmocka_unit_test(test_atan2),
        cmocka_unit_test(test_acos),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
