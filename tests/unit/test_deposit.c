/* test_deposit.c: sequential deposition (deposit.c), every case run for both
 * dimensions: determinism, mass, no overlap, rigid copies, the solid fraction
 * of single spheres and disks, and the parameters it refuses. */
#include "testutil.h"

#include "deposit.h"

#include <math.h>

/* The cluster of spec in dimension dim. */
static void cluster(int dim, const char *spec, fs_sdd_cluster *c)
{
    fs_error e;
    fs_status st = dim == 3 ? fs_sdd_cluster_parse(spec, c, &e)
                            : fs_sdd2_cluster_parse(spec, c, &e);
    if (st)
        fail_msg("%s: %s", spec, e.msg);
}

static void run(const fs_deposit_params *p, fs_deposit_result *r)
{
    fs_error e;
    if (fs_deposit_run(p, r, &e))
        fail_msg("%dD deposit of %s: %s", p->dim, p->shape, e.msg);
}

/* Smallest periodic centre distance over all pairs (brute force). */
static double min_distance(const double *pos, size_t n, double L)
{
    double best = INFINITY;
    for (size_t a = 0; a < n; a++)
        for (size_t b = a + 1; b < n; b++) {
            double d[3];
            for (int k = 0; k < 3; k++)
                d[k] = pos[3 * a + k] - pos[3 * b + k];
            for (int k = 0; k < 2; k++)
                d[k] -= L * round(d[k] / L);
            double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (r < best)
                best = r;
        }
    return best;
}

/* Clusters of several particles: count * m particles, none overlapping, every
 * copy rigid (its internal distances those of the body), y = 0 in 2D, and the
 * same seed gives the same bytes while another seed does not. */
static void test_clusters(void **state)
{
    (void)state;
    const char *spec[2] = {"chain:3", "hexapod:2"};
    for (int dim = 2; dim <= 3; dim++) {
        fs_sdd_cluster c;
        cluster(dim, spec[dim - 2], &c);
        fs_deposit_params p = {.dim = dim,
                               .cluster = &c,
                               .shape = spec[dim - 2],
                               .count = 150,
                               .L = 8,
                               .seed = 3,
                               .dphi = 0.01};
        fs_deposit_result r, r2, r3;
        run(&p, &r);
        run(&p, &r2);
        p.seed = 4;
        run(&p, &r3);
        size_t m = (size_t)c.m, n = 150 * m;
        assert_int_equal(r.n, n);
        assert_int_equal(r.stats.drops, 150);
        assert_memory_equal(r.pos, r2.pos, sizeof(double) * 3 * n);
        assert_true(memcmp(r.pos, r3.pos, sizeof(double) * 3 * n) != 0);
        double dmin = min_distance(r.pos, n, p.L);
        assert_true(dmin >= 1 - 1e-9);
        assert_true(fabs(dmin - r.min_distance) < 1e-12);
        for (size_t i = 0; i < n; i++) {
            assert_true(r.pos[3 * i + 2] >= 0.5 - 1e-12);
            if (dim == 2)
                assert_true(r.pos[3 * i + 1] == 0);
        }
        for (size_t k = 0; k < 150; k++) /* rigid: the distances of the body, unwrapped */
            for (size_t a = 1; a < m; a++) {
                const double *q = r.pos + 3 * (k * m), *s = r.pos + 3 * (k * m + a);
                double d2 = 0, b2 = 0;
                for (int ax = 0; ax < 3; ax++) {
                    double d = s[ax] - q[ax];
                    if (ax < 2)
                        d -= p.L * round(d / p.L);
                    double b = c.xyz[3 * a + ax] - c.xyz[ax];
                    d2 += d * d;
                    b2 += b * b;
                }
                assert_true(fabs(sqrt(d2) - sqrt(b2)) < 1e-9);
            }
        fs_deposit_result_free(&r);
        fs_deposit_result_free(&r2);
        fs_deposit_result_free(&r3);
        fs_sdd_cluster_free(&c);
    }
}

/* 3000 single spheres at L = 20 and 3000 disks at L = 60: phi = h0 / h of
 * the whole packing, its floor and rough top included.  Measured over seeds
 * 1-10: spheres 0.554-0.559, disks 0.811-0.829; the windows are 0.56 +- 0.02
 * and 0.82 +- 0.02. */
static void test_solid_fraction(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        fs_sdd_cluster c;
        cluster(dim, dim == 3 ? "sphere" : "disk", &c);
        double L = dim == 3 ? 20 : 60;
        fs_deposit_params p = {.dim = dim,
                               .cluster = &c,
                               .shape = NULL,
                               .count = 3000,
                               .L = L,
                               .seed = 1,
                               .dphi = 0.01};
        fs_deposit_result r;
        run(&p, &r);
        assert_int_equal(r.n, 3000);
        const double pi = 3.14159265358979323846;
        double v = dim == 3 ? pi / 6 : pi / 4;
        double h0 = 3000 * v / (dim == 3 ? L * L : L);
        assert_true(fabs(r.h0 - h0) < 1e-12 * h0);
        assert_true(fabs(r.phi - r.h0 / r.h) < 1e-15);
        double want = dim == 3 ? 0.56 : 0.82;
        if (!(fabs(r.phi - want) <= 0.02))
            fail_msg("%dD phi = %.6f, expected %.2f +- 0.02", dim, r.phi, want);
        assert_true(r.min_distance >= 1 - 1e-9);
        /* each particle rests on D others (or the floor) and is counted by those
         * resting on it: close to 2 D (measured 5.58 and 4.05) */
        assert_true(fabs(r.coordination - 2 * dim) < 0.6);
        fs_deposit_result_free(&r);
        fs_sdd_cluster_free(&c);
    }
}

static void expect_einval(const fs_deposit_params *p, const char *needle)
{
    fs_error e;
    fs_deposit_result r;
    assert_int_equal(fs_deposit_check(p, &e), FS_EINVAL);
    if (!strstr(e.msg, needle))
        fail_msg("message \"%s\" lacks \"%s\"", e.msg, needle);
    assert_int_equal(fs_deposit_run(p, &r, &e), FS_EINVAL);
    assert_null(r.pos);
}

/* What it refuses: another dimension, a period at which a copy meets its own
 * image, more than 2^31 - 1 particles. */
static void test_refused(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        fs_sdd_cluster c;
        cluster(dim, dim == 3 ? "hexapod:3" : "chain:5", &c);
        fs_deposit_params p = {.dim = dim,
                               .cluster = &c,
                               .shape = "X",
                               .count = 10,
                               .L = 4.5,
                               .seed = 1,
                               .dphi = 0.01};
        expect_einval(&p, "--L 4.5: a cluster of radius 2 (--shape X) needs L >= 5");
        p.L = 5;
        fs_error e;
        assert_int_equal(fs_deposit_check(&p, &e), FS_OK);
        p.count = 2147483647 / c.m + 1;
        expect_einval(&p, dim == 3 ? "13 spheres exceeds" : "5 disks exceeds");
        p.count = 10;
        p.dim = 4;
        expect_einval(&p, "dimension 4");
        fs_sdd_cluster_free(&c);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clusters),
        cmocka_unit_test(test_solid_fraction),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
