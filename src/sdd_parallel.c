/* sdd_parallel.c: deterministic parallel deposition (sdd.h, fs_sdd_drop_batch).
 *
 * Clusters are dropped in index order, each settling on the particles of those
 * before it.  Most clusters of a wide cell never come near each other, so the
 * next K of them are settled at once, by several workers, on the sediment as
 * it stands at the start of the round (nothing is added to it meanwhile: the
 * workers only read it).  Each settling records the columns of the neighbour
 * grid it read (its contact searches, falls, rolls and the footprint that sets
 * its release height: nothing else of the sediment enters its result).  Then
 * the clusters are fixed strictly in index order: cluster i is fixed as it was
 * settled when no cluster fixed before it in this round landed a particle in a
 * column that it read; otherwise it is settled again, now, on the sediment as
 * it is (exactly the sediment the sequential drop would see).  Either way
 * cluster i comes to rest where fs_sdd_drop would have put it, so the sediment
 * is bit for bit the sequential one on any number of threads.
 *
 * The round size K adapts to the recomputation rate (a smoothed rate above
 * 1 / (4 threads) shrinks it, one well below grows it); K changes the speed,
 * never the result.  FRAGSED_SEQUENTIAL=1 in the environment forces the
 * sequential loop, FRAGSED_INFLIGHT=K a fixed round size (rounds even on one
 * thread): both for tests and measurements.
 */
#include "internal.h"
#include "sdd.h"

#include <stdlib.h>
#include <string.h>
#ifdef FS_HAVE_OPENMP
#include <omp.h>
#endif

/* One cluster in flight. */
typedef struct pjob {
    double *body, *buf; /* 3 cap each: the rotated body, the scratch output */
    double *out;        /* where its centres go (buf or the caller's) */
    int m, cap;
    double x, y;
    fs_rng rng0; /* its settling stream as prepared: a recomputation restarts it */
    fs_sdd_stats st;
    fs_sdd_reads rd;
    fs_status rc;
    fs_error err;
} pjob;

typedef struct pctx {
    fs_sdd *s;
    const fs_sdd_params *p;
    const fs_sdd_batch *b;
    int threads, fixed;
    pjob *job;
    int njob;
    fs_sdd_worker **w;
    uint32_t *dirty, epoch; /* dirty[c] == epoch: a particle was fixed in c this round */
} pctx;

void fs_sdd_stats_add(fs_sdd_stats *to, const fs_sdd_stats *a)
{
    to->drops += a->drops;
    to->events += a->events;
    to->falls += a->falls;
    to->rolls1 += a->rolls1;
    to->rolls2 += a->rolls2;
    to->frustrated_steps += a->frustrated_steps;
    to->tilts += a->tilts;
    to->stalls += a->stalls;
    to->redrops += a->redrops;
    to->freezes += a->freezes;
    to->crawls += a->crawls;
    to->ground += a->ground;
    if (a->max_rise > to->max_rise)
        to->max_rise = a->max_rise;
    if (a->min_dist < to->min_dist)
        to->min_dist = a->min_dist;
}

static fs_status job_room(pjob *j, int m, fs_error *e)
{
    if (m <= j->cap)
        return FS_OK;
    double *b = realloc(j->body, 3 * sizeof(double) * (size_t)m);
    if (b)
        j->body = b;
    double *o = realloc(j->buf, 3 * sizeof(double) * (size_t)m);
    if (o)
        j->buf = o;
    if (!b || !o)
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d particles", m);
    j->cap = m;
    return FS_OK;
}

