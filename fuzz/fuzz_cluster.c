/* fuzz_cluster.c: the cluster-file reader of `fragsed deposit --shape FILE`
 * (src/cluster.c), 3D and 2D, on the input as a file: counts, coordinate
 * bounds, the overlap check and, in 2D, y = 0. */
#include "fuzz.h"
#include "sdd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* An accepted cluster has its centre of mass at the origin. */
static void check(const fs_sdd_cluster *c)
{
    double s[3] = {0, 0, 0};
    for (int k = 0; k < c->m; k++)
        for (int a = 0; a < 3; a++)
            s[a] += c->xyz[3 * k + a];
    double r = fs_sdd_cluster_radius(c);
    for (int a = 0; a < 3; a++)
        if (!(fabs(s[a]) <= 1e-6 * c->m * (1 + r))) {
            fprintf(stderr, "fuzz_cluster: centre of mass off the origin (%g)\n", s[a]);
            abort();
        }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fs_fuzz_file("shape.xyz", data, size);
    fs_sdd_cluster c;
    fs_error e;
    if (fs_sdd_cluster_parse(path, &c, &e) == FS_OK) {
        check(&c);
        fs_sdd_cluster_free(&c);
    }
    if (fs_sdd2_cluster_parse(path, &c, &e) == FS_OK) {
        check(&c);
        for (int k = 0; k < c.m; k++)
            if (c.xyz[3 * k + 1] != 0)
                abort();
        fs_sdd_cluster_free(&c);
    }
    return 0;
}
