/* test_sdd3.c: the 3D steepest-descent deposition engine (docs/model.md §7); the cases
 * both dimensions share are in test_sdd.c.  Analytic cases with positions
 * checked to 1e-9, then properties over many random clusters on random
 * sediments, then a dense deposit of single spheres. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "sdd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#define TOL 1e-9
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static fs_sdd *mk(double L)
{
    fs_sdd *s = NULL;
    fs_error e;
    assert_int_equal(fs_sdd_create(3, L, 64, &s, &e), FS_OK);
    return s;
}

static void fix(fs_sdd *s, double x, double y, double z)
{
    double p[3] = {x, y, z};
    fs_error e;
    assert_int_equal(fs_sdd_add_fixed(s, p, &e), FS_OK);
}

/* Drop a cluster; returns its final centres in out. */
static void drop(fs_sdd *s, const double *body, int m, double x, double y, double *out,
                 fs_sdd_stats *st)
{
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 0);
    fs_error e;
    fs_status rc = fs_sdd_drop(s, &p, body, m, x, y, &r, out, st, &e);
    if (rc)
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

static double dist(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* --------------------------------------------------------------- cases */

/* Into the pocket of three touching spheres on the ground: rests at the apex
 * of the regular tetrahedron, z = 1/2 + sqrt(2/3), on three supports. */
static void test_pocket(void **state)
{
    (void)state;
    double zb[2] = {0.5, 1e6 + 0.5}; /* also at the height of a tall needle */
    for (int i = 0; i < 2; i++) {
        fs_sdd *s = mk(10);
        double cx = 5, cy = 5, h = sqrt(3) / 6;
        fix(s, cx - 0.5, cy - h, zb[i]);
        fix(s, cx + 0.5, cy - h, zb[i]);
        fix(s, cx, cy + 2 * h, zb[i]);
        double b[3] = {0, 0, 0}, out[3];
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        drop(s, b, 1, cx + 0.05, cy + 0.02, out, &st);
        assert_near(out[0], cx, TOL);
        assert_near(out[1], cy, TOL);
        assert_near(out[2], zb[i] + sqrt(2.0 / 3.0), i ? 4e-10 : TOL);
        assert_int_equal(st.ground, 0);
        int cnt[4];
        fs_error e;
        assert_int_equal(fs_sdd_contacts(s, 1e-8, cnt, &e), FS_OK);
        assert_int_equal(cnt[3], 3);
        fs_sdd_destroy(s);
    }
}

/* Onto two touching fixed spheres, dropped exactly above the middle of their
 * groove but off the axis line: both contacts close at once, it rolls on two
 * supports (M2) away from the axis.  Pivots on the ground: it reaches the
 * ground touching both, at (x_mid, y + sqrt(3)/2, 1/2).  Pivots floating at
 * z = 5.5: when its centre reaches the height of the axis it falls (E4 level),
 * straight down to the same (x, y) on the ground. */
static void test_groove(void **state)
{
    (void)state;
    double zs[2] = {0.5, 5.5};
    for (int i = 0; i < 2; i++) {
        fs_sdd *s = mk(10);
        fix(s, 4.5, 5, zs[i]);
        fix(s, 5.5, 5, zs[i]);
        double b[3] = {0, 0, 0}, out[3];
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        drop(s, b, 1, 5.0, 5.1, out, &st);
        assert_pos(out, 5.0, 5 + sqrt(3) / 2, 0.5);
        assert_true(st.rolls2 >= 1);
        assert_int_equal(st.rolls1, 0);
        if (i == 1)
            assert_true(st.falls >= 2);
        fs_sdd_destroy(s);
    }
}

/* A horizontal dimer lands with one end on a fixed sphere on the ground and
 * pivots about its centre (M1 in the x-z plane) until its other end touches
 * the ground.  With psi0 = asin(0.1) the polar angle of the first contact,
 * the rotation angle is theta = (pi/2 - psi0)/2 (cos(psi0 + theta) = sin theta). */
static void test_dimer_pivot(void **state)
{
    (void)state;
    fs_sdd *s = mk(10);
    fix(s, 5, 5, 0.5);
    double b[6] = {-0.5, 0, 0, 0.5, 0, 0}, out[6];
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    drop(s, b, 2, 5.6, 5, out, &st);
    double psi0 = asin(0.1), th = 0.5 * (M_PI / 2 - psi0);
    double ax = 5 + sin(psi0 + th), az = 0.5 + cos(psi0 + th);
    double bx = ax + cos(th), bz = az - sin(th);
    assert_pos(out, ax, 5, az);
    assert_pos(out + 3, bx, 5, bz);
    assert_near(bz, 0.5, 1e-12);
    assert_near(dist(out, out + 3), 1, 1e-12);
    assert_int_equal(st.rolls1, 1);
    fs_sdd_destroy(s);
}

/* Rolling across the periodic boundary, in both directions. */
static void test_periodic(void **state)
{
    (void)state;
    fs_sdd *s = mk(10);
    fix(s, 9.7, 5, 3.5);
    double b[3] = {0, 0, 0}, out[3];
    drop(s, b, 1, 9.95, 5, out, NULL);
    assert_pos(out, 0.7, 5, 0.5);
    fs_sdd_destroy(s);

    s = mk(10);
    fix(s, 0.2, 5, 3.5);
    drop(s, b, 1, 9.9, 5, out, NULL); /* offset -0.3 through the boundary */
    assert_pos(out, 9.2, 5, 0.5);
    fs_sdd_destroy(s);

    /* and the pocket test straddling the corner of the cell */
    s = mk(10);
    double h = sqrt(3) / 6;
    fix(s, 9.5, 10 - h, 0.5);
    fix(s, 0.5, 10 - h, 0.5);
    fix(s, 0.0, 2 * h, 0.5);
    drop(s, b, 1, 0.03, 0.01, out, NULL);
    assert_near(out[0] < 5 ? out[0] : out[0] - 10, 0, TOL);
    assert_near(out[1] < 5 ? out[1] : out[1] - 10, 0, TOL);
    assert_near(out[2], 0.5 + sqrt(2.0 / 3.0), TOL);
    fs_sdd_destroy(s);
}

/* Exactly balanced: a sphere dropped exactly above a fixed sphere lands on its
 * top, where the roll direction is undefined (docs/model.md §7.6): a seeded tiny
 * tilt picks a direction, it rolls off and ends on the ground at horizontal
 * distance 1 from the fixed centre.  Dropped exactly above the middle of two
 * touching spheres, the M2 sense is undefined: the tilt picks a side, and it
 * ends on the ground touching both, at y = 5 +- sqrt(3)/2. */
static void test_balanced_tilt(void **state)
{
    (void)state;
    fs_sdd *s = mk(10);
    fix(s, 5, 5, 0.5);
    double b[3] = {0, 0, 0}, out[3];
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    drop(s, b, 1, 5, 5, out, &st);
    assert_near(out[2], 0.5, TOL);
    assert_near(hypot(out[0] - 5, out[1] - 5), 1, TOL);
    assert_int_equal(st.tilts, 1);
    fs_sdd_destroy(s);

    s = mk(10);
    fix(s, 4.5, 5, 0.5);
    fix(s, 5.5, 5, 0.5);
    fs_sdd_stats_init(&st);
    drop(s, b, 1, 5, 5, out, &st);
    assert_near(out[0], 5, TOL);
    assert_near(fabs(out[1] - 5), sqrt(3) / 2, TOL);
    assert_near(out[2], 0.5, TOL);
    assert_int_equal(st.tilts, 1);
    fs_sdd_destroy(s);
}

/* A tall needle of 2000 touching spheres: a sphere dropped off-centre onto its
 * top rolls off (E4 level at the top sphere's height) and then falls 2000
 * diameters at horizontal distance exactly 1 from the needle's axis, tangent to
 * every needle sphere: it must neither stop on them nor pass through them, and
 * ends on the ground at distance 1 from the foot, in the direction of the drop
 * offset (0.3, 0.4). */
static void test_needle(void **state)
{
    (void)state;
    fs_sdd *s = mk(10);
    for (int i = 0; i < 2000; i++)
        fix(s, 5, 5, 0.5 + i);
    double b[3] = {0, 0, 0}, out[3];
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    drop(s, b, 1, 5.3, 5.4, out, &st);
    double r = hypot(0.3, 0.4);
    assert_near(out[0], 5 + 0.3 / r, TOL);
    assert_near(out[1], 5 + 0.4 / r, TOL);
    assert_near(out[2], 0.5, TOL);
    fs_sdd_destroy(s);
}

/* The no-progress remedy (docs/model.md §7.6): with max_events = 1 a sphere that
 * has not descended by a diameter after one more event is re-dropped (counted),
 * never left where it could still descend; once its 10 re-drops are used up it
 * is frozen (counted).  Either way nothing overlaps, and a sphere that was not
 * frozen is at rest.  fs_sdd_clear returns to the empty floor. */
static void test_freeze_and_clear(void **state)
{
    (void)state;
    fs_sdd *s = mk(10);
    double cx = 5, cy = 5, h = sqrt(3) / 6;
    fix(s, cx - 0.5, cy - h, 0.5);
    fix(s, cx + 0.5, cy - h, 0.5);
    fix(s, cx, cy + 2 * h, 0.5);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    p.max_events = 1;
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 0);
    double b[3] = {0, 0, 0}, out[3];
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    fs_error e;
    assert_int_equal(fs_sdd_drop(s, &p, b, 1, cx + 0.05, cy + 0.02, &r, out, &st, &e), FS_OK);
    /* released 1.5 above the top: the first fall is < 1, so it is re-dropped */
    assert_true(st.redrops >= 1 && st.redrops <= 10);
    assert_true(st.freezes == 0 || st.redrops == 10);
    double dmin;
    assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
    assert_true(dmin >= 1 - 1e-9);
    int stable = 0;
    assert_int_equal(fs_sdd_check_rest(s, &p, out, 1, 3, &stable, &e), FS_OK);
    assert_true(stable || st.freezes == 1);
    fs_sdd_clear(s);
    assert_int_equal(fs_sdd_count(s), 0);
    drop(s, b, 1, 12.5, -0.25, out, NULL); /* wrapped into the cell */
    assert_pos(out, 2.5, 9.75, 0.5);
    double q[3];
    fs_sdd_position(s, 0, q);
    assert_memory_equal(q, out, sizeof q);
    fs_sdd_destroy(s);
}