/* Set cluster i up in job j: its mass, buffers and output (serial part). */
static fs_status job_setup(pctx *c, pjob *j, uint64_t i, fs_error *e)
{
    const fs_sdd_batch *b = c->b;
    j->m = b->mass(b->ctx, i);
    if (j->m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one particle (got %d)", j->m);
    fs_status rc = job_room(j, j->m, e);
    if (rc)
        return rc;
    j->out = b->output ? b->output(b->ctx, i) : NULL;
    if (!j->out)
        j->out = j->buf;
    return FS_OK;
}

/* The sequential loop: each cluster prepared and dropped in turn. */
static fs_status run_sequential(pctx *c, fs_sdd_stats *st, uint64_t *failed, fs_error *e)
{
    const fs_sdd_batch *b = c->b;
    pjob *j = &c->job[0];
    for (uint64_t i = 0; i < b->count; i++) {
        *failed = i;
        fs_status rc = job_setup(c, j, i, e);
        if (rc)
            return rc;
        b->prepare(b->ctx, i, j->body, &j->x, &j->y, &j->rng0);
        rc = fs_sdd_drop(c->s, c->p, j->body, j->m, j->x, j->y, &j->rng0, j->out, st, e);
        if (rc)
            return rc;
    }
    return FS_OK;
}

/* Prepare and settle job k of the round (clusters first + k) on worker w. */
static void job_settle(pctx *c, fs_sdd_worker *w, pjob *j, uint64_t i)
{
    const fs_sdd_batch *b = c->b;
    b->prepare(b->ctx, i, j->body, &j->x, &j->y, &j->rng0);
    fs_rng r = j->rng0;
    fs_sdd_stats_init(&j->st);
    j->rc = fs_sdd_worker_settle(w, c->s, c->p, j->body, j->m, j->x, j->y, &r, j->out, &j->st,
                                 &j->rd, &j->err);
}

/* Did the settling of j read a column that a cluster fixed this round wrote? */
static int job_stale(const pctx *c, const pjob *j)
{
    if (j->rc || j->rd.overflow)
        return 1;
    for (size_t q = 0; q < j->rd.n; q++)
        if (c->dirty[j->rd.col[q]] == c->epoch)
            return 1;
    return 0;
}

/* Fix the k jobs of the round in order (settling again each stale one). */
static fs_status round_commit(pctx *c, int k, fs_sdd_stats *st, fs_sdd_pstats *ps, uint64_t first,
                              uint64_t *failed, int *stale, fs_error *e)
{
    if (++c->epoch == 0) {
        memset(c->dirty, 0, fs_sdd_columns(c->s) * sizeof *c->dirty);
        c->epoch = 1;
    }
    *stale = 0;
    for (int q = 0; q < k; q++) {
        pjob *j = &c->job[q];
        *failed = first + (uint64_t)q;
        fs_status rc;
        if (job_stale(c, j)) {
            ++*stale;
            fs_rng r = j->rng0;
            fs_sdd_stats_init(&j->st);
            rc = fs_sdd_drop(c->s, c->p, j->body, j->m, j->x, j->y, &r, j->out, &j->st, e);
        } else {
            rc = fs_sdd_add_cluster(c->s, j->out, j->m, e);
        }
        if (rc)
            return rc;
        for (int a = 0; a < j->m; a++)
            c->dirty[fs_sdd_column(c->s, j->out + 3 * a)] = c->epoch;
        fs_sdd_stats_add(st, &j->st);
    }
    ps->rounds++;
    ps->computed += k;
    ps->recomputed += *stale;
    return FS_OK;
}

/* The rounds: settle K at once, fix them in order, adapt K. */
static fs_status run_rounds(pctx *c, fs_sdd_stats *st, fs_sdd_pstats *ps, uint64_t *failed,
                            fs_error *e)
{
    const fs_sdd_batch *b = c->b;
    const int T = c->threads, kmin = c->fixed ? c->fixed : 2 * T;
    const int kmax = c->fixed ? c->fixed : c->njob;
    int K = c->fixed ? c->fixed : 4 * T;
    double rate = 0, target = 1.0 / (4.0 * T);
    for (uint64_t i = 0; i < b->count;) {
        int k = (uint64_t)K < b->count - i ? K : (int)(b->count - i);
        for (int q = 0; q < k; q++) {
            *failed = i + (uint64_t)q;
            fs_status rc = job_setup(c, &c->job[q], i + (uint64_t)q, e);
            if (rc)
                return rc;
        }
#pragma omp parallel for schedule(dynamic, 1) num_threads(T) if (T > 1)
        for (int q = 0; q < k; q++) {
            int tid = 0;
#ifdef FS_HAVE_OPENMP
            tid = omp_get_thread_num();
#endif
            job_settle(c, c->w[tid], &c->job[q], i + (uint64_t)q);
        }
        int stale;
        fs_status rc = round_commit(c, k, st, ps, i, failed, &stale, e);
        if (rc)
            return rc;
        i += (uint64_t)k;
        rate = 0.8 * rate + 0.2 * stale / k;
        if (rate > target && K > kmin)
            K = K * 3 / 4 > kmin ? K * 3 / 4 : kmin;
        else if (rate < target / 2 && K < kmax)
            K = K + K / 4 + 1 < kmax ? K + K / 4 + 1 : kmax;
    }
    return FS_OK;
}

static void ctx_free(pctx *c)
{
    for (int q = 0; q < c->njob; q++) {
        free(c->job[q].body);
        free(c->job[q].buf);
        free(c->job[q].rd.col);
    }
    free(c->job);
    if (c->w)
        for (int t = 0; t < c->threads; t++)
            fs_sdd_worker_destroy(c->w[t]);
    free(c->w);
    free(c->dirty);
}

/* Threads and round size from the batch and the environment. */
static void ctx_mode(pctx *c, const fs_sdd_batch *b)
{
    const char *seq = getenv("FRAGSED_SEQUENTIAL"), *kf = getenv("FRAGSED_INFLIGHT");
    c->threads = b->threads > 1 ? b->threads : 1;
    c->fixed = b->inflight > 0 ? b->inflight : 0;
    if (kf && *kf) {
        long v = strtol(kf, NULL, 10);
        c->fixed = v >= 1 && v <= 4096 ? (int)v : c->fixed;
    }
    if (seq && !strcmp(seq, "1")) {
        c->threads = 1;
        c->fixed = 0;
    }
}

fs_status fs_sdd_drop_batch(fs_sdd *s, const fs_sdd_params *p, const fs_sdd_batch *b,
                            fs_sdd_stats *st, fs_sdd_pstats *ps, uint64_t *failed, fs_error *e)
{
    pctx c = {.s = s, .p = p, .b = b};
    fs_sdd_pstats ign;
    uint64_t fi;
    ps = ps ? ps : &ign;
    failed = failed ? failed : &fi;
    *failed = 0;
    ctx_mode(&c, b);
    int rounds = c.threads > 1 || c.fixed > 0;
    c.njob = !rounds ? 1 : c.fixed ? c.fixed : 64 * c.threads;
    c.job = calloc((size_t)c.njob, sizeof *c.job);
    fs_status rc = c.job ? FS_OK : fs_fail(e, FS_ENOMEM, "out of memory for the deposition");
    if (!rc && rounds) {
        c.w = calloc((size_t)c.threads, sizeof *c.w);
        c.dirty = calloc(fs_sdd_columns(s), sizeof *c.dirty);
        if (!c.w || !c.dirty)
            rc = fs_fail(e, FS_ENOMEM, "out of memory for the deposition workers");
        for (int t = 0; t < c.threads && !rc; t++)
            rc = fs_sdd_worker_create(s, &c.w[t], e);
    }
    if (!rc)
        rc = rounds ? run_rounds(&c, st, ps, failed, e) : run_sequential(&c, st, failed, e);
    ctx_free(&c);
    return rc;
}
