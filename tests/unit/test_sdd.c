/* test_sdd.c: the steepest-descent deposition engine through its one face
 * (sdd.h), every case and property written once and run for both dimensions:
 * analytic cases in a vertical plane (a 3D drop in the plane y = const behaves
 * as the 2D one), then properties of random sequential deposits (no overlap,
 * every cluster at rest by the rule of docs/model.md §7.4, rigid clusters, no
 * rise of the centre of mass, symmetric contacts, determinism). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "sdd.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TOL 1e-9

static const int dims[2] = {2, 3};

static fs_sdd *mk(int dim, double L)
{
    fs_sdd *s = NULL;
    fs_error e;
    assert_int_equal(fs_sdd_create(dim, L, 64, &s, &e), FS_OK);
    assert_int_equal(fs_sdd_dim(s), dim);
    return s;
}

static void fix(fs_sdd *s, double x, double y, double z)
{
    double p[3] = {x, y, z};
    fs_error e;
    assert_int_equal(fs_sdd_add_fixed(s, p, &e), FS_OK);
}

static void drop1(fs_sdd *s, double x, double y, double *out, fs_sdd_stats *st)
{
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 0);
    double b[3] = {0, 0, 0};
    fs_error e;
    if (fs_sdd_drop(s, &p, b, 1, x, y, &r, out, st, &e))
        fail_msg("drop failed: %s", e.msg);
}

static void assert_near(double a, double b, double tol)
{
    if (!(fabs(a - b) <= tol))
        fail_msg("%.17g != %.17g (|diff| = %.3g > %.3g)", a, b, fabs(a - b), tol);
}

static void assert_pos(const double *p, double x, double y, double z)
{
    assert_near(p[0], x, TOL);
    assert_near(p[1], y, TOL);
    assert_near(p[2], z, TOL);
}

/* The plane of the analytic cases: y = 0 in 2D (its only plane), y = 3.7 in 3D. */
static double plane_y(int dim) { return dim == 3 ? 3.7 : 0; }

static void test_on_ground(void **state)
{
    (void)state;
    for (int i = 0; i < 2; i++) {
        int dim = dims[i];
        fs_sdd *s = mk(dim, 10);
        double out[3], y = plane_y(dim);
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        drop1(s, 3.3, y, out, &st);
        assert_pos(out, 3.3, y, 0.5);
        assert_int_equal(st.ground, 1);
        assert_int_equal(st.events, 1);
        assert_int_equal(fs_sdd_count(s), 1);
        double p[3];
        fs_sdd_position(s, 0, p);
        assert_pos(p, 3.3, y, 0.5);
        fs_sdd_destroy(s);
    }
}

/* Off-centre onto one fixed particle (on the ground, or floating): contact at
 * horizontal offset +-0.3, roll about the fixed centre until level with it
 * (E4) at x = q_x +- 1 on the side it started, then fall to the ground. */
static void test_off_centre(void **state)
{
    (void)state;
    double zs[2] = {0.5, 3.5}, off[2] = {0.3, -0.3};
    for (int i = 0; i < 2; i++)
        for (int h = 0; h < 2; h++)
            for (int side = 0; side < 2; side++) {
                int dim = dims[i];
                double y = plane_y(dim), out[3];
                fs_sdd *s = mk(dim, 10);
                fix(s, 5, y, zs[h]);
                fs_sdd_stats st;
                fs_sdd_stats_init(&st);
                drop1(s, 5 + off[side], y, out, &st);
                assert_pos(out, side ? 4 : 6, y, 0.5);
                assert_int_equal(st.rolls1, 1);
                assert_int_equal(st.rolls2, 0);
                assert_int_equal(st.tilts + st.stalls + st.freezes + st.frustrated_steps, 0);
                assert_int_equal(st.falls, h ? 2 : 1);
                assert_true(st.max_rise <= 1e-10);
                fs_sdd_destroy(s);
            }
}

/* Across the periodic boundary: a fixed particle at x = 0.1 catches a drop at
 * x = L - 0.2 (offset -0.3 through the seam); it rolls off to x = -0.9 = L - 0.9. */
static void test_periodic(void **state)
{
    (void)state;
    for (int i = 0; i < 2; i++) {
        int dim = dims[i];
        double L = 7, y = plane_y(dim), out[3];
        fs_sdd *s = mk(dim, L);
        fix(s, 0.1, y, 0.5);
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        drop1(s, L - 0.2, y, out, &st);
        assert_pos(out, L - 0.9, y, 0.5);
        assert_int_equal(st.rolls1, 1);
        fs_sdd_destroy(s);
    }
}

