/* deposit.h: sequential deposition (what `fragsed deposit` does), written once
 * for both dimensions on the one engine face (sdd.h): K copies of one rigid
 * cluster, each randomly rotated and placed, dropped one after the other onto
 * the empty floor, then the statistics of the packing.
 *
 * Deposition is parallel when threads > 1 (fs_sdd_drop_batch), with the
 * sequential result bit for bit.
 *
 * Randomness: drop i draws its rotation and then its horizontal position from
 * the stream fs_rng_key(seed, 0, FS_RNG_PLACE, i) and settles with the stream
 * fs_rng_key(seed, 0, FS_RNG_SETTLE, i), so the result depends only on the
 * parameters.  Functions never print and never exit.
 */
#ifndef FS_DEPOSIT_H
#define FS_DEPOSIT_H

#include "fragsed.h"
#include "sdd.h"

#include <stddef.h>
#include <stdio.h>
#include <stdint.h>

typedef struct fs_deposit_params {
    int dim;                       /* 3: spheres in an L x L cell; 2: disks in a strip */
    const fs_sdd_cluster *cluster; /* the body (2D: every y = 0); not owned */
    const char *shape;             /* its name, for the messages (NULL: "the cluster") */
    int64_t count;                 /* K >= 1 copies, K * m <= 2^31 - 1 particles */
    double L;                      /* horizontal period, >= 2 r + 1 for a cluster of radius r */
    uint64_t seed;
    double dphi; /* angle of one frustrated step (docs/model.md §7.6), radians */
    int threads; /* workers (the result does not depend on them); <= 1: one */
} fs_deposit_params;

typedef struct fs_deposit_result {
    size_t n;    /* count * m particles */
    double *pos; /* 3n centres (x, y, z), copy i at pos[3 i m ...] in body order; y = 0 in 2D */
    fs_sdd_stats stats;          /* the engine's counters over all drops (events: stats.events) */
    fs_sdd_pstats par;           /* the parallel deposition's counters (0 on one thread) */
    double h;                    /* twice the mean centre height */
    double h0;                   /* N v / L^(D-1): the height of the particles' volume as a slab */
    double phi;                  /* h0 / h */
    double coordination;         /* mean number of contacts (centre distance <= 1 + eps_c) */
    double min_distance;         /* smallest centre distance (periodic), +inf for one particle */
    double seconds, cpu_seconds; /* wall and CPU time of the drops alone */
} fs_deposit_result;

/* FS_EINVAL, with a message in the options of `fragsed deposit` (--L, --count),
 * when p cannot be run: a dimension other than 2 or 3, an empty cluster, a period
 * at which the cluster could touch its own image, too many particles. */
fs_status fs_deposit_check(const fs_deposit_params *p, fs_error *e);

/* Run the deposition of p into r (r->pos allocated; free it with
 * fs_deposit_result_free).  A failed drop returns the engine's status with a
 * message naming the copy; then r holds nothing to free. */
fs_status fs_deposit_run(const fs_deposit_params *p, fs_deposit_result *r, fs_error *e);
void fs_deposit_result_free(fs_deposit_result *r);

/* The deposit as `fragsed deposit` writes it, to f: extended XYZ (vtk 0) or
 * VTK PolyData (vtk 1); the cell as tall as the highest particle top (one unit
 * deep in 2D), no comment, and the integer column `cluster`, the index of the
 * copy (drop) of m particles each particle belongs to.  FS_ENOMEM or FS_EIO
 * (the stream's error says why). */
fs_status fs_deposit_write(FILE *f, int vtk, int dim, double L, int m, const fs_deposit_result *r);

#endif
