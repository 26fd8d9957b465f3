/* fmath.h: the transcendental functions of the off-lattice engine, computed by
 * code the project controls (header-only, static inline: the engine calls
 * them about 25 times per settled sphere).
 *
 * glibc chooses among several implementations of sin, cos, atan2 and acos at
 * run time (with or without FMA, by CPU), and they may differ in the last bit;
 * an event angle that differs in the last bit changes a packing.  These
 * versions use only IEEE double additions, multiplications, divisions and
 * sqrt, compiled without contraction (-ffp-contract=off), so they give the
 * same bits on every x86-64 machine.  Being inline, they are compiled with
 * the flags of each file that includes them: the top-level CMakeLists.txt
 * sets -ffp-contract=off for every target, and a target without it could
 * change the bits.  Accuracy: within 4 ulp of glibc over a
 * million arguments each (tests/unit/test_fmath.c; worst seen 2, 2 and 3 ulp
 * for sin/cos, atan2 and acos), far below the engine's tolerances (1e-8).
 *
 *   sin, cos    Cody-Waite reduction by pi/2 (three-part constant), then the
 *               Taylor polynomials of degree 19 / 20 on [-pi/4, pi/4];
 *               |x| > 2^20 is reduced with fmod (exact, but the reduction is
 *               then by the double nearest 2 pi; the engine never gets there)
 *   atan2       atan of the smaller ratio in [0, 1]: table point k/8 and the
 *               Taylor series of atan of the remainder (|u| <= 1/16), then the
 *               octant and quadrant
 *   acos        atan2(sqrt((1 - x)(1 + x)), x)
 */
#ifndef FS_FMATH_H
#define FS_FMATH_H

#include <float.h>
#include <math.h>

/* pi/2 = C1 + C2 + C3, C1 and C2 with 33 significant bits, so that k * C1 and
 * k * C2 are exact for |k| < 2^20. */
#define FS_FM_C1 1.5707963267341256
#define FS_FM_C2 6.077100506303966e-11
#define FS_FM_C3 2.0222662487959506e-21
#define FS_FM_TWO_OVER_PI 0.6366197723675814
#define FS_FM_PI_HI 3.141592653589793
#define FS_FM_PI_LO 1.2246467991473532e-16
#define FS_FM_PIO2_HI 1.5707963267948966
#define FS_FM_PIO2_LO 6.123233995736766e-17

/* c[0] z^(n-1) + c[1] z^(n-2) + ... + c[n-1] by Horner's rule: p = c[0], then
 * p = p z + c[i] in order (the polynomials below, each the same operations as
 * when it was written out). */
static inline double fs_fm_horner(const double *c, int n, double z)
{
    double p = c[0];
    for (int i = 1; i < n; i++)
        p = p * z + c[i];
    return p;
}

/* sin r = r + r^3 (S3 + r^2 (S5 + ...)), Taylor coefficients (-1)^n / (2n+1)!. */
static inline double fs_fm_ksin(double r)
{
    static const double s[9] = {
        -8.22063524662433e-18,  2.8114572543455206e-15, -7.647163731819816e-13,
        1.6059043836821613e-10, -2.505210838544172e-08, 2.7557319223985893e-06,
        -0.0001984126984126984, 0.008333333333333333,   -0.16666666666666666};
    double z = r * r;
    double p = fs_fm_horner(s, 9, z);
    return r + r * z * p;
}

/* cos r = 1 - r^2/2 + r^4 (C4 + r^2 (C6 + ...)), coefficients (-1)^n / (2n)!. */
static inline double fs_fm_kcos(double r)
{
    static const double c[9] = {
        4.110317623312165e-19,   -1.5619206968586225e-16, 4.779477332387385e-14,
        -1.1470745597729725e-11, 2.08767569878681e-09,    -2.755731922398589e-07,
        2.48015873015873e-05,    -0.001388888888888889,   0.041666666666666664};
    double z = r * r;
    double p = fs_fm_horner(c, 9, z);
    double h = 0.5 * z;
    return (1.0 - h) + ((1.0 - (1.0 - h)) - h + z * z * p);
}

/* x rounded to the nearest integer, ties to even, for |x| < 2^51: adding and
 * subtracting 1.5 * 2^52 leaves the rounding to the FPU's default mode, the
 * same result as nearbyint without its library call (the compiler may not fold
 * the pair: without -ffast-math it keeps IEEE semantics). */
