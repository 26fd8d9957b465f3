/* test_cluster.c: the cluster shapes of `fragsed deposit` (cluster.c), above
 * all the validation of a cluster file: no two spheres (disks) closer than a
 * diameter, at every size (issue 12, item 7: above 20000 spheres the check
 * used to be skipped), in 3D and in 2D. */
#include "testutil.h"

#include "sdd.h"

#include <math.h>

static char dir[256];

static int setup(void **state)
{
    (void)state;
    fs_test_tmpdir(dir, sizeof dir, "cluster");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    fs_test_rmrf(dir);
    return 0;
}

/* Write xyz[3n] as a cluster file DIR/name; its path into path. */
static void write_cluster(const char *name, const double *xyz, long n, char *path, size_t len)
{
    snprintf(path, len, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "%ld\na cluster\n", n);
    for (long k = 0; k < n; k++)
        fprintf(f, "S %.17g %.17g %.17g\n", xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
    assert_int_equal(fclose(f), 0);
}

/* n centres on a grid of spacing a (3D: 30 x 40 x ..., 2D: rows of 200 in
 * x-z), shifted by off so that the cells of side 1 cut it at odd places. */
static double *grid(int dim, long n, double a, double off)
{
    double *p = calloc(3 * (size_t)n, sizeof(double));
    assert_non_null(p);
    for (long k = 0; k < n; k++) {
        if (dim == 3) {
            p[3 * k] = off + a * (double)(k % 30);
            p[3 * k + 1] = off + a * (double)(k / 30 % 40);
            p[3 * k + 2] = off + a * (double)(k / 1200);
        } else {
            p[3 * k] = off + a * (double)(k % 200);
            p[3 * k + 2] = off + a * (double)(k / 200);
        }
    }
    return p;
}

static fs_status parse(int dim, const char *path, fs_sdd_cluster *c, fs_error *e)
{
    return dim == 3 ? fs_sdd_cluster_parse(path, c, e) : fs_sdd2_cluster_parse(path, c, e);
}

static void expect_rejected(int dim, const char *path, const char *what)
{
    fs_sdd_cluster c;
    fs_error e;
    fs_status st = parse(dim, path, &c, &e);
    if (st != FS_EINVAL)
        fail_msg("%dD %s: accepted (status %d)", dim, what, (int)st);
    if (!strstr(e.msg, "overlaps"))
        fail_msg("%dD %s: rejected for another reason: %s", dim, what, e.msg);
    assert_null(c.xyz);
    assert_int_equal(c.m, 0);
}

/* 20001 spheres (disks) at one point: the check used to stop at 20000. */
static void test_coincident_rejected(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        long n = 20001;
        double *p = calloc(3 * (size_t)n, sizeof(double));
        assert_non_null(p);
        char path[512];
        write_cluster(dim == 3 ? "same3.xyz" : "same2.xyz", p, n, path, sizeof path);
        expect_rejected(dim, path, "20001 coincident");
        free(p);
    }
}

/* A valid file of 30000 touching spheres (disks) of a unit grid is accepted;
 * the same with its last one moved to 0.999 from the first, across a cell
 * boundary and at negative coordinates, is rejected. */
static void test_large_files(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        long n = 30000;
        double *p = grid(dim, n, 1.0, 0.7);
        char path[512];
        write_cluster("touching.xyz", p, n, path, sizeof path);
        fs_sdd_cluster c;
        fs_error e;
        if (parse(dim, path, &c, &e))
            fail_msg("%dD valid 30000: %s", dim, e.msg);
        assert_int_equal(c.m, n);
        fs_sdd_cluster_free(&c);
        free(p);

        p = grid(dim, n, 1.5, 0.7);
        p[3 * (n - 1)] = 0.7 - 0.999;
        p[3 * (n - 1) + 1] = dim == 3 ? 0.7 : 0;
        p[3 * (n - 1) + 2] = 0.7;
        write_cluster("near.xyz", p, n, path, sizeof path);
        expect_rejected(dim, path, "0.999 apart in 30000");
        free(p);
    }
}

/* The neighbours are found at the far ends of the allowed range (|x| <= 1e6)
 * and only there: far-apart spheres are not compared by accident. */