/* -------------------------------------------------------- properties */

/* A cluster of the sequence: one particle, a rod of two or three, or (3D) a
 * bent trimer; body-frame coordinates (x, y, z), y = 0 in 2D. */
static int shape(int dim, int kind, double *b)
{
    memset(b, 0, 9 * sizeof(double));
    if (kind == 0)
        return 1;
    if (kind == 1) {
        b[0] = -0.5;
        b[3] = 0.5;
        return 2;
    }
    b[0] = -1;
    b[6] = 1;
    if (dim == 3 && kind == 3) {
        b[6] = 0;
        b[7] = 1;
    }
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++)
        for (int a = 0; a < 3; a++)
            c[a] += b[3 * k + a] / 3;
    for (int k = 0; k < 3; k++)
        for (int a = 0; a < 3; a++)
            b[3 * k + a] -= c[a];
    return 3;
}

static double near_image(double v, double L)
{
    while (v > 0.5 * L)
        v -= L;
    while (v < -0.5 * L)
        v += L;
    return v;
}

/* Squared distance of particles i and k of pos[3*m] (nearest horizontal image). */
static double dist2(const double *pos, int i, int k, double L)
{
    double d2 = 0;
    for (int a = 0; a < 3; a++) {
        double v = pos[3 * i + a] - pos[3 * k + a];
        if (a < 2)
            v = near_image(v, L);
        d2 += v * v;
    }
    return d2;
}

/* ndrop random clusters onto the floor of period L; their final centres into
 * pos (3 per particle), the first index of each cluster into first[]. */
static size_t deposit(fs_sdd *s, uint64_t seed, int ndrop, double *pos, size_t *first,
                      fs_sdd_stats *st)
{
    int dim = fs_sdd_dim(s);
    double L = fs_sdd_period(s);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_rng r = fs_rng_key(seed, 0, FS_RNG_TEST, 0);
    size_t n = 0;
    for (int i = 0; i < ndrop; i++) {
        double b[9], rb[9];
        int m = shape(dim, (int)(fs_rng_next(&r) % 4), b);
        memcpy(rb, b, sizeof b);
        fs_sdd_random_rotation(dim, &r, rb, m);
        double x = L * fs_rng_uniform(&r), y = L * fs_rng_uniform(&r);
        first[i] = n;
        fs_error e;
        if (fs_sdd_drop(s, &p, rb, m, x, y, &r, pos + 3 * n, st, &e))
            fail_msg("drop %d failed: %s", i, e.msg);
        /* rigid: the internal distances are kept */
        for (int a = 0; a < m; a++)
            for (int k = a + 1; k < m; k++)
                assert_near(sqrt(dist2(pos + 3 * n, a, k, L)), sqrt(dist2(b, a, k, INFINITY)), TOL);
        for (int k = 0; k < m; k++) {
            assert_true(pos[3 * (n + (size_t)k) + 2] >= 0.5);
            if (dim == 2)
                assert_true(pos[3 * (n + (size_t)k) + 1] == 0);
        }
        n += (size_t)m;
    }
    first[ndrop] = n;
    return n;
}

static void check_sequence(int dim, double L, uint64_t seed)
{
    enum { NDROP = 1000 };
    double *pos = malloc(sizeof(double) * 9 * NDROP), *pos2 = malloc(sizeof(double) * 9 * NDROP);
    size_t first[NDROP + 1];
    assert_non_null(pos);
    assert_non_null(pos2);
    fs_sdd *s = mk(dim, L);
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    size_t n = deposit(s, seed, NDROP, pos, first, &st);
    assert_int_equal(fs_sdd_count(s), n);
    assert_true(st.max_rise <= 1e-10);
    assert_true(st.rolls1 > 0 && (dim == 2 || st.rolls2 > 0)); /* the rolls are exercised */
    fs_error e;
    double dmin;
    assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
    assert_true(dmin >= 1 - TOL);
    /* every cluster at rest on what lay below it when it landed */
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    int unstable = 0;
    for (int i = 0; i < NDROP; i++) {
        int stable = 0, m = (int)(first[i + 1] - first[i]);
        assert_int_equal(fs_sdd_check_rest(s, &p, pos + 3 * first[i], m, first[i], &stable, &e),
                         FS_OK);
        unstable += !stable;
    }
    assert_true(unstable <= st.freezes);
    /* contacts come in pairs, at most the kissing number each */
    int *cnt = malloc(sizeof(int) * n);
    assert_non_null(cnt);
    assert_int_equal(fs_sdd_contacts(s, p.eps_c, cnt, &e), FS_OK);
    long sum = 0;
    for (size_t i = 0; i < n; i++) {
        assert_true(cnt[i] >= 0 && cnt[i] <= (dim == 3 ? 12 : 6));
        sum += cnt[i];
    }
    assert_int_equal(sum % 2, 0);
    /* determinism: the same inputs give the same bytes, also after a clear */
    fs_sdd_clear(s);
    fs_sdd_stats st2;
    fs_sdd_stats_init(&st2);
    assert_int_equal(deposit(s, seed, NDROP, pos2, first, &st2), n);
    assert_memory_equal(pos, pos2, sizeof(double) * 3 * n);
    assert_int_equal(st.events, st2.events);
    free(cnt);
    free(pos);
    free(pos2);
    fs_sdd_destroy(s);
}