/* The command: bad input exits 2 and writes nothing; a good run writes
 * packing.xyz (extended XYZ, N + 2 lines) and summary.txt.  Needs the built
 * fragsed (FS_BIN, defined by tests/CMakeLists.txt). */
static void test_cli_deposit(void **state)
{
    (void)state;
#ifndef FS_BIN
    skip();
#else
    char dir[] = "/tmp/test_sdd3_cli_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char cmd[8192], path[4200];
    const char *bad[] = {"--count 0", "--L 1",        "--shape hexapod:0", "--shape shell:3 --L 4",
                         "--dphi 0",  "--threads -1", "--seed x",          "--bogus 3"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        snprintf(cmd, sizeof cmd, "%s deposit %s --out %s/bad >/dev/null 2>&1", FS_BIN, bad[i],
                 dir);
        int rc = system(cmd);
        assert_true(WIFEXITED(rc));
        assert_int_equal(WEXITSTATUS(rc), 2);
        snprintf(path, sizeof path, "%s/bad", dir);
        FILE *f = fopen(path, "r");
        assert_null(f);
    }
    snprintf(cmd, sizeof cmd,
             "%s deposit --shape hexapod:3 --count 50 --L 10 --seed 4 --out %s/ok >/dev/null",
             FS_BIN, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(path, sizeof path, "%s/ok/packing.xyz", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    assert_int_equal(atoi(line), 650);
    assert_non_null(fgets(line, sizeof line, f));
    assert_non_null(strstr(line, "Properties=species:S:1:pos:R:3:radius:R:1"));
    assert_non_null(strstr(line, "pbc=\"T T F\""));
    int n = 0;
    double zs = 0;
    while (fgets(line, sizeof line, f)) {
        char sp[8];
        double x, y, z, r;
        assert_int_equal(sscanf(line, "%7s %lf %lf %lf %lf", sp, &x, &y, &z, &r), 5);
        assert_true(x >= 0 && x < 10 && y >= 0 && y < 10 && z >= 0.5 - 1e-12);
        zs += z;
        n++;
    }
    fclose(f);
    assert_int_equal(n, 650);
    snprintf(path, sizeof path, "%s/ok/summary.txt", dir);
    f = fopen(path, "r");
    assert_non_null(f);
    double h = 0, phi = 0;
    while (fgets(line, sizeof line, f)) {
        sscanf(line, "h = %lf", &h);
        sscanf(line, "phi = %lf", &phi);
    }
    fclose(f);
    assert_near(h, 2 * zs / n, 1e-8 * h);
    assert_near(phi, 650 * (M_PI / 6) / 100 / h, 1e-8);
    /* the same run again gives the same bytes */
    snprintf(cmd, sizeof cmd,
             "%s deposit --shape hexapod:3 --count 50 --L 10 --seed 4 --threads 2 --out %s/ok2 "
             ">/dev/null && cmp -s %s/ok/packing.xyz %s/ok2/packing.xyz",
             FS_BIN, dir, dir, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
#endif
}

/* The crawl remedy (a chatter of tiny segments between supports that barely
 * descends, seen for rods and dimers wedged between four spheres): with a tight
 * window every slow settling is re-dropped (counted), a dimer is frozen only
 * after 10 re-drops (counted as a crawl freeze), every dimer not frozen is at
 * rest (docs/model.md §7.4), and nothing overlaps. */
static void test_crawl_remedy(void **state)
{
    (void)state;
    fs_sdd *s = mk(8);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    p.crawl_window = 4;
    p.crawl_descent = 1;
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    fs_error e;
    double b[6] = {-0.5, 0, 0, 0.5, 0, 0}, rot[6], out[6];
    for (int i = 0; i < 300; i++) {
        fs_rng r = fs_rng_key(9, 0, FS_RNG_PLACE, (uint64_t)i);
        double R[9];
        fs_sdd_haar_rotation(&r, R);
        fs_sdd_rotate(R, b, 2, rot);
        double x = 8 * fs_rng_uniform(&r), y = 8 * fs_rng_uniform(&r);
        fs_rng t = fs_rng_key(9, 0, FS_RNG_SETTLE, (uint64_t)i);
        int64_t fz = st.freezes, rd = st.redrops;
        size_t before = fs_sdd_count(s);
        assert_int_equal(fs_sdd_drop(s, &p, rot, 2, x, y, &t, out, &st, &e), FS_OK);
        assert_true(st.redrops - rd <= 10);
        assert_true(st.freezes == fz || st.redrops - rd == 10);
        int stable = 0;
        assert_int_equal(fs_sdd_check_rest(s, &p, out, 2, before, &stable, &e), FS_OK);
        assert_true(stable || st.freezes > fz);
    }
    assert_true(st.redrops > 0);
    assert_true(st.freezes >= st.crawls);
    double dmin;
    assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
    assert_true(dmin >= 1 - 1e-9);
    fs_sdd_destroy(s);
}

/* ---------------------------------------------------- property helpers */

static double min_image(double v, double L)
{
    while (v > 0.5 * L)
        v -= L;
    while (v < -0.5 * L)
        v += L;
    return v;
}

/* Internal distances of the landed cluster against the body frame.  The landed
 * centres are unwrapped by walking the cluster's own contacts (all test clusters
 * are connected), so clusters wider than L/2 come out whole. */
static int unwrap(const double *out, int m, double L, double *u)
{
    int *done = calloc((size_t)m, sizeof(int)), *queue = malloc(sizeof(int) * (size_t)m);
    assert_true(done && queue);
    memcpy(u, out, 3 * sizeof(double));
    int head = 0, tail = 0;
    done[0] = 1;
    queue[tail++] = 0;
    while (head < tail) {
        int i = queue[head++];
        for (int k = 0; k < m; k++) {
            if (done[k])
                continue;
            double v[3] = {min_image(out[3 * k] - out[3 * i], L),
                           min_image(out[3 * k + 1] - out[3 * i + 1], L),
                           out[3 * k + 2] - out[3 * i + 2]};
            if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > 1.0001)
                continue;
            for (int a = 0; a < 3; a++)
                u[3 * k + a] = u[3 * i + a] + v[a];
            done[k] = 1;
            queue[tail++] = k;
        }
    }
    free(done);
    free(queue);
    return tail == m;
}

static double internal_error(const double *body, const double *out, int m, double L)
{
    double *u = malloc(sizeof(double) * 3 * (size_t)m);
    assert_non_null(u);
    double worst = unwrap(out, m, L, u) ? 0 : INFINITY;
    for (int a = 0; a < m; a++)
        for (int b = a + 1; b < m; b++) {
            double d0 = dist(body + 3 * a, body + 3 * b), d1 = dist(u + 3 * a, u + 3 * b);
            if (fabs(d1 - d0) > worst)
                worst = fabs(d1 - d0);
        }
    free(u);
    return worst;
}

/* A random connected cluster of m touching spheres (random attachment). */
static void random_cluster(fs_rng *r, int m, double *xyz)
{
    xyz[0] = xyz[1] = xyz[2] = 0;
    int n = 1;
    while (n < m) {
        int a = (int)fs_rng_below(r, (uint64_t)n);
        double z = 2 * fs_rng_uniform(r) - 1, ph = 2 * M_PI * fs_rng_uniform(r);
        double rr = sqrt(1 - z * z);
        double p[3] = {xyz[3 * a] + rr * cos(ph), xyz[3 * a + 1] + rr * sin(ph),
                       xyz[3 * a + 2] + z};
        int ok = 1;
        for (int b = 0; b < n; b++)
            if (dist(p, xyz + 3 * b) < 1 - 1e-12)
                ok = 0;
        if (!ok)
            continue;
        memcpy(xyz + 3 * n, p, sizeof p);
        n++;
    }
    double c[3] = {0, 0, 0};
    for (int k = 0; k < m; k++)
        for (int i = 0; i < 3; i++)
            c[i] += xyz[3 * k + i] / m;
    for (int k = 0; k < m; k++)
        for (int i = 0; i < 3; i++)
            xyz[3 * k + i] -= c[i];
}

/* An independent, simpler statement of the stability rule of docs/model.md §7.4,
 * written from the text without the engine's code: contacts by brute force
 * (distance <= 1 + 1e-8 to the fixed spheres with index < before), candidates
 * M0, M1(q), M2(qa, qb) with their steepness, and admissibility by the plain
 * cosine test (a contact opens if cos > 1e-6).  It is weaker than the engine's
 * rule (which also lets a tangential contact open at second order), so a state
 * the engine calls stable must be stable here too. */
typedef struct nv_con {
    int k;
    double q[3];
    int grp;
} nv_con;

static void nv_cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* 1 when every contact outside groups ga, gb opens under the motion (type 0 fall). */
static int nv_admissible(const nv_con *c, int nc, const double *P, int type, const double u[3],
                         const double a[3], int ga, int gb)
{
    for (int i = 0; i < nc; i++) {
        if (c[i].grp == ga || c[i].grp == gb)
            continue;
        const double *p = P + 3 * c[i].k;
        double v[3], n[3] = {p[0] - c[i].q[0], p[1] - c[i].q[1], p[2] - c[i].q[2]};
        if (type == 0) {
            v[0] = v[1] = 0;
            v[2] = -1;
        } else {
            double w[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
            nv_cross(u, w, v);
        }
        double vv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (!(vv > 0) || !((v[0] * n[0] + v[1] * n[1] + v[2] * n[2]) / (vv * nn) > 1e-6))
            return 0;
    }
    return 1;
}

static int naive_stable(fs_sdd *s, const double *P, int m, size_t before, double L)
{
    double c[3] = {0, 0, 0};
    for (int k = 0; k < m; k++)
        for (int i = 0; i < 3; i++)
            c[i] += P[3 * k + i] / m;
    nv_con con[64] = {{0, {0, 0, 0}, 0}};
    double gq[64][3] = {{0, 0, 0}};
    int nc = 0, ng = 0;
    for (int k = 0; k < m; k++) {
        if (P[3 * k + 2] <= 0.5 + 1e-8)
            return 1; /* on the ground */
        for (size_t j = 0; j < before; j++) {
            double q[3];
            fs_sdd_position(s, j, q);
            double dx = min_image(q[0] - P[3 * k], L), dy = min_image(q[1] - P[3 * k + 1], L);
            double dz = q[2] - P[3 * k + 2];
            if (dx * dx + dy * dy + dz * dz > (1 + 1e-8) * (1 + 1e-8) || nc == 64)
                continue;
            double qi[3] = {P[3 * k] + dx, P[3 * k + 1] + dy, q[2]};
            int g;
            for (g = 0; g < ng; g++)
                if (fabs(gq[g][0] - qi[0]) + fabs(gq[g][1] - qi[1]) + fabs(gq[g][2] - qi[2]) < 1e-9)
                    break;
            if (g == ng) {
                memcpy(gq[ng], qi, sizeof qi);
                ng++;
            }
            con[nc].k = k;
            memcpy(con[nc].q, qi, sizeof qi);
            con[nc].grp = g;
            nc++;
        }
    }
    double zero[3] = {0, 0, 0};
    if (nv_admissible(con, nc, P, 0, zero, zero, -1, -1))
        return 0; /* free fall */
    for (int a = 0; a < ng; a++) {
        double w[3] = {c[0] - gq[a][0], c[1] - gq[a][1], c[2] - gq[a][2]};
        double rho = hypot(w[0], w[1]);
        if (!(rho > 1e-11 * sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])))
            continue; /* balanced above or hanging below: no descent */
        double u[3] = {-w[1] / rho, w[0] / rho, 0};
        if (nv_admissible(con, nc, P, 1, u, gq[a], a, -1))
            return 0;
        for (int b = a + 1; b < ng; b++) {
            double ax[3] = {gq[b][0] - gq[a][0], gq[b][1] - gq[a][1], gq[b][2] - gq[a][2]};
            double an = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
            for (int i = 0; i < 3; i++)
                ax[i] /= an;
            double vc[3];
            nv_cross(ax, w, vc);
            double vn = sqrt(vc[0] * vc[0] + vc[1] * vc[1] + vc[2] * vc[2]);
            if (!(vn > 1e-12))
                continue;
            if (vc[2] > 0) {
                for (int i = 0; i < 3; i++)
                    ax[i] = -ax[i];
                vc[2] = -vc[2];
            }
            if (!(vc[2] / vn < -1e-12))
                continue;
            if (nv_admissible(con, nc, P, 2, ax, gq[a], a, b))
                return 0;
        }
    }
    return 1;
}

/* The independent rule itself must tell rest from motion: a sphere at the apex
 * of a pocket rests; one touching a single sphere off-centre, or two spheres on
 * the outside of their groove, does not; the engine's rule agrees. */
static void test_rules_sanity(void **state)
{
    (void)state;
    fs_sdd *s = mk(10);
    double h = sqrt(3) / 6;
    fix(s, 4.5, 5 - h, 0.5);
    fix(s, 5.5, 5 - h, 0.5);
    fix(s, 5, 5 + 2 * h, 0.5);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_error e;
    int st = -1;
    double apex[3] = {5, 5, 0.5 + sqrt(2.0 / 3.0)};
    assert_true(naive_stable(s, apex, 1, 3, 10));
    assert_int_equal(fs_sdd_check_rest(s, &p, apex, 1, 3, &st, &e), FS_OK);
    assert_int_equal(st, 1);
    double one[3] = {4.5 + 0.3, 5 - h, 0.5 + sqrt(1 - 0.09)};
    assert_false(naive_stable(s, one, 1, 3, 10));
    assert_int_equal(fs_sdd_check_rest(s, &p, one, 1, 3, &st, &e), FS_OK);
    assert_int_equal(st, 0);
    /* in the groove of the first two, outside the triangle */
    double gr[3] = {5, 5 - h - sqrt(0.75 - 0.25), 0.5 + 0.5};
    assert_false(naive_stable(s, gr, 1, 3, 10));
    assert_int_equal(fs_sdd_check_rest(s, &p, gr, 1, 3, &st, &e), FS_OK);
    assert_int_equal(st, 0);
    fs_sdd_destroy(s);
}

typedef struct run_out {
    double *pos;
    size_t n;
    fs_sdd_stats st;
    int unstable, unstable_naive, overlap;
    double worst_internal;
} run_out;

/* A random sediment of single spheres, then nclu clusters of the given kind
 * (0 hexapod:3, 1 shell:3, 2 random 2..8), each checked as it lands. */
static void run_property(uint64_t seed, int kind, int nclu, double L, int nsed, run_out *ro)
{
    fs_sdd *s = mk(L);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_error e;
    fs_sdd_stats_init(&ro->st);
    double one[3] = {0, 0, 0}, o1[3];
    for (int i = 0; i < nsed; i++) {
        fs_rng r = fs_rng_key(seed, 0, FS_RNG_PLACE, (uint64_t)i);
        double x = L * fs_rng_uniform(&r), y = L * fs_rng_uniform(&r);
        fs_rng t = fs_rng_key(seed, 0, FS_RNG_SETTLE, (uint64_t)i);
        assert_int_equal(fs_sdd_drop(s, &p, one, 1, x, y, &t, o1, NULL, &e), FS_OK);
    }
    fs_sdd_cluster c = {0, NULL};
    double body[3 * 64], rot[3 * 64], out[3 * 64];
    ro->unstable = ro->unstable_naive = ro->overlap = 0;
    ro->worst_internal = 0;
    for (int i = 0; i < nclu; i++) {
        fs_rng r = fs_rng_key(seed, 1, FS_RNG_PLACE, (uint64_t)i);
        int m;
        if (kind == 2) {
            m = 2 + (int)fs_rng_below(&r, 7);
            random_cluster(&r, m, body);
        } else {
            assert_int_equal(fs_sdd_cluster_parse(kind == 0 ? "hexapod:3" : "shell:3", &c, &e),
                             FS_OK);
            m = c.m;
            memcpy(body, c.xyz, sizeof(double) * 3 * (size_t)m);
            fs_sdd_cluster_free(&c);
        }
        double R[9];
        fs_sdd_haar_rotation(&r, R);
        fs_sdd_rotate(R, body, m, rot);
        double x = L * fs_rng_uniform(&r), y = L * fs_rng_uniform(&r);
        fs_rng t = fs_rng_key(seed, 1, FS_RNG_SETTLE, (uint64_t)i);
        size_t before = fs_sdd_count(s);
        fs_sdd_stats st1;
        fs_sdd_stats_init(&st1);
        assert_int_equal(fs_sdd_drop(s, &p, rot, m, x, y, &t, out, &st1, &e), FS_OK);
        ro->st.events += st1.events;
        ro->st.frustrated_steps += st1.frustrated_steps;
        ro->st.tilts += st1.tilts;
        ro->st.stalls += st1.stalls;
        ro->st.redrops += st1.redrops;
        ro->st.freezes += st1.freezes;
        ro->st.drops += st1.drops;
        if (st1.max_rise > ro->st.max_rise)
            ro->st.max_rise = st1.max_rise;
        if (st1.min_dist < ro->st.min_dist)
            ro->st.min_dist = st1.min_dist;
        double wi = internal_error(rot, out, m, L);
        if (wi > ro->worst_internal)
            ro->worst_internal = wi;
        if (st1.redrops == 0 && st1.freezes == 0) {
            int stable = 0;
            assert_int_equal(fs_sdd_check_rest(s, &p, out, m, before, &stable, &e), FS_OK);
            if (!stable)
                ro->unstable++;
            /* the naive rule on the unwrapped cluster (the landed centres are
             * unwrapped by the body's own contacts) */
            double U[3 * 64];
            unwrap(out, m, L, U);
            if (!naive_stable(s, U, m, before, L))
                ro->unstable_naive++;
        }
    }
    double dmin;
    assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
    if (dmin < 1 - 1e-9)
        ro->overlap = 1;
    ro->n = fs_sdd_count(s);
    ro->pos = malloc(sizeof(double) * 3 * ro->n);
    assert_non_null(ro->pos);
    for (size_t i = 0; i < ro->n; i++)
        fs_sdd_position(s, i, ro->pos + 3 * i);
    fs_sdd_destroy(s);
}

static void check_property(int kind, int nclu, int nsed, uint64_t seed)
{
    run_out a, b;
    run_property(seed, kind, nclu, 8, nsed, &a);
    print_message("kind %d: %lld drops, %.1f events/cluster, frustrated %lld, tilts %lld, "
                  "stalls %lld, redrops %lld, freezes %lld, max rise %.3g, min dist %.15g, "
                  "internal %.3g\n",
                  kind, (long long)a.st.drops, (double)a.st.events / (double)a.st.drops,
                  (long long)a.st.frustrated_steps, (long long)a.st.tilts, (long long)a.st.stalls,
                  (long long)a.st.redrops, (long long)a.st.freezes, a.st.max_rise, a.st.min_dist,
                  a.worst_internal);
    assert_int_equal(a.overlap, 0);
    assert_true(a.st.min_dist >= 1 - 1e-9);
    assert_int_equal(a.unstable, 0);
    assert_int_equal(a.unstable_naive, 0);
    assert_true(a.worst_internal <= 1e-12);
    assert_true(a.st.max_rise <= 1e-10);
    assert_int_equal(a.st.freezes, 0);
    /* determinism: the same inputs give the same bytes */
    run_property(seed, kind, nclu, 8, nsed, &b);
    assert_int_equal(a.n, b.n);
    assert_memory_equal(a.pos, b.pos, sizeof(double) * 3 * a.n);
    free(a.pos);
    free(b.pos);
}

static void test_property_hexapod(void **state)
{
    (void)state;
    check_property(0, 150, 200, 11);
}

static void test_property_shell(void **state)
{
    (void)state;
    check_property(1, 150, 200, 12);
}

static void test_property_random(void **state)
{
    (void)state;
    check_property(2, 400, 200, 13);
}

/* A non-convex cluster (a U of 5 spheres, notch 1 wide and 1 deep) dropped
 * over a fixed sphere floating at z = 3.5 beside a pair on the ground: it hooks
 * the sphere and pivots on it; after a pivot change whose new support sphere is
 * below its pivot the fall becomes admissible only an infinitesimal step later,
 * so a frustrated step of dphi is taken and counted.  The end state is at rest
 * (docs/model.md §7.4) without overlap, with the internal distances kept.
 * (Configuration found by a scan over random rotations, then fixed here.) */
static void test_hook(void **state)
{
    (void)state;
    double u[15] = {-1, 0, 0, 0, 0, 1, 1, 0, 0, -1, 0, 1, 1, 0, 1};
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 5; k++)
        for (int i = 0; i < 3; i++)
            c[i] += u[3 * k + i] / 5;
    for (int k = 0; k < 5; k++)
        for (int i = 0; i < 3; i++)
            u[3 * k + i] -= c[i];
    const int trials[2] = {890, 534};
    for (int ti = 0; ti < 2; ti++) {
        fs_sdd *s = mk(10);
        fix(s, 5, 5, 3.5);
        fix(s, 5, 5, 0.5);
        fix(s, 6, 5, 0.5);
        fs_rng r = fs_rng_key(7, 2, FS_RNG_TEST, (uint64_t)trials[ti]);
        double R[9], rot[15], out[15];
        fs_sdd_haar_rotation(&r, R);
        fs_sdd_rotate(R, u, 5, rot);
        double x = 5 + 2 * (fs_rng_uniform(&r) - 0.5), y = 5 + 2 * (fs_rng_uniform(&r) - 0.5);
        fs_sdd_stats st;
        fs_sdd_stats_init(&st);
        drop(s, rot, 5, x, y, out, &st);
        print_message("hook %d: %lld frustrated steps, %lld events (%lld M0, %lld M1, %lld M2)\n",
                      trials[ti], (long long)st.frustrated_steps, (long long)st.events,
                      (long long)st.falls, (long long)st.rolls1, (long long)st.rolls2);
        assert_true(st.frustrated_steps >= 1);
        assert_int_equal(st.redrops + st.freezes + st.stalls, 0);
        assert_true(st.max_rise <= 1e-10);
        fs_sdd_params p;
        fs_sdd_params_default(&p);
        int stable = 0;
        fs_error e;
        assert_int_equal(fs_sdd_check_rest(s, &p, out, 5, 3, &stable, &e), FS_OK);
        assert_true(stable);
        double dmin;
        assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
        assert_true(dmin >= 1 - 1e-9);
        assert_true(internal_error(rot, out, 5, 10) <= 1e-12);
        double U[15];
        unwrap(out, 5, 10, U);
        assert_true(naive_stable(s, U, 5, 3, 10));
        fs_sdd_destroy(s);
    }
}

