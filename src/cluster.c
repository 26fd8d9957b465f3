/* cluster.c: the rigid clusters that fragsed deposit drops (sphere, hexapod:n,
 * shell:n, a cluster from an extended XYZ file; in 2D disk, chain:n), and
 * their random rotations (Haar in 3D, a uniform angle in 2D).
 * Body-frame coordinates always have their centre of mass at the origin. */
#include "fmath.h"
#include "internal.h"
#include "options.h"
#include "sdd.h"
#include "xyz.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CL_MAX_FILE 100000

void fs_sdd_cluster_free(fs_sdd_cluster *c)
{
    if (!c)
        return;
    free(c->xyz);
    c->xyz = NULL;
    c->m = 0;
}

/* Subtract the mean, summing in a fixed order. */
static void cl_center(double *xyz, int m)
{
    double c[3] = {0, 0, 0};
    for (int k = 0; k < m; k++)
        for (int a = 0; a < 3; a++)
            c[a] += xyz[3 * k + a];
    for (int a = 0; a < 3; a++)
        c[a] /= m;
    for (int k = 0; k < m; k++)
        for (int a = 0; a < 3; a++)
            xyz[3 * k + a] -= c[a];
}

fs_status fs_sdd_cluster_from(const double *xyz, int m, fs_sdd_cluster *c, fs_error *e)
{
    c->m = 0;
    c->xyz = NULL;
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one sphere (got %d)", m);
    c->xyz = malloc(sizeof(double) * 3 * (size_t)m);
    if (!c->xyz)
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d spheres", m);
    memcpy(c->xyz, xyz, sizeof(double) * 3 * (size_t)m);
    c->m = m;
    cl_center(c->xyz, m);
    return FS_OK;
}

double fs_sdd_cluster_radius(const fs_sdd_cluster *c)
{
    double r2 = 0;
    for (int k = 0; k < c->m; k++) {
        const double *p = c->xyz + 3 * k;
        double d = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        if (d > r2)
            r2 = d;
    }
    return sqrt(r2);
}

static fs_status cl_alloc(fs_sdd_cluster *c, int m, fs_error *e)
{
    c->xyz = calloc(3 * (size_t)m, sizeof(double));
    c->m = c->xyz ? m : 0;
    if (!c->xyz)
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d spheres", m);
    return FS_OK;
}

static fs_status cl_hexapod(int n, fs_sdd_cluster *c, fs_error *e)
{
    int m = 1 + 6 * (n - 1);
    fs_status st = cl_alloc(c, m, e);
    if (st)
        return st;
    int k = 1; /* sphere 0 is the centre */
    for (int axis = 0; axis < 3; axis++)
        for (int sgn = -1; sgn <= 1; sgn += 2)
            for (int i = 1; i < n; i++) {
                c->xyz[3 * k + axis] = (double)(sgn * i);
                k++;
            }
    return FS_OK;
}

static fs_status cl_shell(int n, fs_sdd_cluster *c, fs_error *e)
{
    int inner = n > 2 ? (n - 2) * (n - 2) * (n - 2) : 0;
    int m = n * n * n - inner;
    fs_status st = cl_alloc(c, m, e);
    if (st)
        return st;
    int k = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int l = 0; l < n; l++) {
                int surf = i == 0 || j == 0 || l == 0 || i == n - 1 || j == n - 1 || l == n - 1;
                if (!surf)
                    continue;
                c->xyz[3 * k] = i;
                c->xyz[3 * k + 1] = j;
                c->xyz[3 * k + 2] = l;
                k++;
            }
    cl_center(c->xyz, m);
    return FS_OK;
}

/* " (did you mean 'NAME...'?)" for a shape name of dim with a typing slip
 * (the part before ':' against the shapes' names), or "". */
static void cl_suggest(const char *spec, int dim, char *buf, size_t n)
{
    static const char *const names3[] = {"sphere", "hexapod", "shell"};
    static const char *const names2[] = {"disk", "chain"};
    static const char *const forms3[] = {"sphere", "hexapod:n", "shell:n"};
    static const char *const forms2[] = {"disk", "chain:n"};
    char word[32];
    size_t l = strcspn(spec, ":");
    buf[0] = '\0';
    if (l == 0 || l >= sizeof word || strchr(spec, '/') || strchr(spec, '.'))
        return;
    memcpy(word, spec, l);
    word[l] = '\0';
    const char *const *names = dim == 3 ? names3 : names2;
    size_t k = dim == 3 ? 3 : 2;
    const char *sg = fs_opt_suggest(word, names, k);
    for (size_t i = 0; sg && i < k; i++) {
        const char *form = (dim == 3 ? forms3 : forms2)[i];
        if (sg != names[i])
            continue;
        if (spec[l] == ':' && strchr(form, ':')) /* with the n given: hexapd:3 -> hexapod:3 */
            snprintf(buf, n, " (did you mean '%s%.16s'?)", sg, spec + l);
        else
            snprintf(buf, n, " (did you mean '%s'?)", form);
    }
}

