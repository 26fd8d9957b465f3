/* bench_commit.c: the cost of a commit against a settling, R = t_c / t_d, the
 * ratio of the stream model of bench/conflicts.sh.
 *
 * The fragments of a packing (read from an extended-XYZ file, cut on ELL with
 * the knives through the origin) are dropped in a random order onto an empty
 * floor, as one steady cycle of `fragsed run` drops them, and as the
 * committing thread of the parallel stream sees them when no settling is
 * stale: each is settled by a worker on the shared sediment (t_d), then
 * fixed (t_c: the test of the columns it read, fs_sdd_add_cluster, the
 * columns' commit numbers and the reclaiming of replaced column arrays).
 * One thread, so every settling is fresh.  Prints the mean of either per
 * cluster and their ratio.
 * usage: bench_commit DIM L ELL FILE [SEED] */
#include "bench_util.h"
#include "rng.h"
#include "sdd.h"

int main(int argc, char **argv)
{
    if (argc != 5 && argc != 6) {
        fprintf(stderr, "usage: bench_commit DIM L ELL FILE [SEED]\n");
        return 2;
    }
    const int dim = atoi(argv[1]);
    const double L = atof(argv[2]), ell = atof(argv[3]);
    const uint64_t seed = argc == 6 ? strtoull(argv[5], NULL, 10) : 1;
    fs_off pk;
    if (bench_read_packing("bench_commit", argv[4], dim, L, &pk))
        return 1;
    fs_error e;
    const double shift[3] = {0, 0, 0};
    fs_frags fr = {0};
    fs_sdd *s = NULL;
    fs_sdd_worker *w = NULL;
    if (fs_off_fragment(&pk, ell, shift, 1e-8, 1, &fr, &e) || fs_sdd_create(dim, L, pk.n, &s, &e) ||
        fs_sdd_worker_create(s, &w, &e)) {
        fprintf(stderr, "bench_commit: %s\n", e.msg);
        return 1;
    }
    const uint32_t nf = fr.nfrag;
    uint32_t *order = malloc((nf ? nf : 1) * sizeof *order), mmax = 1;
    if (!order) {
        fprintf(stderr, "bench_commit: out of memory\n");
        return 1;
    }
    for (uint32_t f = 0; f < nf; f++)
        mmax = fr.start[f + 1] - fr.start[f] > mmax ? fr.start[f + 1] - fr.start[f] : mmax;
    fs_frag_drop_order(seed, 1, nf, order);
    double *body = malloc(3 * sizeof(double) * mmax), *out = malloc(3 * sizeof(double) * mmax);
    uint64_t *cver = calloc(fs_sdd_columns(s), sizeof *cver);
    if (!body || !out || !cver) {
        fprintf(stderr, "bench_commit: out of memory\n");
        return 1;
    }
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    fs_sdd_reads rd = {0};
    fs_sdd_share(s, 1);
    double td = 0, tc = 0;
    uint64_t stale = 0;
    for (uint32_t i = 0; i < nf; i++) {
        const uint32_t f = order[i];
        const int m = (int)(fr.start[f + 1] - fr.start[f]);
        double x, y;
        fs_rng rs;
        fs_off_drop_body(&pk, ell, shift, &fr, f, seed, 1, body, &x, &y, &rs);
        const double t0 = fs_now();
        fs_sdd_worker_limit(w, fs_sdd_count(s));
        if (fs_sdd_worker_settle(w, s, &p, body, m, x, y, &rs, out, &st, &rd, &e)) {
            fprintf(stderr, "bench_commit: %s\n", e.msg);
            return 1;
        }
        const double t1 = fs_now();
        /* the committing thread's part for a fresh head (sdd_parallel.c) */
        int late = fs_sdd_top(s) >= rd.zlow;
        for (size_t k = 0; k < rd.n && !late; k++)
            late = cver[rd.col[k]] > i;
        stale += (uint64_t)late; /* (never: nothing else commits) */
        fs_sdd_retire_tag(s, i + 1);
        if (fs_sdd_add_cluster(s, out, m, &e)) {
            fprintf(stderr, "bench_commit: %s\n", e.msg);
            return 1;
        }
        for (int q = 0; q < m; q++)
            cver[fs_sdd_column(s, out + 3 * q)] = i + 1;
        fs_sdd_reclaim(s, i + 1);
        const double t2 = fs_now();
        td += t1 - t0;
        tc += t2 - t1;
    }
    printf("commit: N %u, %u clusters (mean mass %.2f), settling %.2f us, commit %.3f us, "
           "R = %.4f (stale %llu)\n",
           pk.n, nf, (double)pk.n / nf, 1e6 * td / nf, 1e6 * tc / nf, tc / td,
           (unsigned long long)stale);
    fs_sdd_share(s, 0);
    fs_sdd_worker_destroy(w);
    fs_sdd_destroy(s);
    fs_frags_free(&fr);
    free(rd.col), free(order), free(body), free(out), free(cver);
    free(pk.x), free(pk.y), free(pk.z);
    return 0;
}