static inline double fs_fm_round_even(double x)
{
    const double magic = 6755399441055744.0; /* 1.5 * 2^52 */
    return (x + magic) - magic;
}

/* x = k pi/2 + r, |r| <= ~pi/4; returns k mod 4 (k = 0: r = x exactly, as
 * below). */
static inline int fs_fm_reduce(double x, double *r)
{
    if (fabs(x) <= 0.78539816339744828) {
        *r = x;
        return 0;
    }
    if (!(fabs(x) <= 1048576.0)) { /* huge, inf or NaN */
        if (!isfinite(x)) {
            *r = x - x; /* NaN */
            return 0;
        }
        x = fmod(x, 2.0 * FS_FM_PI_HI);
    }
    double k = fs_fm_round_even(x * FS_FM_TWO_OVER_PI);
    *r = ((x - k * FS_FM_C1) - k * FS_FM_C2) - k * FS_FM_C3;
    long q = (long)k;
    return (int)(q & 3);
}

static inline void fs_sincos(double x, double *s, double *c)
{
    double r;
    int q = fs_fm_reduce(x, &r);
    double sr = fs_fm_ksin(r), cr = fs_fm_kcos(r);
    switch (q) {
    case 0:
        *s = sr;
        *c = cr;
        break;
    case 1:
        *s = cr;
        *c = -sr;
        break;
    case 2:
        *s = -sr;
        *c = -cr;
        break;
    default:
        *s = -cr;
        *c = sr;
        break;
    }
}

static inline double fs_sin(double x)
{
    double s, c;
    fs_sincos(x, &s, &c);
    return s;
}

static inline double fs_cos(double x)
{
    double s, c;
    fs_sincos(x, &s, &c);
    return c;
}

/* atan t for 0 <= t <= 1: atan(c) + atan(u), c = k/8 nearest t,
 * u = (t - c) / (1 + t c), |u| <= 1/16, Taylor series to u^15. */
static inline double fs_fm_katan(double t)
{
    /* atan(k/8), k = 0..8 */
    static const double atan_k8[9] = {0.0,
                                      0.12435499454676144,
                                      0.24497866312686414,
                                      0.35877067027057225,
                                      0.4636476090008061,
                                      0.5585993153435624,
                                      0.6435011087932844,
                                      0.7188299996216245,
                                      0.7853981633974483};
    double k = fs_fm_round_even(t * 8.0);
    double c = k * 0.125;
    double u = (t - c) / (1.0 + t * c);
    /* atan u = u - u^3/3 + u^5/5 - ... */
    static const double a[7] = {-1.0 / 15.0, 1.0 / 13.0, -1.0 / 11.0, 1.0 / 9.0,
                                -1.0 / 7.0,  1.0 / 5.0,  -1.0 / 3.0};
    double z = u * u;
    double p = fs_fm_horner(a, 7, z);
    return atan_k8[(int)k] + (u + u * z * p);
}

static inline double fs_atan2(double y, double x)
{
    double ax = fabs(x), ay = fabs(y);
    if (!(ax <= DBL_MAX && ay <= DBL_MAX)) { /* NaN or infinite */
        if (isnan(x) || isnan(y))
            return x + y;
        if (ax == ay) { /* two infinities: the diagonal, as atan2 */
            double d = signbit(x) ? 2.356194490192345 : 0.7853981633974483;
            return signbit(y) ? -d : d;
        }
    }
    double a;
    if (ay == 0.0 && ax == 0.0)
        a = 0.0;
    else if (ay <= ax)
        a = fs_fm_katan(ay / ax);
    else
        a = (FS_FM_PIO2_HI - fs_fm_katan(ax / ay)) + FS_FM_PIO2_LO;
    if (signbit(x))
        a = (FS_FM_PI_HI - a) + FS_FM_PI_LO;
    return signbit(y) ? -a : a;
}

static inline double fs_acos(double x)
{
    if (isnan(x))
        return x;
    if (!(fabs(x) <= 1.0))
        return NAN; /* outside the domain, as acos */
    return fs_atan2(sqrt((1.0 - x) * (1.0 + x)), x);
}

#endif