/* Parse a whole decimal integer in [lo, hi]. */
static int cl_int(const char *s, long lo, long hi, long *v)
{
    char *end;
    errno = 0;
    long x = strtol(s, &end, 10);
    if (errno || end == s || *end || x < lo || x > hi)
        return 0;
    *v = x;
    return 1;
}

fs_status fs_sdd_cluster_parse(const char *spec, fs_sdd_cluster *c, fs_error *e)
{
    c->m = 0;
    c->xyz = NULL;
    long n;
    if (strcmp(spec, "sphere") == 0) {
        fs_status st = cl_alloc(c, 1, e);
        return st;
    }
    if (strncmp(spec, "hexapod:", 8) == 0) {
        if (!cl_int(spec + 8, 1, 1000, &n))
            return fs_fail(e, FS_EINVAL, "--shape %s: hexapod:n needs an integer n in [1, 1000]",
                           spec);
        return cl_hexapod((int)n, c, e);
    }
    if (strncmp(spec, "shell:", 6) == 0) {
        if (!cl_int(spec + 6, 1, 100, &n))
            return fs_fail(e, FS_EINVAL, "--shape %s: shell:n needs an integer n in [1, 100]",
                           spec);
        return cl_shell((int)n, c, e);
    }
    if (strchr(spec, ':') && !strchr(spec, '/') && !strchr(spec, '.')) {
        char sg[64];
        cl_suggest(spec, 3, sg, sizeof sg);
        return fs_fail(e, FS_EINVAL,
                       "--shape %s: unknown shape%s; allowed: sphere, hexapod:n, shell:n or "
                       "the path of an extended XYZ file",
                       spec, sg);
    }
    return fs_sdd_cluster_read_xyz(spec, c, e);
}

/* The overlap check of a cluster file, O(m) at every size: a cell list of
 * cells of side 1 (a diameter), so that two centres closer than 1 lie in the
 * same or adjacent cells (27 in 3D, 9 in the x-z plane in 2D).  The cells are
 * hashed, since the coordinates may span 2e6 cells per axis.  Particles enter
 * in file order after their neighbours are compared, and the first overlap
 * ends the check: until then a cell holds at most 8 particles (a unit cube
 * holds no 9 points 1 apart), so also a file of coincident spheres costs O(m). */
#define CL_OFF 1048576 /* 2^20 > 1e6 + 2: a cell index plus CL_OFF fits 21 bits */
#define CL_NONE UINT64_MAX

typedef struct cl_cells {
    size_t mask;
    uint64_t *key; /* per slot: the cell's key, or CL_NONE */
    long *head;    /* per slot: the last particle put into the cell */
    long *next;    /* per particle: the one put into its cell before it, or -1 */
} cl_cells;

static uint64_t cl_key(long ix, long iy, long iz)
{
    return (uint64_t)(ix + CL_OFF) | (uint64_t)(iy + CL_OFF) << 21 | (uint64_t)(iz + CL_OFF) << 42;
}

/* The slot of cell k: where it is, or the empty slot where it would go. */
static size_t cl_slot(const cl_cells *g, uint64_t k)
{
    uint64_t h = k; /* the SplitMix64 finaliser: every bit of the key moves the slot */
    h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9u;
    h = (h ^ (h >> 27)) * 0x94D049BB133111EBu;
    h ^= h >> 31;
    size_t i = (size_t)h & g->mask;
    while (g->key[i] != CL_NONE && g->key[i] != k)
        i = (i + 1) & g->mask;
    return i;
}

static fs_status cl_cells_init(cl_cells *g, long n, fs_error *e)
{
    size_t cap = 16;
    while (cap < 2 * (size_t)n)
        cap *= 2;
    g->mask = cap - 1;
    g->key = malloc(sizeof(uint64_t) * cap);
    g->head = malloc(sizeof(long) * cap);
    g->next = malloc(sizeof(long) * (size_t)n);
    if (!g->key || !g->head || !g->next)
        return fs_fail(e, FS_ENOMEM, "out of memory checking a cluster of %ld spheres", n);
    memset(g->key, 0xff, sizeof(uint64_t) * cap); /* every slot CL_NONE */
    return FS_OK;
}

