/* sdd2.c: the 2D steepest-descent deposition engine of sdd.md (disks in the
 * x-z plane), the instance D = 2 of the core sdd_core.inc with the geometry of
 * sdd_geom2.h, and the 2D clusters it drops. */
#include "sdd2.h"
#include "sdd_geom2.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SDD_T fs_sdd2
#define SDD_FN(name) fs_sdd2_##name
#include "sdd_core.inc"

fs_status fs_sdd2_drop(fs_sdd2 *s, const fs_sdd_params *p, const double *body, int m,
                       double x, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e)
{
    double h[1] = {x};
    return drop(s, p, body, m, h, rng, out, st, e);
}

/* ------------------------------------------------------------- clusters */

fs_status fs_sdd2_cluster_parse(const char *spec, fs_sdd_cluster *c, fs_error *e)
{
    c->m = 0;
    c->xyz = NULL;
    if (strcmp(spec, "disk") == 0) {
        double z[3] = {0, 0, 0};
        return fs_sdd_cluster_from(z, 1, c, e);
    }
    if (strncmp(spec, "chain:", 6) == 0) {
        char *end;
        errno = 0;
        long n = strtol(spec + 6, &end, 10);
        if (errno || end == spec + 6 || *end || n < 1 || n > 100000)
            return fs_fail(e, FS_EINVAL,
                           "--shape %s: chain:n needs an integer n in [1, 100000]", spec);
        double *xyz = calloc(3 * (size_t)n, sizeof(double));
        if (!xyz)
            return fs_fail(e, FS_ENOMEM, "out of memory for a chain of %ld disks", n);
        for (long i = 0; i < n; i++)
            xyz[3 * i] = (double)i;
        fs_status rc = fs_sdd_cluster_from(xyz, (int)n, c, e);
        free(xyz);
        return rc;
    }
    if (strchr(spec, ':') && !strchr(spec, '/') && !strchr(spec, '.'))
        return fs_fail(e, FS_EINVAL,
                       "--shape %s: unknown 2D shape; allowed: disk, chain:n or the path of "
                       "an extended XYZ file", spec);
    FILE *f = fopen(spec, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL,
                       "--shape %s: not a 2D shape (disk, chain:n) and not a readable file: %s",
                       spec, strerror(errno));
    fclose(f);
    fs_status rc = fs_sdd_cluster_read_xyz(spec, c, e);
    if (rc)
        return rc;
    for (int k = 0; k < c->m; k++) {
        if (fabs(c->xyz[3 * k + 1]) > 1e-9) {
            fs_sdd_cluster_free(c);
            return fs_fail(e, FS_EINVAL, "--shape %s: disk %d has y != 0 (a 2D cluster "
                           "lies in the x-z plane: every y must be 0)", spec, k + 1);
        }
        c->xyz[3 * k + 1] = 0;
    }
    return FS_OK;
}

void fs_sdd2_rotation(fs_rng *r, double R[4])
{
    double a = FS_SDD_TWO_PI * fs_rng_uniform(r);
    double c = cos(a), sn = sin(a);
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
