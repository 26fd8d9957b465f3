/* sdd_parallel.c: deterministic parallel deposition (sdd.h, fs_sdd_drop_batch).
 *
 * Clusters are dropped in index order, each settling on the particles of those
 * before it.  Most clusters of a wide cell never come near each other, so a
 * window of the next clusters is settled at once, by several workers, on the
 * sediment as it stands at the start of the round (nothing is added to it
 * meanwhile: the workers only read it).  Each settling records the columns of
 * the neighbour grid that it read: its contact searches, falls, rolls and the
 * footprint that sets its release height; nothing else of the sediment enters
 * its result.  Then the clusters at the head of the window are fixed strictly
 * in index order, each as it was settled as long as no commit since the
 * settling's round wrote a column that it read (colver[c]: the round of the
 * last commit into column c).  The first stale one stops the commits; it and
 * every stale cluster behind it are settled again in the next round, on a
 * sediment that then holds everything dropped before the head.  So every
 * cluster comes to rest where fs_sdd_drop would have put it, on the sediment
 * the sequential loop gives it: the result is bit for bit the sequential one
 * on any number of threads, and every round fixes at least the head.
 *
 * The clusters settled per round (K) adapt to the recomputation rate (a
 * smoothed rate above 1.5 % shrinks K, one below half of it grows K, within
 * [2, 32] times the threads); K changes the speed, never the result.  A
 * worker that runs out of the round's clusters while another still settles
 * one of them takes the next clusters into the window meanwhile (pool_drain),
 * so that one large fragment does not idle the other cores.
 * FRAGSED_SEQUENTIAL=1 in the environment forces the sequential loop,
 * FRAGSED_INFLIGHT=K a fixed K (rounds even on one thread), FRAGSED_EXTEND=X
 * X clusters added to every round on one thread (the path of the idle
 * workers, made deterministic): all for tests and measurements.
 */
#include "internal.h"
#include "sdd.h"

#include <limits.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* One cluster in flight. */
typedef struct pjob {
    double *body, *buf; /* 3 cap each: the rotated body, the scratch output */
    double *out;        /* where its centres go (buf or the caller's) */
    int m, cap;
    int prepared; /* body, x, y, rng0 are set */
    uint64_t idx; /* the cluster */
    uint32_t ver; /* the round whose sediment it was settled on; 0: to settle */
    int extra;    /* taken in by an idle worker (window_extend), not yet settled again */
    double x, y;
    fs_rng rng0; /* its settling stream as prepared: a recomputation restarts it */
    double cpu;  /* CPU seconds of its last settling */
    fs_sdd_stats st;
    fs_sdd_reads rd;
    fs_status rc;
    fs_error err;
} pjob;

/* The window: clusters head .. head + nwin - 1 (ring slots) in flight. */
typedef struct pctx {
    fs_sdd *s;
    const fs_sdd_params *p;
    const fs_sdd_batch *b;
    int threads, fixed;
    pjob *job;
    int njob, head, nwin;
    uint64_t next; /* the next cluster to enter the window */
    int *todo;     /* slots to settle this round */
    int extend;    /* FRAGSED_EXTEND: on one thread, clusters added to every round */
    fs_sdd_worker **w;
    uint32_t *colver; /* the round whose commits last wrote each column */
    uint32_t round;
    struct ppool *pool;
    double *tcpu; /* CPU seconds of each worker's settlings in this round */
    double wait;  /* CPU seconds the calling thread watched for the round's end */
    double *load; /* scratch of round_span, one per thread */
} pctx;

/* CPU seconds of the calling thread (not counting the time it waits for a
 * core: the measure of the work whatever the machine's load). */
static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The workers of the rounds: threads - 1 of them beside the calling thread.
 * Between rounds a worker watches for the next one for up to POOL_SPIN_US
 * microseconds, and the calling thread as long for the end of the round (a
 * round's commits take tens of microseconds, and waking a sleeping thread
 * costs as much); then it sleeps on a condition variable.  The watch yields
 * the core now and then, for a machine with more threads than cores. */
#define POOL_SPIN_US 250.0

