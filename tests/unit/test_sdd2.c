/* test_sdd2.c: the 2D steepest-descent deposition engine (docs/model.md §7 in the x-z
 * plane) through its instance API; the cases both dimensions share are in
 * test_sdd.c.  Analytic cases with positions checked to 1e-9, then properties
 * over many random clusters on random sediments (checked against an
 * independent brute-force implementation of the 2D rest rule), then a deposit
 * of 20000 single disks (bulk solid fraction and coordination). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "sdd2.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#define TOL 1e-9
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static fs_sdd2 *mk(double L)
{
    fs_sdd2 *s = NULL;
    fs_error e;
    assert_int_equal(fs_sdd2_create(L, 64, &s, &e), FS_OK);
    return s;
}

static void fix(fs_sdd2 *s, double x, double z)
{
    double p[2] = {x, z};
    fs_error e;
    assert_int_equal(fs_sdd2_add_fixed(s, p, &e), FS_OK);
}

static void drop(fs_sdd2 *s, const double *body, int m, double x, double *out, fs_sdd_stats *st)
{
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 0);
    fs_error e;
    fs_status rc = fs_sdd2_drop(s, &p, body, m, x, &r, out, st, &e);
    if (rc)
        fail_msg("drop failed: %s", e.msg);
}

static void assert_near(double a, double b, double tol)
{
    if (!(fabs(a - b) <= tol))
        fail_msg("%.17g != %.17g (|diff| = %.3g > %.3g)", a, b, fabs(a - b), tol);
}

static void assert_pos(const double *p, double x, double z)
{
    assert_near(p[0], x, TOL);
    assert_near(p[1], z, TOL);
}

static int remedies(const fs_sdd_stats *st)
{
    return (int)(st->frustrated_steps + st->tilts + st->stalls + st->redrops + st->freezes);
}

/* --------------------------------------------------------------- cases */

/* Into the pocket between two touching disks on the ground: rests at the apex
 * z = 1/2 + sqrt(3)/2 touching both, also at the height of a tall needle. */
static void test_pocket(void **state)
{
    (void)state;
    double zb[2] = {0.5, 1e5 + 0.5};
    for (int i = 0; i < 2; i++) {
        fs_sdd2 *s = mk(10);
        fix(s, 4.5, zb[i]);
        fix(s, 5.5, zb[i]);
        double b[2] = {0, 0}, out[2];
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        drop(s, b, 1, 5.05, out, &st);
        assert_near(out[0], 5, TOL);
        assert_near(out[1], zb[i] + sqrt(3) / 2, i ? 2e-11 * zb[i] : TOL);
        assert_int_equal(st.ground, 0);
        assert_int_equal(remedies(&st), 0);
        int cnt[3];
        fs_error e;
        assert_int_equal(fs_sdd2_contacts(s, 1e-8, cnt, &e), FS_OK);
        assert_int_equal(cnt[2], 2);
        fs_sdd_params p;
        fs_sdd_params_default(&p);
        int stable = 0;
        assert_int_equal(fs_sdd2_check_rest(s, &p, out, 1, 2, &stable, &e), FS_OK);
        assert_true(stable);
        fs_sdd2_destroy(s);
    }
}

/* Onto two disks 1.5 apart: lands on one, rolls into the other, rests touching
 * both at x = 5, z = 1/2 + sqrt(1 - 0.75^2), from either side. */
static void test_two_apart(void **state)
{
    (void)state;
    double xs[2] = {5.1, 4.6};
    for (int i = 0; i < 2; i++) {
        fs_sdd2 *s = mk(10);
        fix(s, 4.25, 0.5);
        fix(s, 5.75, 0.5);
        double b[2] = {0, 0}, out[2];
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        drop(s, b, 1, xs[i], out, &st);
        assert_pos(out, 5, 0.5 + sqrt(1 - 0.75 * 0.75));
        assert_int_equal(st.rolls1, 1);
        assert_int_equal(st.ground, 0);
        assert_int_equal(remedies(&st), 0);
        double q[2];
        fs_sdd2_position(s, 0, q);
        assert_near(hypot(out[0] - q[0], out[1] - q[1]), 1, 1e-12);
        fs_sdd2_position(s, 1, q);
        assert_near(hypot(out[0] - q[0], out[1] - q[1]), 1, 1e-12);
        fs_sdd2_destroy(s);
    }
}

/* A horizontal rigid chain of n = 2 or 3 disks lands with its left end on a
 * fixed disk on the ground (horizontal offset 0.1, polar angle psi0 = asin 0.1)
 * and pivots about the fixed centre until its right end touches the ground:
 * after the rotation theta the end is at height 1/2 + cos(psi0 + theta) -
 * (n - 1) sin(theta) = 1/2, i.e. tan(theta) = cos(psi0) / (n - 1 + sin(psi0)). */
