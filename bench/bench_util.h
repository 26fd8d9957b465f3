/* bench_util.h: reading a packing for the C benchmarks (bench_offrag,
 * bench_commit). */
#ifndef FS_BENCH_UTIL_H
#define FS_BENCH_UTIL_H

#include "internal.h"
#include "xyz.h"

#include <stdio.h>
#include <stdlib.h>

/* The centres of the extended-XYZ file path into pk (dimension dim, period
 * L; in 2D y is 0); 0 on success, else a message on stderr (who: the
 * program) and 1. */
static inline int bench_read_packing(const char *who, const char *path, int dim, double L,
                                     fs_off *pk)
{
    fs_error e;
    FILE *f = fopen(path, "rb");
    uint64_t n = 0;
    if (!f || fs_xyz_read_count(f, path, 1, UINT32_MAX - 1, &n, &e) || fseek(f, 0, SEEK_SET)) {
        fprintf(stderr, "%s: cannot read %s\n", who, path);
        if (f)
            fclose(f);
        return 1;
    }
    const fs_xyz_rules rules = {n, n, NULL};
    fs_xyz xf;
    if (fs_xyz_read(f, path, &rules, &xf, &e)) {
        fprintf(stderr, "%s: %s\n", who, e.msg);
        fclose(f);
        return 1;
    }
    fclose(f);
    *pk = (fs_off){dim,
                   L,
                   (uint32_t)n,
                   malloc(n * sizeof(double)),
                   malloc(n * sizeof(double)),
                   malloc(n * sizeof(double))};
    if (!pk->x || !pk->y || !pk->z) {
        fprintf(stderr, "%s: out of memory\n", who);
        fs_xyz_free(&xf);
        return 1;
    }
    for (uint64_t i = 0; i < n; i++) {
        pk->x[i] = xf.pos[3 * i];
        pk->y[i] = dim == 3 ? xf.pos[3 * i + 1] : 0;
        pk->z[i] = xf.pos[3 * i + 2];
    }
    fs_xyz_free(&xf);
    return 0;
}

#endif