/* The contact count and the smallest distance on several threads are those
 * of one thread: a block of 12000 (3D) or 5000 (2D) particles, spacing 1 plus
 * a jitter of 1e-8 (every pair distance at the edge of the contact
 * tolerance), above a random deposit. */
static void test_contacts_threads(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        enum { NDROP = 300 };
        double pos[9 * NDROP];
        size_t first[NDROP + 1];
        fs_sdd *s = mk(dim, 40);
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        deposit(s, 5, NDROP, pos, first, &st);
        fs_rng r = fs_rng_key(9, 0, FS_RNG_TEST, (uint64_t)dim);
        fs_error e;
        int nz = dim == 3 ? 15 : 125, ny = dim == 3 ? 20 : 1;
        for (int k = 0; k < nz; k++)
            for (int j = 0; j < ny; j++)
                for (int i = 0; i < 40; i++) {
                    double q[3] = {i + 0.5 + 1e-8 * fs_rng_uniform(&r),
                                   dim == 3 ? j + 0.5 + 1e-8 * fs_rng_uniform(&r) : 0,
                                   40 + k + 1e-8 * fs_rng_uniform(&r)};
                    assert_int_equal(fs_sdd_add_fixed(s, q, &e), FS_OK);
                }
        size_t n = fs_sdd_count(s);
        assert_true(n > 4096); /* above the size from which the count is threaded */
        int *c1 = malloc(sizeof(int) * n), *c4 = malloc(sizeof(int) * n);
        assert_non_null(c1);
        assert_non_null(c4);
        double d1, d4;
        assert_int_equal(fs_sdd_contacts(s, 1e-8, c1, &e), FS_OK);
        assert_int_equal(fs_sdd_min_distance(s, &d1, &e), FS_OK);
        fs_sdd_set_threads(s, 4);
        assert_int_equal(fs_sdd_contacts(s, 1e-8, c4, &e), FS_OK);
        assert_int_equal(fs_sdd_min_distance(s, &d4, &e), FS_OK);
        assert_memory_equal(c1, c4, sizeof(int) * n);
        assert_memory_equal(&d1, &d4, sizeof d1);
        /* each block particle touches its 2 D lattice neighbours (fewer on the
         * block's faces): between D and 2 D on average */
        long sum = 0;
        for (size_t i = n - (size_t)(nz * ny * 40); i < n; i++)
            sum += c1[i];
        double mean = (double)sum / (double)(nz * ny * 40);
        assert_true(mean > dim && mean < 2 * dim);
        free(c1);
        free(c4);
        fs_sdd_destroy(s);
    }
}

/* Brute force over the images within one period: the number of images of
 * other particles within r of particle i, and the smallest squared distance
 * of the pairs within 1. */
static int brute_count(const double *pos, size_t n, int dim, double L, size_t i, double r,
                       double *best)
{
    int c = 0;
    for (size_t j = 0; j < n; j++)
        for (int sy = dim == 3 ? -1 : 0; sy <= (dim == 3 ? 1 : 0); sy++)
            for (int sx = -1; sx <= 1; sx++) {
                if (i == j && sx == 0 && sy == 0)
                    continue;
                double ev[3] = {pos[3 * i] - (pos[3 * j] + sx * L),
                                pos[3 * i + 1] - (pos[3 * j + 1] + sy * L),
                                pos[3 * i + 2] - pos[3 * j + 2]};
                double dd = ev[0] * ev[0] + ev[1] * ev[1] + ev[2] * ev[2];
                c += dd <= r * r;
                if (dd <= 1 && dd < *best)
                    *best = dd;
            }
    return c;
}

/* The contact count and the smallest distance against brute force, with
 * many pairs across a gap of one cell or corner to corner (the pairs the sweep
 * prunes by their distance from a cell): half the centres within 1e-9 of the
 * cell edges of a grid of spacing 1 (so that pairs two cells apart lie within
 * the contact tolerance), half at random (overlaps do not matter here). */