static double mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e6 * (double)ts.tv_sec + 1e-3 * (double)ts.tv_nsec;
}

typedef struct ppool {
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    pthread_t *th;
    int started;           /* worker threads running */
    uint64_t gen;          /* rounds handed out */
    _Atomic uint64_t agen; /* gen, for the polls */
    int next, n, busy;     /* next todo entry, entries, workers still in the round */
    int core_n;            /* the round's own entries (todo 0 .. core_n - 1) */
    int *runm;             /* per thread, the mass of the own entry it settles (0: none) */
    _Atomic int abusy;     /* busy, for the calling thread's watch */
    int quit;
    pctx *c;
} ppool;

static void job_settle(pctx *c, fs_sdd_worker *w, pjob *j);
static int window_extend(pctx *c, int *n, int maxm);

static inline void pool_pause(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

/* Watch for up to POOL_SPIN_US until the next round is handed out (is_gen:
 * agen differs from seen) or every worker is done with this one (abusy is 0);
 * returns whether that came. */
static int pool_watch(ppool *p, uint64_t seen, int is_gen)
{
    double until = mono_us() + POOL_SPIN_US;
    for (unsigned k = 1;; k++) {
        if (is_gen ? atomic_load(&p->agen) != seen : atomic_load(&p->abusy) == 0)
            return 1;
        pool_pause();
        if (k % 64 == 0) {
            if (mono_us() > until)
                return 0;
            if (k % 1024 == 0)
                sched_yield();
        }
    }
}

/* Settle todo entries of the round on worker w until none is left.  A worker
 * that finds none while one of the round's own entries is still being settled
 * (a large cluster, mostly) takes the next cluster into the window, if it has
 * at most a quarter of the particles of the largest such entry (the round
 * waits for it too), and settles it on the same sediment rather than wait:
 * like every other it is fixed only if it is still fresh when its turn comes,
 * so this changes the speed, never the result. */
static void pool_drain(ppool *p, int id)
{
    double t0 = thread_cpu();
    for (;;) {
        pthread_mutex_lock(&p->mu);
        p->runm[id] = 0;
        int big = 0; /* the largest own entry still being settled */
        for (int t = 0; t <= p->started; t++)
            big = p->runm[t] > big ? p->runm[t] : big;
        int q = p->next < p->n || (big > 0 && window_extend(p->c, &p->n, big / 4)) ? p->next++ : -1;
        if (q >= 0 && q < p->core_n)
            p->runm[id] = p->c->job[p->c->todo[q]].m;
        pthread_mutex_unlock(&p->mu);
        if (q < 0)
            break;
        job_settle(p->c, p->c->w[id], &p->c->job[p->c->todo[q]]);
    }
    p->c->tcpu[id] = thread_cpu() - t0;
}

typedef struct pworker {
    ppool *p;
    int id;
} pworker;

static void *pool_main(void *arg)
{
    pworker *pw = arg;
    ppool *p = pw->p;
    uint64_t seen = 0;
    for (;;) {
        pool_watch(p, seen, 1);
        pthread_mutex_lock(&p->mu);
        while (p->gen == seen && !p->quit)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit) {
            pthread_mutex_unlock(&p->mu);
            return NULL;
        }
        seen = p->gen;
        pthread_mutex_unlock(&p->mu);
        pool_drain(p, pw->id);
        pthread_mutex_lock(&p->mu);
        if (--p->busy == 0)
            pthread_cond_signal(&p->done);
        atomic_store(&p->abusy, p->busy);
        pthread_mutex_unlock(&p->mu);
    }
}

/* Settle the n todo entries with every worker, the calling thread included;
 * returns the entries settled: n and those added by idle workers (or, on one
 * thread, by FRAGSED_EXTEND). */