/* Dense: sequential deposition of single spheres (Visscher-Bolsterli).  The bulk
 * (centres between z = 4 and z = zmax - 5) has phi = 0.58 +- 0.02 and mean
 * coordination 6 +- 0.15 (each arrival rests on three spheres). */
static double min_image(double v, double L);
static void test_dense(void **state)
{
    (void)state;
    const double L = 10;
    const int N = 2000;
    fs_sdd *s = mk(L);
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    fs_error e;
    double one[3] = {0, 0, 0}, o[3];
    double zmax = 0;
    for (int i = 0; i < N; i++) {
        fs_rng r = fs_rng_key(5, 0, FS_RNG_PLACE, (uint64_t)i);
        double x = L * fs_rng_uniform(&r), y = L * fs_rng_uniform(&r);
        fs_rng t = fs_rng_key(5, 0, FS_RNG_SETTLE, (uint64_t)i);
        assert_int_equal(fs_sdd_drop(s, &p, one, 1, x, y, &t, o, &st, &e), FS_OK);
        if (o[2] > zmax)
            zmax = o[2];
    }
    int *cnt = malloc(sizeof(int) * (size_t)N);
    assert_non_null(cnt);
    assert_int_equal(fs_sdd_contacts(s, p.eps_c, cnt, &e), FS_OK);
    double zlo = 4, zhi = zmax - 5;
    int nb = 0;
    long cb = 0;
    for (int i = 0; i < N; i++) {
        double q[3];
        fs_sdd_position(s, i, q);
        if (q[2] >= zlo && q[2] < zhi) {
            nb++;
            cb += cnt[i];
        }
    }
    double phi = nb * (M_PI / 6) / (L * L * (zhi - zlo));
    double coord = (double)cb / nb;
    double dmin;
    assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
    print_message("dense: bulk [%g, %g): %d spheres, phi %.4f, coordination %.3f, "
                  "%.2f events/sphere, min distance %.15g, frustrated %lld, tilts %lld, "
                  "stalls %lld\n",
                  zlo, zhi, nb, phi, coord, (double)st.events / N, dmin,
                  (long long)st.frustrated_steps, (long long)st.tilts, (long long)st.stalls);
    assert_true(dmin >= 1 - 1e-9);
    /* independent of the engine's own rule: every sphere off the ground rests on
     * earlier spheres (distance 1 within 1e-8) whose horizontal centres form a
     * triangle containing its own horizontal centre (Visscher-Bolsterli) */
    double *P = malloc(sizeof(double) * 3 * (size_t)N);
    assert_non_null(P);
    for (int i = 0; i < N; i++)
        fs_sdd_position(s, (size_t)i, P + 3 * i);
    int unsupported = 0;
    for (int i = 0; i < N; i++) {
        if (P[3 * i + 2] <= 0.5 + 1e-8)
            continue;
        double sx[16], sy[16];
        int ns = 0;
        for (int j = 0; j < i && ns < 16; j++) {
            double dx = min_image(P[3 * j] - P[3 * i], L),
                   dy = min_image(P[3 * j + 1] - P[3 * i + 1], L);
            double dz = P[3 * j + 2] - P[3 * i + 2];
            if (fabs(sqrt(dx * dx + dy * dy + dz * dz) - 1) <= 1e-8) {
                sx[ns] = dx;
                sy[ns] = dy;
                ns++;
            }
        }
        int inside = 0;
        for (int a = 0; a < ns && !inside; a++)
            for (int b = a + 1; b < ns && !inside; b++)
                for (int c = b + 1; c < ns && !inside; c++) {
                    /* is the origin inside triangle (a, b, c)? same-sign cross products */
                    double c1 = sx[a] * sy[b] - sy[a] * sx[b];
                    double c2 = sx[b] * sy[c] - sy[b] * sx[c];
                    double c3 = sx[c] * sy[a] - sy[c] * sx[a];
                    if ((c1 >= -1e-12 && c2 >= -1e-12 && c3 >= -1e-12) ||
                        (c1 <= 1e-12 && c2 <= 1e-12 && c3 <= 1e-12))
                        inside = 1;
                }
        if (!inside)
            unsupported++;
    }
    free(P);
    assert_int_equal(unsupported, 0);
    assert_true(fabs(phi - 0.58) <= 0.02);
    assert_true(fabs(coord - 6) <= 0.15);
    assert_int_equal(st.redrops + st.freezes, 0);
    free(cnt);
    fs_sdd_destroy(s);
}