static void test_chain_pivot(void **state)
{
    (void)state;
    for (int n = 2; n <= 3; n++) {
        fs_sdd_cluster cl;
        fs_error e;
        char spec[16];
        snprintf(spec, sizeof spec, "chain:%d", n);
        assert_int_equal(fs_sdd2_cluster_parse(spec, &cl, &e), FS_OK);
        assert_int_equal(cl.m, n);
        double R[4] = {1, 0, 0, 1}, b[6], out[6];
        fs_sdd2_rotate(R, cl.xyz, n, b);
        fs_sdd2 *s = mk(10);
        fix(s, 5, 0.5);
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        /* left end at 5.1 */
        drop(s, b, n, 5.1 + 0.5 * (n - 1), out, &st);
        double psi0 = asin(0.1), th = atan(cos(psi0) / (n - 1 + sin(psi0)));
        double ax = 5 + sin(psi0 + th), az = 0.5 + cos(psi0 + th);
        for (int k = 0; k < n; k++)
            assert_pos(out + 2 * k, ax + k * cos(th), az - k * sin(th));
        assert_near(out[2 * (n - 1) + 1], 0.5, 1e-12);
        for (int k = 0; k + 1 < n; k++)
            assert_near(hypot(out[2 * k + 2] - out[2 * k], out[2 * k + 3] - out[2 * k + 1]), 1,
                        1e-12);
        assert_int_equal(st.rolls1, 1);
        assert_int_equal(st.ground, 1);
        assert_int_equal(remedies(&st), 0);
        fs_sdd2_destroy(s);
        fs_sdd_cluster_free(&cl);
    }
}

/* Hanging (E3): a rigid cluster whose disk A lands exactly on top of a floating
 * fixed disk q, with its centre of mass far to the side and below A (the angle
 * between A - q and c - q exceeds 90 degrees).  It rolls about q until c is
 * straight below q, the lowest point of its circle, while A is still above the
 * level of q: no admissible descending motion is left and it hangs there. */
static void test_hanging_e3(void **state)
{
    (void)state;
    double b[10] = {0, 0, -1.5, -1.6, -2.5, -1.6, -1.5, -2.6, -2.5, -2.6}, out[10];
    double c[2] = {0, 0};
    for (int k = 0; k < 5; k++) {
        c[0] += b[2 * k] / 5;
        c[1] += b[2 * k + 1] / 5;
    }
    for (int k = 0; k < 5; k++) {
        b[2 * k] -= c[0];
        b[2 * k + 1] -= c[1];
    }
    fs_sdd2 *s = mk(20);
    const double qx = 10, qz = 10.5;
    fix(s, qx, qz);
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    drop(s, b, 5, qx - b[0], out, &st);
    /* c - q at contact: (b_c - b_A) + (0, 1) */
    double cx = -b[0], cz = 1 - b[1];
    double th = -M_PI / 2 - atan2(cz, cx); /* counter-clockwise to the bottom */
    double ct = cos(th), sn = sin(th);
    for (int k = 0; k < 5; k++) {
        double vx = b[2 * k] - b[0], vz = b[2 * k + 1] - b[1] + 1; /* p_k - q at contact */
        assert_pos(out + 2 * k, qx + ct * vx - sn * vz, qz + sn * vx + ct * vz);
    }
    double fc[2] = {0, 0};
    for (int k = 0; k < 5; k++) {
        fc[0] += out[2 * k] / 5;
        fc[1] += out[2 * k + 1] / 5;
    }
    assert_near(fc[0], qx, TOL);
    assert_true(fc[1] < qz);
    assert_true(out[1] > qz); /* A still above the level of q */
    assert_int_equal(st.rolls1, 1);
    assert_int_equal(st.falls, 1);
    assert_int_equal(st.ground, 0);
    assert_int_equal(remedies(&st), 0);
    fs_sdd2_destroy(s);
}

/* Rolling across the periodic boundary in both directions, and the pocket
 * straddling it. */