static void cl_cells_free(cl_cells *g)
{
    free(g->key);
    free(g->head);
    free(g->next);
}

/* Distance of particle a to the first earlier one of cell k closer than
 * 1 - 1e-9, that one into *hit; +inf and -1 when there is none. */
static double cl_near_in(const cl_cells *g, uint64_t k, const double *p, long a, int dim, long *hit)
{
    size_t i = cl_slot(g, k);
    *hit = -1;
    if (g->key[i] == CL_NONE)
        return INFINITY;
    for (long b = g->head[i]; b >= 0; b = g->next[b]) {
        double dx = p[3 * a] - p[3 * b], dz = p[3 * a + 2] - p[3 * b + 2];
        double dy = dim == 3 ? p[3 * a + 1] - p[3 * b + 1] : 0;
        double d = sqrt(dx * dx + dy * dy + dz * dz);
        if (d < 1 - 1e-9) {
            *hit = b;
            return d;
        }
    }
    return INFINITY;
}

/* FS_EINVAL naming the first particle (in file order) that overlaps one before it. */
static fs_status cl_check_overlap(const char *path, const double *p, long n, int dim, fs_error *e)
{
    cl_cells g = {0};
    fs_status st = cl_cells_init(&g, n, e);
    const char *w = dim == 3 ? "sphere" : "disk";
    for (long a = 0; a < n && !st; a++) {
        long c[3] = {(long)floor(p[3 * a]), dim == 3 ? (long)floor(p[3 * a + 1]) : 0,
                     (long)floor(p[3 * a + 2])};
        int ry = dim == 3 ? 1 : 0;
        for (int dx = -1; dx <= 1 && !st; dx++)
            for (int dy = -ry; dy <= ry && !st; dy++)
                for (int dz = -1; dz <= 1 && !st; dz++) {
                    long b;
                    double d = cl_near_in(&g, cl_key(c[0] + dx, c[1] + dy, c[2] + dz), p, a, dim,
                                          &b);
                    if (b >= 0)
                        st = fs_fail(e, FS_EINVAL,
                                     "%s:%ld: %s %ld overlaps %s %ld (centre distance %.12g < 1)",
                                     path, a + 3, w, a + 1, w, b + 1, d);
                }
        size_t i = cl_slot(&g, cl_key(c[0], c[1], c[2]));
        if (g.key[i] == CL_NONE) {
            g.key[i] = cl_key(c[0], c[1], c[2]);
            g.head[i] = -1;
        }
        g.next[a] = g.head[i];
        g.head[i] = a;
    }
    cl_cells_free(&g);
    return st;
}

/* A cluster file of dimension dim: the xyz module's format checks, then
 * coordinates of magnitude <= 1e6, no overlap (in 2D in the x-z plane), and
 * the centre of mass moved to the origin. */
static fs_status cl_read_file(const char *path, int dim, fs_sdd_cluster *c, fs_error *e)
{
    c->m = 0;
    c->xyz = NULL;
    fs_error sub;
    FILE *f = fs_open_regular(path, &sub); /* a FIFO or device is refused, never waited on */
    if (!f) {
        char sg[64];
        cl_suggest(path, dim, sg, sizeof sg);
        return fs_fail(e, FS_EINVAL, "--shape %s: not a %s%s, and %s", path,
                       dim == 3 ? "known shape (sphere, hexapod:n, shell:n)"
                                : "2D shape (disk, chain:n)",
                       sg, sub.msg);
    }
    const fs_xyz_rules rules = {1, CL_MAX_FILE, NULL};
    fs_xyz xf;
    fs_status st = fs_xyz_read(f, path, &rules, &xf, e);
    fclose(f);
    if (st)
        return st;
    long n = (long)xf.n;
    for (long k = 0; k < n && !st; k++) {
        const double *q = xf.pos + 3 * k;
        if (fabs(q[0]) > 1e6 || fabs(q[1]) > 1e6 || fabs(q[2]) > 1e6)
            st = fs_fail(e, FS_EINVAL,
                         "%s:%ld: sphere %ld: coordinates must be of magnitude "
                         "<= 1e6, got (%g, %g, %g)",
                         path, k + 3, k + 1, q[0], q[1], q[2]);
    }
    if (!st && n > 1)
        st = cl_check_overlap(path, xf.pos, n, dim, e);
    if (st) {
        fs_xyz_free(&xf);
        return st;
    }
    c->xyz = xf.pos; /* the cluster owns the positions from here */
    c->m = (int)n;
    xf.pos = NULL;
    fs_xyz_free(&xf);
    cl_center(c->xyz, c->m);
    return FS_OK;
}

