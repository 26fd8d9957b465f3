/* bench_phases.c: where the time of one lattice cycle goes.  Brings a packing
 * to the steady state, then times each phase of a cycle (fragmentation with
 * the bond count, landing, rebuilding the columns) many times and reports the
 * minimum per phase, which is robust against other load on the machine.
 * usage: bench_phases DIM L ELL N WARMUP REPS THREADS */
#include "internal.h"

#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 8) {
        fprintf(stderr, "usage: bench_phases DIM L ELL N WARMUP REPS THREADS\n");
        return 2;
    }
    int dim = atoi(argv[1]), threads = atoi(argv[7]);
    int32_t L = atoi(argv[2]), ell = atoi(argv[3]);
    uint32_t n = (uint32_t)atol(argv[4]);
    int warm = atoi(argv[5]), reps = atoi(argv[6]);
    fs_lat pk;
    fs_frags fr = {0};
    fs_error e;
    if (fs_lat_alloc(&pk, dim, L, n, &e))
        return 1;
    fs_lat_dense(&pk);
    int32_t *top = malloc((size_t)pk.ncol * sizeof *top), *dz = malloc(n * sizeof *dz);
    uint32_t *order = malloc(n * sizeof *order), *dc = malloc(n * sizeof *dc);
    int32_t shift[3] = {0, 0, 0};
    double tf = 1e9, ts = 1e9, tb = 1e9;
    int64_t bonds = 0;
    for (int c = 0; c < warm + reps; c++) {
        double t0 = fs_now();
        if (fs_lat_fragment(&pk, ell, shift, threads, &fr, &bonds, &e))
            return 1;
        double t1 = fs_now();
        fs_lat_sediment(&fr, dim, L, 1, c, top, order, dc, dz);
        double t2 = fs_now();
        fs_lat_from_columns(&pk, dc, dz, threads);
        double t3 = fs_now();
        if (c >= warm) {
            tf = t1 - t0 < tf ? t1 - t0 : tf;
            ts = t2 - t1 < ts ? t2 - t1 : ts;
            tb = t3 - t2 < tb ? t3 - t2 : tb;
        }
    }
    double h = 2.0 * (double)fs_lat_sum_heights(&pk) / n + 1;
    printf("dim %d L %d ell %d N %u threads %d: h %.1f, %u fragments\n", dim, L, ell, n, threads, h,
           fr.nfrag);
    printf("  fragment+bonds %.2f ms (%.1f ns/particle)\n", 1e3 * tf, 1e9 * tf / n);
    printf("  land           %.2f ms (%.1f ns/particle)\n", 1e3 * ts, 1e9 * ts / n);
    printf("  rebuild        %.2f ms (%.1f ns/particle)\n", 1e3 * tb, 1e9 * tb / n);
    printf("  cycle          %.2f ms: %.3g particle-cycles/s (sum of minima)\n",
           1e3 * (tf + ts + tb), n / (tf + ts + tb));
    fs_frags_free(&fr);
    fs_lat_free(&pk);
    free(top);
    free(dz);
    free(order);
    free(dc);
    return 0;
}