static void test_shapes(void **state)
{
    (void)state;
    fs_sdd_cluster c;
    fs_error e;
    assert_int_equal(fs_sdd_cluster_parse("hexapod:3", &c, &e), FS_OK);
    assert_int_equal(c.m, 13);
    assert_near(fs_sdd_cluster_radius(&c), 2, 1e-15);
    fs_sdd_cluster_free(&c);
    assert_int_equal(fs_sdd_cluster_parse("shell:3", &c, &e), FS_OK);
    assert_int_equal(c.m, 26);
    assert_near(fs_sdd_cluster_radius(&c), sqrt(3), 1e-15);
    fs_sdd_cluster_free(&c);
    assert_int_equal(fs_sdd_cluster_parse("sphere", &c, &e), FS_OK);
    assert_int_equal(c.m, 1);
    fs_sdd_cluster_free(&c);
    assert_int_equal(fs_sdd_cluster_parse("hexapod:0", &c, &e), FS_EINVAL);
    assert_int_equal(fs_sdd_cluster_parse("shell:x", &c, &e), FS_EINVAL);
    assert_int_equal(fs_sdd_cluster_parse("/nonexistent/file.xyz", &c, &e), FS_EINVAL);
    /* a file cluster */
    char path[] = "/tmp/test_sdd3_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fprintf(f, "3\ncomment\nS 0 0 0\nS 1 0 0\nS 2 0 0\n");
    fclose(f);
    assert_int_equal(fs_sdd_cluster_parse(path, &c, &e), FS_OK);
    assert_int_equal(c.m, 3);
    assert_near(c.xyz[0], -1, 1e-15);
    fs_sdd_cluster_free(&c);
    f = fopen(path, "w");
    fprintf(f, "2\ncomment\nS 0 0 0\nS 0.5 0 0\n");
    fclose(f);
    assert_int_equal(fs_sdd_cluster_parse(path, &c, &e), FS_EINVAL);
    remove(path);
    /* Haar rotations are proper rotations */
    fs_rng r = fs_rng_key(3, 0, FS_RNG_TEST, 0);
    for (int i = 0; i < 100; i++) {
        double R[9];
        fs_sdd_haar_rotation(&r, R);
        double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
        assert_near(det, 1, 1e-14);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double d = R[3 * a] * R[3 * b] + R[3 * a + 1] * R[3 * b + 1] +
                           R[3 * a + 2] * R[3 * b + 2];
                assert_near(d, a == b, 1e-14);
            }
    }
    /* mean of R e_z over many draws is ~0 (uniform directions) */
    double mz[3] = {0, 0, 0};
    for (int i = 0; i < 20000; i++) {
        double R[9];
        fs_sdd_haar_rotation(&r, R);
        mz[0] += R[2];
        mz[1] += R[5];
        mz[2] += R[8];
    }
    for (int a = 0; a < 3; a++)
        assert_true(fabs(mz[a] / 20000) < 0.02);
}