fs_status fs_sdd_cluster_read_xyz(const char *path, fs_sdd_cluster *c, fs_error *e)
{
    return cl_read_file(path, 3, c, e);
}

void fs_sdd_haar_rotation(fs_rng *r, double R[9])
{
    /* Shoemake (Graphics Gems III, 1992): uniform unit quaternion from 3 uniforms. */
    const double tp = 6.283185307179586476925286766559;
    double u1 = fs_rng_uniform(r), u2 = fs_rng_uniform(r), u3 = fs_rng_uniform(r);
    double a = sqrt(1 - u1), b = sqrt(u1);
    double s2, c2, s3, c3;
    fs_sincos(tp * u2, &s2, &c2);
    fs_sincos(tp * u3, &s3, &c3);
    double w = a * s2, x = a * c2;
    double y = b * s3, z = b * c3;
    double n = sqrt(w * w + x * x + y * y + z * z);
    w /= n;
    x /= n;
    y /= n;
    z /= n;
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);
    R[7] = 2 * (y * z + w * x);
    R[8] = 1 - 2 * (x * x + y * y);
}

void fs_sdd_rotate(const double R[9], const double *in, int m, double *out)
{
    for (int k = 0; k < m; k++) {
        double x = in[3 * k], y = in[3 * k + 1], z = in[3 * k + 2];
        out[3 * k] = R[0] * x + R[1] * y + R[2] * z;
        out[3 * k + 1] = R[3] * x + R[4] * y + R[5] * z;
        out[3 * k + 2] = R[6] * x + R[7] * y + R[8] * z;
    }
}

/* ---------------------------------------------------------- 2D clusters */

fs_status fs_sdd2_cluster_parse(const char *spec, fs_sdd_cluster *c, fs_error *e)
{
    c->m = 0;
    c->xyz = NULL;
    if (strcmp(spec, "disk") == 0) {
        double z[3] = {0, 0, 0};
        return fs_sdd_cluster_from(z, 1, c, e);
    }
    if (strncmp(spec, "chain:", 6) == 0) {
        long n;
        if (!cl_int(spec + 6, 1, 100000, &n))
            return fs_fail(e, FS_EINVAL, "--shape %s: chain:n needs an integer n in [1, 100000]",
                           spec);
        double *xyz = calloc(3 * (size_t)n, sizeof(double));
        if (!xyz)
            return fs_fail(e, FS_ENOMEM, "out of memory for a chain of %ld disks", n);
        for (long i = 0; i < n; i++)
            xyz[3 * i] = (double)i;
        fs_status rc = fs_sdd_cluster_from(xyz, (int)n, c, e);
        free(xyz);
        return rc;
    }
    if (strchr(spec, ':') && !strchr(spec, '/') && !strchr(spec, '.')) {
        char sg[64];
        cl_suggest(spec, 2, sg, sizeof sg);
        return fs_fail(e, FS_EINVAL,
                       "--shape %s: unknown 2D shape%s; allowed: disk, chain:n or the path of "
                       "an extended XYZ file",
                       spec, sg);
    }
    fs_status rc = cl_read_file(spec, 2, c, e);
    if (rc)
        return rc;
    for (int k = 0; k < c->m; k++) {
        if (fabs(c->xyz[3 * k + 1]) > 1e-9) {
            fs_sdd_cluster_free(c);
            return fs_fail(e, FS_EINVAL,
                           "--shape %s: disk %d has y != 0 (a 2D cluster "
                           "lies in the x-z plane: every y must be 0)",
                           spec, k + 1);
        }
        c->xyz[3 * k + 1] = 0;
    }
    return FS_OK;
}

void fs_sdd2_rotation(fs_rng *r, double R[4])
{
    double a = 6.283185307179586476925286766559 * fs_rng_uniform(r);
    double c, sn;
    fs_sincos(a, &sn, &c);
    R[0] = c;
    R[1] = -sn;
    R[2] = sn;
    R[3] = c;
}

void fs_sdd2_rotate(const double R[4], const double *xyz, int m, double *out)
{
    for (int k = 0; k < m; k++) {
        double x = xyz[3 * k], z = xyz[3 * k + 2];
        out[2 * k] = R[0] * x + R[1] * z;
        out[2 * k + 1] = R[2] * x + R[3] * z;
    }
}