static void test_periodic(void **state)
{
    (void)state;
    double b[2] = {0, 0}, out[2];
    fs_sdd2 *s = mk(10);
    fix(s, 9.7, 3.5);
    drop(s, b, 1, 9.95, out, NULL);
    assert_pos(out, 0.7, 0.5);
    fs_sdd2_destroy(s);

    s = mk(10);
    fix(s, 0.2, 3.5);
    drop(s, b, 1, 9.9, out, NULL); /* offset -0.3 through the boundary */
    assert_pos(out, 9.2, 0.5);
    fs_sdd2_destroy(s);

    s = mk(10);
    fix(s, 9.5, 0.5);
    fix(s, 0.5, 0.5);
    drop(s, b, 1, 0.03, out, NULL);
    assert_near(out[0] < 5 ? out[0] : out[0] - 10, 0, TOL);
    assert_near(out[1], 0.5 + sqrt(3) / 2, TOL);
    fs_sdd2_destroy(s);

    /* a chain:3 lying across the boundary lands flat on the ground */
    s = mk(10);
    double c3[6] = {-1, 0, 0, 0, 1, 0}, o3[6];
    drop(s, c3, 3, 0.2, o3, NULL);
    assert_pos(o3, 9.2, 0.5);
    assert_pos(o3 + 2, 0.2, 0.5);
    assert_pos(o3 + 4, 1.2, 0.5);
    fs_sdd2_destroy(s);
}

/* Exactly balanced above a fixed disk: a seeded tilt picks the sense, it rolls
 * off and ends on the ground at distance 1 from the fixed centre. */
static void test_balanced_tilt(void **state)
{
    (void)state;
    fs_sdd2 *s = mk(10);
    fix(s, 5, 0.5);
    double b[2] = {0, 0}, out[2];
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    drop(s, b, 1, 5, out, &st);
    assert_near(out[1], 0.5, TOL);
    assert_near(fabs(out[0] - 5), 1, TOL);
    assert_int_equal(st.tilts, 1);
    fs_sdd2_destroy(s);
}

/* Shapes and rotations. */
static void test_shapes(void **state)
{
    (void)state;
    fs_sdd_cluster c;
    fs_error e;
    assert_int_equal(fs_sdd2_cluster_parse("disk", &c, &e), FS_OK);
    assert_int_equal(c.m, 1);
    fs_sdd_cluster_free(&c);
    assert_int_equal(fs_sdd2_cluster_parse("chain:4", &c, &e), FS_OK);
    assert_int_equal(c.m, 4);
    assert_near(c.xyz[0], -1.5, 0);
    assert_near(c.xyz[9], 1.5, 0);
    fs_sdd_cluster_free(&c);
    assert_int_equal(fs_sdd2_cluster_parse("chain:0", &c, &e), FS_EINVAL);
    assert_int_equal(fs_sdd2_cluster_parse("sphere", &c, &e), FS_EINVAL);
    assert_int_equal(fs_sdd2_cluster_parse("hexapod:2", &c, &e), FS_EINVAL);
    char path[] = "/tmp/test_sdd2_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fprintf(f, "3\ncomment\nX 0 0 0\nX 1 0 0\nX 0.5 0 0.8660254037844386\n");
    fclose(f);
    assert_int_equal(fs_sdd2_cluster_parse(path, &c, &e), FS_OK);
    assert_int_equal(c.m, 3);
    fs_sdd_cluster_free(&c);
    f = fopen(path, "w");
    fprintf(f, "2\ncomment\nX 0 0 0\nX 1 1 0\n");
    fclose(f);
    assert_int_equal(fs_sdd2_cluster_parse(path, &c, &e), FS_EINVAL);
    remove(path);
    fs_rng r = fs_rng_key(5, 0, FS_RNG_TEST, 1);
    for (int i = 0; i < 100; i++) {
        double R[4];
        fs_sdd2_rotation(&r, R);
        assert_near(R[0] * R[0] + R[2] * R[2], 1, 1e-15);
        assert_near(R[0], R[3], 0);
        assert_near(R[1], -R[2], 0);
    }
}

/* -------------------------------------------------- property tests */

/* The fixed disks (brute force, every periodic image) as a plain array. */
typedef struct bf_sed {
    double *p;
    size_t n;
    double L;
} bf_sed;

/* Unwrap a connected cluster (touching disks) through its own contacts, from
 * disk 0, nearest images between touching neighbours. */
static void unwrap(const double *pos, int m, double L, double *u)
{
    int done[64] = {0}, queue[64], head = 0, tail = 0;
    assert_true(m <= 64);
    u[0] = pos[0];
    u[1] = pos[1];
    done[0] = 1;
    queue[tail++] = 0;
    while (head < tail) {
        int i = queue[head++];
        for (int k = 0; k < m; k++) {
            if (done[k])
                continue;
            double dx = pos[2 * k] - pos[2 * i];
            while (dx > L / 2)
                dx -= L;
            while (dx < -L / 2)
                dx += L;
            double dz = pos[2 * k + 1] - pos[2 * i + 1];
            if (dx * dx + dz * dz > 1 + 1e-6)
                continue;
            u[2 * k] = u[2 * i] + dx;
            u[2 * k + 1] = pos[2 * k + 1];
            done[k] = 1;
            queue[tail++] = k;
        }
    }
    assert_int_equal(tail, m);
}