static void test_contacts_brute(void **state)
{
    (void)state;
    for (int di = 0; di < 2; di++) {
        const int dim = dims[di];
        const double L = 7, eps = 1e-8;
        enum { N = 700 };
        double pos[3 * N];
        fs_sdd *s = mk(dim, L);
        fs_rng r = fs_rng_key(3, 0, FS_RNG_TEST, (uint64_t)dim);
        fs_error e;
        for (int k = 0; k < N; k++) {
            double *q = pos + 3 * k;
            for (int a = 0; a < 3; a++) {
                double u = fs_rng_uniform(&r);
                if (k % 2) /* near an edge: an integer +- up to 1e-9 */
                    q[a] = floor(u * L) + (fs_rng_uniform(&r) - 0.5) * 2e-9;
                else
                    q[a] = u * L;
            }
            q[0] = fmod(q[0] + L, L);
            q[1] = dim == 3 ? fmod(q[1] + L, L) : 0;
            q[2] = 1 + fmod(q[2], dim == 3 ? 3 : 20);
            assert_int_equal(fs_sdd_add_fixed(s, q, &e), FS_OK);
        }
        int *cnt = malloc(sizeof(int) * N);
        assert_non_null(cnt);
        double dmin, best = INFINITY;
        assert_int_equal(fs_sdd_contacts(s, eps, cnt, &e), FS_OK);
        assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
        long sum = 0, edge = 0;
        for (size_t i = 0; i < N; i++) {
            int c = brute_count(pos, N, dim, L, i, 1 + eps, &best);
            if (c != cnt[i])
                fail_msg("dim %d, particle %zu: %d contacts, brute force %d", dim, i, cnt[i], c);
            sum += c;
            /* pairs of edge centres two cells apart, within the tolerance */
            double dd = INFINITY;
            edge += i % 2 && brute_count(pos, N, dim, L, i, 1 + eps, &dd) >
                                 brute_count(pos, N, dim, L, i, 1 - 1e-8, &dd);
        }
        assert_true(sum > N);       /* (the counts are not trivial) */
        assert_true(edge > N / 20); /* (and many pairs lie at the tolerance) */
        assert_near(dmin, sqrt(best), 1e-12);
        free(cnt);
        fs_sdd_destroy(s);
    }
}

/* The smallest distance that the contact count found is kept only until a
 * particle is added: two particles 1.5 apart, counted, then a third 0.9 from
 * the first. */
static void test_min_distance_kept(void **state)
{
    (void)state;
    for (int di = 0; di < 2; di++) {
        const int dim = dims[di];
        fs_sdd *s = mk(dim, 10);
        fs_error e;
        int cnt[3];
        double dmin;
        fix(s, 2, dim == 3 ? 2 : 0, 1);
        fix(s, 3.5, dim == 3 ? 2 : 0, 1);
        assert_int_equal(fs_sdd_contacts(s, 1e-8, cnt, &e), FS_OK);
        assert_int_equal(cnt[0] + cnt[1], 0);
        assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
        /* no pair within 1: above 1 (infinite, or the largest double's root
         * where the compiler's OpenMP starts a minimum there) */
        if (!(dmin > 1))
            fail_msg("dim %d: smallest distance %.17g, no pair within 1", dim, dmin);
        fix(s, 2, dim == 3 ? 2 : 0, 1.9);
        assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
        assert_near(dmin, 0.9, 1e-12);
        fs_sdd_destroy(s);
    }
}

/* A sediment sized for 3e5 particles, whose centre arrays (2.4 MB each) come
 * from the large-array allocator (huge pages where the kernel gives them),
 * filled to capacity with a simple cubic (square in 2D) lattice of spacing 1:
 * every particle has 6 (4) contacts but those of the bottom and top layers
 * one fewer (the ground is not a contact), and the smallest distance is 1. */
static void test_full_lattice(void **state)
{
    (void)state;
    for (int di = 0; di < 2; di++) {
        const int dim = dims[di];
        const int side = dim == 3 ? 50 : 1000, layers = dim == 3 ? 120 : 300;
        const size_t per = dim == 3 ? (size_t)side * side : (size_t)side;
        const size_t n = per * (size_t)layers;
        fs_sdd *s = NULL;
        fs_error e;
        assert_int_equal(fs_sdd_create(dim, side, n, &s, &e), FS_OK);
        for (int k = 0; k < layers; k++)
            for (int j = 0; j < (dim == 3 ? side : 1); j++)
                for (int i = 0; i < side; i++)
                    fix(s, i + 0.5, dim == 3 ? j + 0.5 : 0, k + 0.5);
        assert_int_equal(fs_sdd_count(s), n);
        int *cnt = malloc(n * sizeof *cnt);
        assert_non_null(cnt);
        assert_int_equal(fs_sdd_contacts(s, 1e-6, cnt, &e), FS_OK);
        long total = 0;
        for (size_t i = 0; i < n; i++)
            total += cnt[i];
        assert_int_equal(total, (long)n * 2 * dim - 2 * (long)per);
        double dmin;
        assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
        assert_true(dmin == 1.0);
        free(cnt);
        fs_sdd_destroy(s);
    }
}