static int pool_round(pctx *c, int n)
{
    ppool *p = c->pool;
    if (!p || p->started == 0) {
        double t0 = thread_cpu();
        for (int x = 0; x < c->extend && window_extend(c, &n, INT_MAX); x++)
            ;
        for (int q = 0; q < n; q++)
            job_settle(c, c->w[0], &c->job[c->todo[q]]);
        c->tcpu[0] = thread_cpu() - t0;
        return n;
    }
    pthread_mutex_lock(&p->mu);
    p->next = 0;
    p->n = p->core_n = n;
    p->busy = p->started;
    atomic_store(&p->abusy, p->busy);
    p->gen++;
    atomic_store(&p->agen, p->gen);
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    pool_drain(p, 0);
    double w0 = thread_cpu();
    pool_watch(p, 0, 0);
    pthread_mutex_lock(&p->mu);
    while (p->busy > 0)
        pthread_cond_wait(&p->done, &p->mu);
    n = p->n;
    pthread_mutex_unlock(&p->mu);
    c->wait = thread_cpu() - w0; /* (waiting, not work: not on the critical path) */
    return n;
}

/* Start the threads - 1 workers (as many as can be started: the result does
 * not depend on them). */
static ppool *pool_start(pctx *c, pworker *pw)
{
    ppool *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->c = c;
    p->th = calloc((size_t)c->threads, sizeof *p->th);
    p->runm = calloc((size_t)c->threads, sizeof *p->runm);
    if (!p->th || !p->runm) {
        free(p->th);
        free(p->runm);
        free(p);
        return NULL;
    }
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    for (int t = 1; t < c->threads; t++) {
        pw[t].p = p;
        pw[t].id = t;
        if (pthread_create(&p->th[p->started], NULL, pool_main, &pw[t]))
            break;
        p->started++;
    }
    return p;
}

static void pool_stop(ppool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    for (int t = 0; t < p->started; t++)
        pthread_join(p->th[t], NULL);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->go);
    pthread_cond_destroy(&p->done);
    free(p->th);
    free(p->runm);
    free(p);
}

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

/* Prepare (once) and settle job j on worker w, on the sediment of this round. */
static void job_settle(pctx *c, fs_sdd_worker *w, pjob *j)
{
    const fs_sdd_batch *b = c->b;
    if (!j->prepared) {
        b->prepare(b->ctx, j->idx, j->body, &j->x, &j->y, &j->rng0);
        j->prepared = 1;
    }
    fs_rng r = j->rng0;
    fs_sdd_stats_init(&j->st);
    double t0 = thread_cpu();
    j->rc = fs_sdd_worker_settle(w, c->s, c->p, j->body, j->m, j->x, j->y, &r, j->out, &j->st,
                                 &j->rd, &j->err);
    j->cpu = thread_cpu() - t0;
    j->ver = c->round;
}

/* Is j's settling still the one the sequential drop would make: no column
 * that it read was written by a commit since the round it was settled in? */
static int job_fresh(const pctx *c, const pjob *j)
{
    for (size_t q = 0; q < j->rd.n; q++)
        if (c->colver[j->rd.col[q]] >= j->ver)
            return 0;
    return 1;
}

/* Fix job j (at the head) in the sediment: its settling, or, when that
 * failed or could not record its reads, the sequential drop itself (which
 * sees exactly the sediment it must). */
static fs_status job_commit(pctx *c, pjob *j, fs_sdd_stats *st, fs_error *e)
{
    fs_status rc;
    if (j->rc || j->rd.overflow) {
        fs_rng r = j->rng0;
        fs_sdd_stats_init(&j->st);
        rc = fs_sdd_drop(c->s, c->p, j->body, j->m, j->x, j->y, &r, j->out, &j->st, e);
    } else {
        rc = fs_sdd_add_cluster(c->s, j->out, j->m, e);
    }
    if (rc)
        return rc;
    for (int a = 0; a < j->m; a++)
        c->colver[fs_sdd_column(c->s, j->out + 3 * a)] = c->round;
    fs_sdd_stats_add(st, &j->st);
    return FS_OK;
}

/* Take the next cluster into the window (at its tail), to be settled. */
static fs_status window_add(pctx *c, fs_error *e)
{
    pjob *j = &c->job[(c->head + c->nwin) % c->njob];
    fs_status rc = job_setup(c, j, c->next, e);
    if (rc)
        return rc;
    j->idx = c->next++;
    j->ver = 0;
    j->extra = 0;
    j->prepared = 0;
    c->nwin++;
    return FS_OK;
}