/* Independent statement of the 2D rest rule (docs/model.md §7.4), written from
 * the text, brute force over all fixed disks below n: returns 1 when some
 * motion is clearly possible (descends with steepness < -1e-6 and every other
 * contact opens with a cosine > 1e-4), 0 otherwise. */
static int bf_movable(const bf_sed *b, size_t n, const double *pos, int m)
{
    double u[2 * 64], c[2] = {0, 0};
    unwrap(pos, m, b->L, u);
    for (int k = 0; k < m; k++) {
        c[0] += u[2 * k] / m;
        c[1] += u[2 * k + 1] / m;
    }
    int ck[256];
    double cq[2 * 256];
    int nc = 0;
    for (int k = 0; k < m; k++) {
        if (u[2 * k + 1] <= 0.5 + 1e-8)
            return 0; /* the ground is sticky */
        for (size_t j = 0; j < n; j++)
            for (int sh = -1; sh <= 1; sh++) {
                double qx = b->p[2 * j] + sh * b->L, qz = b->p[2 * j + 1];
                double dx = u[2 * k] - qx, dz = u[2 * k + 1] - qz;
                if (dx * dx + dz * dz <= (1 + 1e-8) * (1 + 1e-8)) {
                    assert_true(nc < 256);
                    ck[nc] = k;
                    cq[2 * nc] = qx;
                    cq[2 * nc + 1] = qz;
                    nc++;
                }
            }
    }
    /* the fall: every contact must open, i.e. the cluster disk is below the
     * fixed centre */
    int fall = 1;
    for (int i = 0; i < nc; i++) {
        double nx = u[2 * ck[i]] - cq[2 * i], nz = u[2 * ck[i] + 1] - cq[2 * i + 1];
        if (-nz / hypot(nx, nz) < 1e-4)
            fall = 0;
    }
    if (fall)
        return 1;
    /* a roll about each contacted fixed centre, in the sense that lowers c */
    for (int s = 0; s < nc; s++) {
        double ax = cq[2 * s], az = cq[2 * s + 1];
        double wx = c[0] - ax, wz = c[1] - az;
        double g = -fabs(wx) / hypot(wx, wz);
        if (!(g < -1e-6))
            continue;
        double om = wx > 0 ? -1 : 1;
        int ok = 1;
        for (int i = 0; i < nc && ok; i++) {
            if (cq[2 * i] == ax && cq[2 * i + 1] == az)
                continue; /* the same support */
            double px = u[2 * ck[i]], pz = u[2 * ck[i] + 1];
            double vx = -om * (pz - az), vz = om * (px - ax);
            double nx = px - cq[2 * i], nz = pz - cq[2 * i + 1];
            if ((vx * nx + vz * nz) / (hypot(vx, vz) * hypot(nx, nz)) < 1e-4)
                ok = 0;
        }
        if (ok)
            return 1;
    }
    return 0;
}

/* A random compact cluster of m disks: each new disk touches a random earlier
 * one at a random angle and overlaps none. */
static int random_cluster(fs_rng *r, int m, double *b)
{
    b[0] = b[1] = 0;
    int k = 1;
    int tries = 0;
    while (k < m && tries < 100000) {
        tries++;
        int i = (int)(fs_rng_uniform(r) * k);
        double a = 2 * M_PI * fs_rng_uniform(r);
        double x = b[2 * i] + cos(a), z = b[2 * i + 1] + sin(a);
        int ok = 1;
        for (int j = 0; j < k && ok; j++)
            if (hypot(x - b[2 * j], z - b[2 * j + 1]) < 1 - 1e-12)
                ok = 0;
        if (!ok)
            continue;
        b[2 * k] = x;
        b[2 * k + 1] = z;
        k++;
    }
    double cx = 0, cz = 0;
    for (int j = 0; j < k; j++) {
        cx += b[2 * j];
        cz += b[2 * j + 1];
    }
    for (int j = 0; j < k; j++) {
        b[2 * j] -= cx / k;
        b[2 * j + 1] -= cz / k;
    }
    return k;
}