static void test_bad_input(void **state)
{
    (void)state;
    fs_sdd *s = NULL;
    fs_error e;
    assert_int_equal(fs_sdd_create(3, 1.5, 10, &s, &e), FS_EINVAL);
    assert_null(s);
    s = mk(10);
    double p[3] = {1, 1, 0.2};
    assert_int_equal(fs_sdd_add_fixed(s, p, &e), FS_EINVAL);
    fs_sdd_params par;
    fs_sdd_params_default(&par);
    assert_int_equal(fs_sdd_params_check(&par, &e), FS_OK);
    par.dphi = 0;
    assert_int_equal(fs_sdd_params_check(&par, &e), FS_EINVAL);
    fs_sdd_params_default(&par);
    par.crawl_window = -1;
    assert_int_equal(fs_sdd_params_check(&par, &e), FS_EINVAL);
    /* a drop with bad parameters fails cleanly and adds nothing */
    double b[3] = {0, 0, 0}, out[3];
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 0);
    assert_int_equal(fs_sdd_drop(s, &par, b, 1, 1, 1, &r, out, NULL, &e), FS_EINVAL);
    fs_sdd_params_default(&par);
    assert_int_equal(fs_sdd_drop(s, &par, b, 0, 1, 1, &r, out, NULL, &e), FS_EINVAL);
    assert_int_equal(fs_sdd_count(s), 0);
    fs_sdd_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pocket),
        cmocka_unit_test(test_groove),
        cmocka_unit_test(test_dimer_pivot),
        cmocka_unit_test(test_periodic),
        cmocka_unit_test(test_balanced_tilt),
        cmocka_unit_test(test_needle),
        cmocka_unit_test(test_freeze_and_clear),
        cmocka_unit_test(test_crawl_remedy),
        cmocka_unit_test(test_cli_deposit),
        cmocka_unit_test(test_rules_sanity),
        cmocka_unit_test(test_hook),
        cmocka_unit_test(test_shapes),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_property_hexapod),
        cmocka_unit_test(test_property_shell),
        cmocka_unit_test(test_property_random),
        cmocka_unit_test(test_dense),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