/* An extra entry of the round (pool_drain, under the pool's lock): the next
 * cluster, if the window has room and it has at most maxm particles, as todo
 * entry *n (then *n is one more).  The round waits for it, so only a cluster
 * much smaller than the largest own one still being settled is worth it
 * (pool_drain's maxm: a quarter of that).  A cluster that cannot be set up is
 * left out: the next window_fill meets the same failure and reports it. */
static int window_extend(pctx *c, int *n, int maxm)
{
    fs_error e;
    if (c->nwin == c->njob || c->next >= c->b->count || c->b->mass(c->b->ctx, c->next) > maxm ||
        window_add(c, &e))
        return 0;
    int slot = (c->head + c->nwin - 1) % c->njob;
    c->job[slot].extra = 1;
    c->todo[(*n)++] = slot;
    return 1;
}

/* Fill the window so that k clusters are to settle (or the window is full);
 * their slots into c->todo.  Returns the number to settle. */
static int window_fill(pctx *c, int K, uint64_t *failed, fs_error *e, fs_status *rc)
{
    int n = 0;
    *rc = FS_OK;
    for (int q = 0; q < c->nwin; q++) {
        int slot = (c->head + q) % c->njob;
        if (c->job[slot].ver == 0) {
            c->job[slot].extra = 0; /* (settled again as one of the round's own) */
            c->todo[n++] = slot;
        }
    }
    while (n < K && c->nwin < c->njob && c->next < c->b->count) {
        *failed = c->next;
        if ((*rc = window_add(c, e)))
            return n;
        c->todo[n++] = (c->head + c->nwin - 1) % c->njob;
    }
    /* largest first (by mass): the round ends sooner when its longest
     * settlings start first; the order of the settlings never changes a result */
    for (int q = 1; q < n; q++) {
        int slot = c->todo[q], u = q;
        for (; u > 0 && c->job[c->todo[u - 1]].m < c->job[slot].m; u--)
            c->todo[u] = c->todo[u - 1];
        c->todo[u] = slot;
    }
    return n;
}

/* Fix the fresh clusters at the head of the window in order; mark the stale
 * ones behind them for settling again.  Returns those marked; *own those of
 * them that were not an idle worker's extras. */
static int window_commit(pctx *c, fs_sdd_stats *st, uint64_t *failed, fs_error *e, fs_status *rc,
                         int *own)
{
    *rc = FS_OK;
    while (c->nwin > 0) {
        pjob *j = &c->job[c->head];
        if (!job_fresh(c, j))
            break;
        *failed = j->idx;
        if ((*rc = job_commit(c, j, st, e)))
            return 0;
        c->head = (c->head + 1) % c->njob;
        c->nwin--;
    }
    int stale = 0;
    *own = 0;
    for (int q = 0; q < c->nwin; q++) {
        pjob *j = &c->job[(c->head + q) % c->njob];
        if (!job_fresh(c, j)) {
            j->ver = 0;
            stale++;
            *own += !j->extra;
        }
    }
    return stale;
}

/* The round's n settlings handed, in the order the workers take them, each to
 * the thread that is free first (by their own CPU times): how long the round
 * lasts with a free core per thread, whichever cores the machine gave. */
static double round_span(pctx *c, int n)
{
    const int T = c->threads;
    double span = 0;
    for (int t = 0; t < T; t++)
        c->load[t] = 0;
    for (int q = 0; q < n; q++) {
        int best = 0;
        for (int t = 1; t < T; t++)
            best = c->load[t] < c->load[best] ? t : best;
        c->load[best] += c->job[c->todo[q]].cpu;
        span = c->load[best] > span ? c->load[best] : span;
    }
    return span;
}

/* The rounds: settle the window's clusters at once, fix them in order, adapt
 * the number settled per round (K). */