/* Run one random sequence; write all final positions into pos (returns count). */
static size_t run_sequence(uint64_t seed, double L, double dphi, int ndrops, double *pos,
                           fs_sdd_stats *st, int check)
{
    fs_sdd2 *s = mk(L);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    p.dphi = dphi;
    fs_rng r = fs_rng_key(seed, 0, FS_RNG_TEST, 2);
    fs_error e;
    bf_sed bf = {pos, 0, L};
    size_t n = 0;
    double body[2 * 64], rot[2 * 64];
    int unstable = 0, checked = 0;
    for (int i = 0; i < ndrops; i++) {
        int kind = (int)(fs_rng_uniform(&r) * 4);
        int m;
        if (kind == 0) {
            m = 1;
            body[0] = body[1] = 0;
        } else if (kind == 1) {
            m = 2 + (int)(fs_rng_uniform(&r) * 5);
            for (int k = 0; k < m; k++) {
                body[2 * k] = k - 0.5 * (m - 1);
                body[2 * k + 1] = 0;
            }
        } else {
            m = random_cluster(&r, 2 + (int)(fs_rng_uniform(&r) * 12), body);
        }
        double rad = 0;
        for (int k = 0; k < m; k++)
            rad = fmax(rad, hypot(body[2 * k], body[2 * k + 1]));
        if (L < 2 * rad + 1) { /* it would touch its own image: a single disk instead */
            m = 1;
            body[0] = body[1] = 0;
        }
        double R[4];
        fs_sdd2_rotation(&r, R);
        for (int k = 0; k < m; k++) {
            rot[2 * k] = R[0] * body[2 * k] + R[1] * body[2 * k + 1];
            rot[2 * k + 1] = R[2] * body[2 * k] + R[3] * body[2 * k + 1];
        }
        double x = L * fs_rng_uniform(&r);
        fs_rng sr = fs_rng_key(seed, 1, FS_RNG_TEST, (uint64_t)i);
        int64_t fr0 = st->freezes, rd0 = st->redrops;
        double *out = pos + 2 * n;
        double top = fs_sdd2_count(s) ? -INFINITY : 0.5;
        for (size_t j = 0; j < n; j++)
            if (pos[2 * j + 1] > top)
                top = pos[2 * j + 1];
        assert_int_equal(fs_sdd2_drop(s, &p, rot, m, x, &sr, out, st, &e), FS_OK);
        if (!check) {
            n += (size_t)m;
            continue;
        }
        /* distances preserved */
        double uo[2 * 64];
        unwrap(out, m, L, uo);
        for (int a = 0; a < m; a++)
            for (int b2 = a + 1; b2 < m; b2++) {
                double d1 = hypot(uo[2 * a] - uo[2 * b2], uo[2 * a + 1] - uo[2 * b2 + 1]);
                double d0 = hypot(rot[2 * a] - rot[2 * b2], rot[2 * a + 1] - rot[2 * b2 + 1]);
                if (!(fabs(d1 - d0) <= 1e-12))
                    fail_msg("drop %d (m = %d): distance %d-%d %.17g != %.17g", i, m, a, b2, d1,
                             d0);
            }
        /* no overlap with the sediment */
        for (int k = 0; k < m; k++)
            for (size_t j = 0; j < n; j++) {
                double dx = out[2 * k] - pos[2 * j];
                while (dx > L / 2)
                    dx -= L;
                while (dx < -L / 2)
                    dx += L;
                double dd = hypot(dx, out[2 * k + 1] - pos[2 * j + 1]);
                if (dd < 1 - 1e-9)
                    fail_msg("drop %d: disk %d overlaps fixed %zu (distance %.17g)", i, k, j, dd);
            }
        /* at rest, by the engine's rule and by the independent one (unless frozen
         * or re-dropped, which rest where they stopped) */
        if (st->freezes == fr0 && st->redrops == rd0) {
            int stable = 0;
            assert_int_equal(fs_sdd2_check_rest(s, &p, out, m, n, &stable, &e), FS_OK);
            assert_true(stable);
            bf.n = n;
            checked++;
            if (bf_movable(&bf, n, out, m)) {
                unstable++;
                fail_msg("drop %d (m = %d) is not at rest by the independent rule", i, m);
            }
        }
        /* the centre of mass ends below its release height */
        double cz = 0;
        for (int k = 0; k < m; k++)
            cz += out[2 * k + 1] / m;
        double bmin = INFINITY;
        for (int k = 0; k < m; k++)
            if (rot[2 * k + 1] < bmin)
                bmin = rot[2 * k + 1];
        if (st->redrops == rd0)
            assert_true(cz <= top + 1.5 - bmin + 1e-12);
        n += (size_t)m;
    }
    assert_int_equal(fs_sdd2_count(s), n);
    double dmin;
    assert_int_equal(fs_sdd2_min_distance(s, &dmin, &e), FS_OK);
    if (n > 1)
        assert_true(dmin >= 1 - 1e-9);
    if (check) {
        /* contact counts and the smallest distance against brute force over images */
        int *cnt = malloc(sizeof(int) * (n ? n : 1));
        assert_non_null(cnt);
        assert_int_equal(fs_sdd2_contacts(s, 1e-8, cnt, &e), FS_OK);
        double best = INFINITY;
        for (size_t i = 0; i < n; i++) {
            int c = 0;
            for (size_t j = 0; j < n; j++)
                for (int sh = -3; sh <= 3; sh++) {
                    if (i == j && sh == 0)
                        continue;
                    double dx = pos[2 * i] - (pos[2 * j] + sh * L);
                    double dz = pos[2 * i + 1] - pos[2 * j + 1];
                    double dd = dx * dx + dz * dz;
                    if (dd <= (1 + 1e-8) * (1 + 1e-8))
                        c++;
                    if (dd <= 1 && dd < best)
                        best = dd;
                }
            if (c != cnt[i])
                fail_msg("disk %zu: %d contacts, brute force %d", i, cnt[i], c);
        }
        assert_near(dmin, sqrt(best), 0);
        free(cnt);
    }
    fs_sdd2_destroy(s);
    (void)unstable;
    (void)checked;
    return n;
}

