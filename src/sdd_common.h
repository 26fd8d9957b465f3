/* sdd_common.h: small pieces of the steepest-descent core (sdd_core.inc) and
 * its geometry headers, docs/model.md §7: the root solver of the rotation events, the
 * branch-only periodic wraps, and the search in a column of the neighbour grid
 * (heights sorted ascending).  Header-only (static inline) so that the inner
 * loops stay inlined. */
#ifndef FS_SDD_COMMON_H
#define FS_SDD_COMMON_H

#include "fmath.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define FS_SDD_TWO_PI 6.283185307179586476925286766559

/* One step of a spin wait: tell the core (x86 pause, arm64 yield), so that
 * it serves the other hardware thread or saves power meanwhile. */
static inline void fs_sdd_spin_pause(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ __volatile__("yield");
#endif
}

/* The two halves of fs_sdd_down_cross: x = C / R clamped to [-1, 1] (0 when
 * there is no root), and an angle taken into [0, 2 pi). */
static inline int fs_sdd_dc_cos(double R, double C, double *x)
{
    if (!(R > 0) || fabs(C) > R)
        return 0;
    *x = C / R;
    if (*x > 1)
        *x = 1;
    if (*x < -1)
        *x = -1;
    return 1;
}

static inline double fs_sdd_dc_wrap(double th)
{
    while (th < 0)
        th += FS_SDD_TWO_PI;
    while (th >= FS_SDD_TWO_PI)
        th -= FS_SDD_TWO_PI;
    return th;
}

/* Smallest theta in [0, 2 pi) with A cos + B sin = C while the left side
 * decreases (the first decreasing root of docs/model.md §7.5), or +inf. */
static inline double fs_sdd_down_cross(double A, double B, double C)
{
    double x;
    if (!fs_sdd_dc_cos(sqrt(A * A + B * B), C, &x))
        return INFINITY;
    return fs_sdd_dc_wrap(fs_atan2(B, A) + fs_acos(x));
}

/* The last (A, B) of fs_sdd_down_cross_memo, by their bits (a zero's sign
 * matters to atan2), with R = sqrt(A A + B B) and, when at_ok, atan2(B, A). */
typedef struct fs_sdd_dcm {
    uint64_t a, b;
    double R, at;
    int ok, at_ok;
} fs_sdd_dcm;

/* fs_sdd_down_cross(A, B, C), reusing R and atan2(B, A) of the last call
 * with the same A and B (a roll asks with one (A, B) for several C: the
 * support contacts of one particle, its disconnect events): the same numbers,
 * the same operations on them. */
static inline double fs_sdd_down_cross_memo(fs_sdd_dcm *m, double A, double B, double C)
{
    uint64_t ka, kb;
    memcpy(&ka, &A, sizeof ka);
    memcpy(&kb, &B, sizeof kb);
    if (!(m->ok && m->a == ka && m->b == kb)) {
        m->a = ka;
        m->b = kb;
        m->ok = 1;
        m->at_ok = 0;
        m->R = sqrt(A * A + B * B);
    }
    double x;
    if (!fs_sdd_dc_cos(m->R, C, &x))
        return INFINITY;
    if (!m->at_ok) {
        m->at = fs_atan2(B, A);
        m->at_ok = 1;
    }
    return fs_sdd_dc_wrap(m->at + fs_acos(x));
}

/* floor(x) as a long, inline (libm's floor is a call at -O2): exact for the
 * finite, moderate arguments of the cell arithmetic. */
static inline long fs_sdd_floor(double x)
{
    long i = (long)x;
    return i - (x < (double)i);
}

/* Wrap into [0, L) by branches (no fmod): exact for the small offsets of a drop. */
static inline double fs_sdd_wrap(double x, double L)
{
    while (x < 0)
        x += L;
    while (x >= L)
        x -= L;
    return x;
}

/* Nearest periodic image of a difference v (into [-L/2, L/2]). */
static inline double fs_sdd_near_image(double v, double L)
{
    while (v > 0.5 * L)
        v -= L;
    while (v < -0.5 * L)
        v += L;
    return v;
}

/* Column index of an unwrapped cell index, and the image shift it implies. */
static inline int fs_sdd_wrap_cell(long i, int nc, int *shift)
{
    int sh = 0;
    while (i < 0) {
        i += nc;
        sh--;
    }
    while (i >= nc) {
        i -= nc;
        sh++;
    }
    *shift = sh;
    return (int)i;
}

/* Cell of a wrapped coordinate x in [0, L), clamped to [0, nc). */
static inline int fs_sdd_cell_of(double x, double inv_cs, int nc)
{
    int i = (int)(x * inv_cs);
    if (i >= nc)
        i = nc - 1;
    if (i < 0)
        i = 0;
    return i;
}

/* First index i in the ascending heights zc[0], zc[stride], ..., zc[(n-1) stride]
 * with zc[i stride] >= v (> v when strict).  Queries come mostly near the top of
 * a column (clusters land on the surface), so gallop down from the top and
 * finish by bisection: O(log k) for k heights above v. */
static inline uint32_t fs_sdd_zsearch_stride(const double *zc, uint32_t stride, uint32_t n,
                                             double v, int strict)
{
    uint32_t hi = n, step = 1, lo;
    for (;;) {
        if (step >= hi) {
            lo = 0;
            break;
        }
        double z = zc[(size_t)(hi - step) * stride];
        if (strict ? z <= v : z < v) {
            lo = hi - step + 1;
            hi = hi - step / 2;
            break;
        }
        step *= 2;
    }
    /* the answer lies in [lo, hi] */
    if (lo > hi)
        lo = hi;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (strict ? zc[(size_t)mid * stride] <= v : zc[(size_t)mid * stride] < v)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

#endif