static fs_status run_rounds(pctx *c, fs_sdd_stats *st, fs_sdd_pstats *ps, uint64_t *failed,
                            fs_error *e)
{
    const int T = c->threads, kmin = c->fixed ? c->fixed : 2 * T;
    const int kmax = c->fixed ? c->fixed : c->njob / 2;
    int K = c->fixed ? c->fixed : 4 * T;
    double rate = 0, target = 0.015;
    while (c->next < c->b->count || c->nwin > 0) {
        double m0 = thread_cpu();
        fs_status rc;
        int n = window_fill(c, K, failed, e, &rc);
        if (rc)
            return rc;
        c->round++; /* (below 2^32: a round fixes at least one cluster) */
        int own = n;
        n = pool_round(c, n);
        ps->extra += n - own;
        int stale_own, stale = window_commit(c, st, failed, e, &rc, &stale_own);
        if (rc)
            return rc;
        ps->rounds++;
        ps->computed += n;
        ps->recomputed += stale;
        /* the round's critical path: the calling thread's serial part (not
         * its watch for the round's end), then its settlings spread over the
         * threads */
        double serial = thread_cpu() - m0 - c->tcpu[0] - c->wait, all = serial;
        c->wait = 0;
        for (int t = 0; t < T; t++) {
            all += c->tcpu[t];
            c->tcpu[t] = 0;
        }
        ps->critical_seconds += serial + round_span(c, n);
        ps->cpu_seconds += all;
        /* K sets the round's own clusters: their conflicts adapt it (the
         * extras, far ahead in the window, go stale more often) */
        rate = 0.8 * rate + 0.2 * stale_own / (own ? own : 1);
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
    free(c->todo);
    if (c->w)
        for (int t = 0; t < c->threads; t++)
            fs_sdd_worker_destroy(c->w[t]);
    free(c->w);
    free(c->colver);
}

/* Threads and round size from the batch and the environment. */
static void ctx_mode(pctx *c, const fs_sdd_batch *b)
{
    const char *seq = getenv("FRAGSED_SEQUENTIAL"), *kf = getenv("FRAGSED_INFLIGHT");
    const char *xf = getenv("FRAGSED_EXTEND");
    c->threads = b->threads > 1 ? b->threads : 1;
    c->fixed = b->inflight > 0 ? b->inflight : 0;
    if (kf && *kf) {
        long v = strtol(kf, NULL, 10);
        c->fixed = v >= 1 && v <= 4096 ? (int)v : c->fixed;
    }
    if (xf && *xf) {
        long v = strtol(xf, NULL, 10);
        c->extend = v >= 1 && v <= 4096 ? (int)v : 0;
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
    c.njob = !rounds ? 1 : 2 * (c.fixed ? c.fixed : 32 * c.threads);
    c.job = calloc((size_t)c.njob, sizeof *c.job);
    c.todo = calloc((size_t)c.njob, sizeof *c.todo);
    fs_status rc = c.job && c.todo ? FS_OK
                                   : fs_fail(e, FS_ENOMEM, "out of memory for the deposition");
    if (!rc && rounds) {
        c.w = calloc((size_t)c.threads, sizeof *c.w);
        c.colver = calloc(fs_sdd_columns(s), sizeof *c.colver);
        if (!c.w || !c.colver)
            rc = fs_fail(e, FS_ENOMEM, "out of memory for the deposition workers");
        for (int t = 0; t < c.threads && !rc; t++)
            rc = fs_sdd_worker_create(s, &c.w[t], e);
    }
    pworker *pw = rounds ? calloc((size_t)c.threads, sizeof *pw) : NULL;
    if (!rc && rounds && c.threads > 1 && pw)
        c.pool = pool_start(&c, pw);
    c.tcpu = calloc((size_t)c.threads, sizeof *c.tcpu);
    c.load = calloc((size_t)c.threads, sizeof *c.load);
    if (!rc && (!c.tcpu || !c.load))
        rc = fs_fail(e, FS_ENOMEM, "out of memory for the deposition workers");
    double t0 = thread_cpu();
    if (!rc && rounds) {
        rc = run_rounds(&c, st, ps, failed, e);
    } else if (!rc) {
        rc = run_sequential(&c, st, failed, e);
        ps->cpu_seconds += thread_cpu() - t0;
        ps->critical_seconds += thread_cpu() - t0;
    }
    free(c.tcpu);
    free(c.load);
    pool_stop(c.pool);
    free(pw);
    ctx_free(&c);
    return rc;
}