/* The two statements of the rest rule (the engine's fs_sdd2_check_rest and the
 * independent bf_movable) on known states: on one disk near its top it rolls;
 * in the pocket of two it rests; just above the ground, not touching, it falls;
 * on the outer flank of a disk it rolls; a chain:2 lying on two disks under its
 * ends rests. */
static void test_rest_rule(void **state)
{
    (void)state;
    fs_sdd2 *s = mk(10);
    fix(s, 4.5, 0.5);
    fix(s, 5.5, 0.5);
    fix(s, 8, 0.5);
    double fx[6] = {4.5, 0.5, 5.5, 0.5, 8, 0.5};
    bf_sed bf = {fx, 3, 10};
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_error e;
    struct {
        double pos[4];
        int m, stable;
    } cases[] = {
        {{8 + sin(0.3), 0.5 + cos(0.3)}, 1, 0},
        {{5, 0.5 + sqrt(3) / 2}, 1, 1},
        {{9.1, 0.5 + 1e-3}, 1, 0},
        {{5.5 + cos(1.0), 0.5 + sin(1.0)}, 1, 0},
        {{4.5, 1.5, 5.5, 1.5}, 2, 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        int stable = -1;
        assert_int_equal(fs_sdd2_check_rest(s, &p, cases[i].pos, cases[i].m, 3, &stable, &e),
                         FS_OK);
        if (stable != cases[i].stable ||
            bf_movable(&bf, 3, cases[i].pos, cases[i].m) == cases[i].stable)
            fail_msg("case %zu: engine says %d, independent rule %d, expected %d", i, stable,
                     !bf_movable(&bf, 3, cases[i].pos, cases[i].m), cases[i].stable);
    }
    fs_sdd2_destroy(s);
}

static void test_random_properties(void **state)
{
    (void)state;
    const int ndrops = 500;
    double *pos = malloc(sizeof(double) * 2 * 64 * ndrops);
    double *pos2 = malloc(sizeof(double) * 2 * 64 * ndrops);
    assert_non_null(pos);
    assert_non_null(pos2);
    fs_sdd_stats tot;
    fs_sdd_stats_init(&tot);
    for (uint64_t seed = 1; seed <= 8; seed++) {
        double L = seed % 2 ? 12 : (seed == 4 ? 8 : (seed == 2 ? 2.5 : 31.5));
        double dphi = seed == 6 ? 0.1 : (seed == 8 ? 1e-3 : 0.01);
        fs_sdd_stats st, st2;
        fs_sdd_stats_init(&st);
        fs_sdd_stats_init(&st2);
        size_t n = run_sequence(seed, L, dphi, ndrops, pos, &st, 1);
        assert_true(st.max_rise <= 1e-10);
        assert_true(st.min_dist >= 1 - 1e-9);
        /* determinism */
        size_t n2 = run_sequence(seed, L, dphi, ndrops, pos2, &st2, 0);
        assert_int_equal(n, n2);
        assert_memory_equal(pos, pos2, sizeof(double) * 2 * n);
        assert_int_equal(st.events, st2.events);
        tot.drops += st.drops;
        tot.events += st.events;
        tot.frustrated_steps += st.frustrated_steps;
        tot.tilts += st.tilts;
        tot.stalls += st.stalls;
        tot.redrops += st.redrops;
        tot.freezes += st.freezes;
    }
    print_message("random clusters: %lld drops, %.2f events each, frustrated %lld, tilts %lld, "
                  "stalls %lld, redrops %lld, freezes %lld\n",
                  (long long)tot.drops, (double)tot.events / (double)tot.drops,
                  (long long)tot.frustrated_steps, (long long)tot.tilts, (long long)tot.stalls,
                  (long long)tot.redrops, (long long)tot.freezes);
    assert_true(tot.freezes * 1000 <= tot.drops);
    assert_true(tot.frustrated_steps > 0); /* the remedy path is exercised */
    free(pos);
    free(pos2);
}

/* 20000 single disks at L = 100.  Expected: sequential steepest descent of
 * monodisperse disks (each rests on two disks below, or on the sticky ground)
 * builds a packing with triangular patches separated by looser seams; its bulk
 * solid fraction lies between random loose disk packings (~0.80) and the
 * triangular lattice (pi/(2 sqrt 3) = 0.9069); we expect and test 0.80-0.84
 * away from the floor (its first layer is random and loose) and the top; mean
 * coordination in the bulk 4 (each arrival adds two bonds) within 0.1 (ties in
 * crystalline spots add contacts closed within eps_c). */
static void test_dense_deposit(void **state)
{
    (void)state;
    const double L = 100;
    const int N = 20000;
    fs_sdd2 *s = mk(L);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_error e;
    double *pos = malloc(sizeof(double) * 2 * N);
    int *cnt = malloc(sizeof(int) * N);
    assert_non_null(pos);
    assert_non_null(cnt);
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    double b[2] = {0, 0};
    for (int i = 0; i < N; i++) {
        fs_rng pr = fs_rng_key(7, 0, FS_RNG_PLACE, (uint64_t)i);
        fs_rng sr = fs_rng_key(7, 0, FS_RNG_SETTLE, (uint64_t)i);
        double x = L * fs_rng_uniform(&pr);
        assert_int_equal(fs_sdd2_drop(s, &p, b, 1, x, &sr, pos + 2 * i, &st, &e), FS_OK);
    }
    assert_int_equal(fs_sdd2_contacts(s, p.eps_c, cnt, &e), FS_OK);
    double top = 0;
    for (int i = 0; i < N; i++)
        if (pos[2 * i + 1] > top)
            top = pos[2 * i + 1];
    double z0 = 10, z1 = top - 15;
    assert_true(z1 > z0 + 100);
    int nb = 0;
    double cs = 0;
    for (int i = 0; i < N; i++)
        if (pos[2 * i + 1] >= z0 && pos[2 * i + 1] < z1) {
            nb++;
            cs += cnt[i];
        }
    double phi = nb * (M_PI / 4) / (L * (z1 - z0));
    double coord = cs / nb;
    double dmin;
    assert_int_equal(fs_sdd2_min_distance(s, &dmin, &e), FS_OK);
    print_message("dense 2D deposit: N = %d, L = %g, bulk phi = %.4f, bulk coordination = %.4f, "
                  "events/disk = %.3f, frustrated %lld, tilts %lld, stalls %lld, redrops %lld, "
                  "freezes %lld, min distance %.15g\n",
                  N, L, phi, coord, (double)st.events / N, (long long)st.frustrated_steps,
                  (long long)st.tilts, (long long)st.stalls, (long long)st.redrops,
                  (long long)st.freezes, dmin);
    assert_true(phi > 0.81 && phi < 0.84);
    assert_true(fabs(coord - 4) < 0.1);
    assert_true(dmin >= 1 - 1e-9);
    assert_int_equal(st.freezes + st.redrops, 0);
    fs_sdd2_destroy(s);
    free(pos);
    free(cnt);
}

/* Bad input is rejected with FS_EINVAL and changes nothing. */
static void test_bad_input(void **state)
{
    (void)state;
    fs_sdd2 *s = NULL;
    fs_error e;
    assert_int_equal(fs_sdd2_create(1, 10, &s, &e), FS_EINVAL);
    assert_null(s);
    s = mk(10);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 3);
    double b[2] = {0, NAN}, out[2];
    assert_int_equal(fs_sdd2_drop(s, &p, b, 1, 1, &r, out, NULL, &e), FS_EINVAL);
    b[1] = 0;
    assert_int_equal(fs_sdd2_drop(s, &p, b, 0, 1, &r, out, NULL, &e), FS_EINVAL);
    assert_int_equal(fs_sdd2_drop(s, &p, b, 1, INFINITY, &r, out, NULL, &e), FS_EINVAL);
    p.dphi = 0;
    assert_int_equal(fs_sdd2_drop(s, &p, b, 1, 1, &r, out, NULL, &e), FS_EINVAL);
    double q[2] = {1, 0.2};
    assert_int_equal(fs_sdd2_add_fixed(s, q, &e), FS_EINVAL);
    assert_int_equal(fs_sdd2_count(s), 0);
    fix(s, 3, 0.5);
    fs_sdd2_clear(s);
    assert_int_equal(fs_sdd2_count(s), 0);
    fs_sdd2_destroy(s);
}