static void test_far_coordinates(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        double y = dim == 3 ? -1e6 : 0;
        double p[9] = {1e6, y, -1e6, -1e6, y, 1e6, 1e6 - 0.5, y, -1e6 + 0.25};
        char path[512];
        write_cluster("far.xyz", p, 2, path, sizeof path);
        fs_sdd_cluster c;
        fs_error e;
        if (parse(dim, path, &c, &e))
            fail_msg("%dD two far apart: %s", dim, e.msg);
        assert_int_equal(c.m, 2);
        fs_sdd_cluster_free(&c);
        write_cluster("far3.xyz", p, 3, path, sizeof path);
        expect_rejected(dim, path, "0.56 apart at 1e6");
    }
}

/* The message names the first sphere that overlaps one before it, by its line. */
static void test_message(void **state)
{
    (void)state;
    double p[12] = {0, 0, 0, 5, 0, 0, 10, 0, 0, 5.5, 0, 0.5};
    char path[512];
    write_cluster("four.xyz", p, 4, path, sizeof path);
    fs_sdd_cluster c;
    fs_error e;
    assert_int_equal(fs_sdd_cluster_parse(path, &c, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "four.xyz:6: sphere 4 overlaps sphere 2"));
    assert_non_null(strstr(e.msg, "0.707106781187"));
    assert_int_equal(fs_sdd2_cluster_parse(path, &c, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "four.xyz:6: disk 4 overlaps disk 2"));
}

/* The named shapes: sizes, centre of mass at the origin, touching neighbours. */
static void test_named_shapes(void **state)
{
    (void)state;
    const struct {
        int dim;
        const char *spec;
        int m;
        double radius;
    } cases[] = {
        {3, "sphere", 1, 0}, {3, "hexapod:3", 13, 2}, {3, "shell:3", 26, sqrt(3)},
        {2, "disk", 1, 0},   {2, "chain:5", 5, 2},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fs_sdd_cluster c;
        fs_error e;
        assert_int_equal(parse(cases[i].dim, cases[i].spec, &c, &e), FS_OK);
        assert_int_equal(c.m, cases[i].m);
        double com[3] = {0, 0, 0};
        for (int k = 0; k < c.m; k++)
            for (int a = 0; a < 3; a++)
                com[a] += c.xyz[3 * k + a];
        for (int a = 0; a < 3; a++)
            assert_true(fabs(com[a]) < 1e-12);
        assert_true(fabs(fs_sdd_cluster_radius(&c) - cases[i].radius) < 1e-12);
        fs_sdd_cluster_free(&c);
    }
}

/* A shape name with a typing slip: the message suggests the shape (with the
 * n given), and a word far from every name gets no suggestion. */
static void test_misspelt_shapes(void **state)
{
    (void)state;
    const struct {
        int dim;
        const char *spec, *want;
    } cases[] = {
        {3, "hexapd:3", "(did you mean 'hexapod:3'?)"},
        {3, "shel:2", "(did you mean 'shell:2'?)"},
        {3, "sphre", "(did you mean 'sphere'?)"},
        {3, "Sphere:1", "(did you mean 'sphere'?)"},
        {2, "chian:4", "(did you mean 'chain:4'?)"},
        {2, "dsk", "(did you mean 'disk'?)"},
        {3, "zzz:1", NULL},
        {2, "sphere", NULL}, /* a 3D name is no 2D shape */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fs_sdd_cluster c;
        fs_error e;
        assert_int_equal(parse(cases[i].dim, cases[i].spec, &c, &e), FS_EINVAL);
        if (cases[i].want && !strstr(e.msg, cases[i].want))
            fail_msg("%s: '%s' lacks '%s'", cases[i].spec, e.msg, cases[i].want);
        if (!cases[i].want && strstr(e.msg, "did you mean"))
            fail_msg("%s: unexpected suggestion in '%s'", cases[i].spec, e.msg);
        assert_null(c.xyz);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coincident_rejected), cmocka_unit_test(test_large_files),
        cmocka_unit_test(test_far_coordinates),     cmocka_unit_test(test_message),
        cmocka_unit_test(test_named_shapes),        cmocka_unit_test(test_misspelt_shapes),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