static void test_random_properties(void **state)
{
    (void)state;
    const double Ls[3] = {4.5, 8, 12}; /* >= twice the widest cluster */
    for (int i = 0; i < 2; i++)
        for (int l = 0; l < 3; l++)
            check_sequence(dims[i], Ls[l], (uint64_t)(10 * l + dims[i]));
}

/* A cluster whose particles' heights differ by a subnormal amount: the sweep
 * orders them by height in bins of width spread / m, here an infinite
 * number per unit (it wrote out of bounds).  A horizontal dimer onto one
 * fixed particle: at rest, rigid, no overlap. */
static void test_subnormal_heights(void **state)
{
    (void)state;
    for (int i = 0; i < 2; i++) {
        int dim = dims[i];
        fs_sdd *s = mk(dim, 20);
        fix(s, 10, 10, 0.5);
        double d = 1e-310, body[6] = {-0.5, 0, -d, 0.5, 0, d}, out[6];
        fs_sdd_params p;
        fs_sdd_params_default(&p);
        fs_rng r = fs_rng_key(1, 1, FS_RNG_TEST, 0);
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        fs_error e;
        if (fs_sdd_drop(s, &p, body, 2, 11.0, 10.2, &r, out, &st, &e))
            fail_msg("drop failed: %s", e.msg);
        assert_true(st.rolls1 + st.rolls2 >= 1); /* (it rolled: the sweep ran) */
        double dx = out[3] - out[0], dy = dim == 3 ? out[4] - out[1] : 0, dz = out[5] - out[2];
        dx -= 20 * round(dx / 20);
        dy -= 20 * round(dy / 20);
        assert_near(sqrt(dx * dx + dy * dy + dz * dz), 1, TOL);
        for (int k = 0; k < 2; k++) {
            const double *q = out + 3 * k;
            double ex = q[0] - 10, ey = dim == 3 ? q[1] - 10 : 0, ez = q[2] - 0.5;
            assert_true(q[2] >= 0.5 - TOL);
            assert_true(sqrt(ex * ex + ey * ey + ez * ez) >= 1 - TOL);
        }
        int stable = 0;
        assert_int_equal(fs_sdd_check_rest(s, &p, out, 2, 1, &stable, &e), FS_OK);
        assert_true(stable);
        fs_sdd_destroy(s);
    }
}

static void test_bad_input(void **state)
{
    (void)state;
    fs_sdd *s = NULL;
    fs_error e;
    assert_int_equal(fs_sdd_create(4, 10, 16, &s, &e), FS_EINVAL);
    assert_null(s);
    assert_int_equal(fs_sdd_create(2, 1.5, 16, &s, &e), FS_EINVAL);
    assert_int_equal(fs_sdd_create(3, 1.5, 16, &s, &e), FS_EINVAL);
    for (int i = 0; i < 2; i++) {
        s = mk(dims[i], 10);
        double p[3] = {1, 1, 0.2};
        assert_int_equal(fs_sdd_add_fixed(s, p, &e), FS_EINVAL);
        fs_sdd_params par;
        fs_sdd_params_default(&par);
        fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 0);
        double b[3] = {0, 0, 0}, out[3];
        assert_int_equal(fs_sdd_drop(s, &par, b, 0, 1, 1, &r, out, NULL, &e), FS_EINVAL);
        assert_int_equal(fs_sdd_drop(s, &par, b, 1, NAN, 1, &r, out, NULL, &e), FS_EINVAL);
        assert_int_equal(fs_sdd_count(s), 0);
        fs_sdd_destroy(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_on_ground),         cmocka_unit_test(test_off_centre),
        cmocka_unit_test(test_periodic),          cmocka_unit_test(test_random_properties),
        cmocka_unit_test(test_bad_input),         cmocka_unit_test(test_contacts_threads),
        cmocka_unit_test(test_contacts_brute),    cmocka_unit_test(test_min_distance_kept),
        cmocka_unit_test(test_subnormal_heights), cmocka_unit_test(test_full_lattice),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