/* The command with --dim 2: bad input exits 2 naming the parameter and writes
 * nothing; a good run writes packing.xyz (y = 0, the strip's lattice, pbc
 * "T F F") and summary.txt (h = 2<z>, phi = h0/h with h0 = N (pi/4) / L), the
 * same bytes when repeated. */
static void test_cli_deposit2(void **state)
{
    (void)state;
#ifndef FS_BIN
    skip();
#else
    char dir[] = "/tmp/test_sdd2_cli_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char cmd[8192], path[4200];
    const char *bad[] = {"--dim 4",
                         "--dim 2 --shape sphere",
                         "--dim 2 --shape chain:0",
                         "--dim 2 --shape chain:30 --L 20",
                         "--dim 2 --L 1",
                         "--dim 2 --count 0",
                         "--dim 2 --shape /nonexistent.xyz",
                         "--dim 2 --dphi 2",
                         "--shape disk"};
    const char *names[] = {"--dim",   "--shape", "--shape", "--L",    "--L",
                           "--count", "--shape", "--dphi",  "--shape"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        snprintf(cmd, sizeof cmd, "%s deposit %s --out %s/bad >/dev/null 2>%s/err.txt", FS_BIN,
                 bad[i], dir, dir);
        int rc = system(cmd);
        assert_true(WIFEXITED(rc));
        assert_int_equal(WEXITSTATUS(rc), 2);
        snprintf(path, sizeof path, "%s/bad", dir);
        FILE *f = fopen(path, "r");
        assert_null(f);
        snprintf(path, sizeof path, "%s/err.txt", dir);
        f = fopen(path, "r");
        assert_non_null(f);
        char msg[1024] = "";
        size_t got = fread(msg, 1, sizeof msg - 1, f);
        msg[got] = 0;
        fclose(f);
        if (!strstr(msg, names[i]))
            fail_msg("'%s': the message does not name %s: %s", bad[i], names[i], msg);
    }
    snprintf(cmd, sizeof cmd,
             "%s deposit --dim 2 --shape chain:3 --count 40 --L 10 --seed 4 --out %s/ok >/dev/null",
             FS_BIN, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(path, sizeof path, "%s/ok/packing.xyz", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    assert_int_equal(atoi(line), 120);
    assert_non_null(fgets(line, sizeof line, f));
    assert_non_null(strstr(line, "Lattice=\"10 0 0 0 1 0 0 0 "));
    assert_non_null(strstr(line, "Properties=species:S:1:pos:R:3:radius:R:1"));
    assert_non_null(strstr(line, "pbc=\"T F F\""));
    int n = 0;
    double zs = 0;
    while (fgets(line, sizeof line, f)) {
        char sp[8];
        double x, y, z, r;
        assert_int_equal(sscanf(line, "%7s %lf %lf %lf %lf", sp, &x, &y, &z, &r), 5);
        assert_true(x >= 0 && x < 10 && y == 0 && z >= 0.5 - 1e-12 && r == 0.5);
        zs += z;
        n++;
    }
    fclose(f);
    assert_int_equal(n, 120);
    snprintf(path, sizeof path, "%s/ok/summary.txt", dir);
    f = fopen(path, "r");
    assert_non_null(f);
    double h = 0, phi = 0;
    long long ev = -1;
    while (fgets(line, sizeof line, f)) {
        sscanf(line, "h = %lf", &h);
        sscanf(line, "phi = %lf", &phi);
        sscanf(line, "events = %lld", &ev);
    }
    fclose(f);
    assert_near(h, 2 * zs / n, 1e-8 * h);
    assert_near(phi, 120 * (M_PI / 4) / 10 / h, 1e-8);
    assert_true(ev >= 40);
    snprintf(cmd, sizeof cmd,
             "%s deposit --dim 2 --shape chain:3 --count 40 --L 10 --seed 4 --out %s/ok2 "
             ">/dev/null && cmp -s %s/ok/packing.xyz %s/ok2/packing.xyz",
             FS_BIN, dir, dir, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pocket),
        cmocka_unit_test(test_two_apart),
        cmocka_unit_test(test_chain_pivot),
        cmocka_unit_test(test_hanging_e3),
        cmocka_unit_test(test_periodic),
        cmocka_unit_test(test_balanced_tilt),
        cmocka_unit_test(test_shapes),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_cli_deposit2),
        cmocka_unit_test(test_rest_rule),
        cmocka_unit_test(test_random_properties),
        cmocka_unit_test(test_dense_deposit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
