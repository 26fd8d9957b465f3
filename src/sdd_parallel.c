/* sdd_parallel.c: deterministic parallel deposition (sdd.h, fs_sdd_drop_batch).
 *
 * Clusters are dropped in index order, each settling on the particles of those
 * before it.  Most clusters of a wide cell never come near each other, so the
 * next clusters (a window of up to W beyond the first not yet fixed, the head)
 * are settled at once, each by one thread, on the sediment as it stands when
 * its settling begins; meanwhile the clusters at the head are fixed strictly in
 * index order by whichever thread finds the head settled.  The sediment is
 * shared (fs_sdd_share): a commit never moves or changes what a settling can
 * see, and publishes its columns last.  Each settling records the columns of
 * the neighbour grid that it read (its contact searches, falls, rolls and the
 * footprint that sets its release height), the lowest of the searches it
 * left out as lying wholly above the sediment's top (fs_sdd_reads.zlow:
 * nothing else of the sediment enters its result) and c0, the clusters fixed
 * when it began.  At its turn it is fixed as it was settled if no commit
 * after the c0-th wrote a column that it read (cver[c]: the number of the
 * last commit into column c) and the top is still below zlow; otherwise the
 * committing thread drops it again (fs_sdd_drop) on the sediment that now holds
 * everything before it.  So every cluster comes to rest where fs_sdd_drop
 * would have put it, on the sediment the sequential loop gives it: the result
 * is bit for bit the sequential one on any number of threads, whatever the
 * timing.  There is no barrier: a large cluster at the head holds up the
 * commits, not the other threads, which settle further ahead meanwhile.  A
 * settling that is stale already when it ends is settled again at once by its
 * thread (job_stale), in parallel, rather than later by the committing thread.
 *
 * A small cluster settles in about a microsecond, as long as a few round
 * trips of a cache line between two cores, so the coordination is kept to
 * few of them per cluster: a thread takes a run of clusters from the window
 * at once (up to SJ_TAKE_MAX, SJ_TAKE_MASS particles together) and hands
 * them back together, the committing thread fixes the whole run of settled
 * heads between two takings of the lock, and each count a thread writes
 * often has a cache line of its own.  Each thread announces in slot[] the
 * clusters fixed when it begins a run (each settling of the run begins on
 * as many commits or more), so that a column array replaced by a commit is freed
 * (fs_sdd_reclaim) only when no settling that may still read it runs; the
 * committing thread publishes its counts without a fence and fences once
 * per run, before it reads the announcements.  W adapts to the conflicts that cost
 * serial time (a share of the particles fixed in stale heads, dropped again
 * by the committing thread, above 1.5 % over the last W commits shrinks it,
 * below half of that grows it, within [2, 32] times the threads; the
 * settlings done again early, in parallel, do not count).  A cluster far
 * heavier than the batch's mean is settled only once it is the head (one
 * that settles for long is nearly always made stale by the commits meanwhile,
 * and dropped again alone); the lighter ones after it are settled meanwhile.
 * W and the deferral change the speed, never the result.
 * FRAGSED_SEQUENTIAL=1 in the environment forces the sequential loop,
 * FRAGSED_INFLIGHT=K a fixed W = K: on one thread the window is then
 * settled whole before its clusters are fixed (rounds of K, the conflicts
 * made deterministic for tests and for bench/conflicts.sh), or, with
 * FRAGSED_SLIDING=1 as well, the head fixed and one more cluster settled in
 * turn, so that each settling begins with K - 1 settled but unfixed before
 * it (the window of the stream, deterministic).
 */
#include "fs_assert.h"
#include "internal.h"
#include "sdd.h"
#include "sdd_common.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { SJ_TODO = 0, SJ_RUN, SJ_DONE };

/* One cluster in flight. */
typedef struct pjob {
    double *body, *buf; /* 3 cap each: the rotated body, the scratch output */
    double *out;        /* where its centres go (buf or the caller's) */
    int m, cap;
    int prepared; /* body, x, y, rng0 are set */
    int waited;   /* it was passed over to wait until it is the head (counted) */
    uint64_t idx; /* the cluster */
    int state;    /* SJ_TODO, SJ_RUN, SJ_DONE */
    uint64_t c0;  /* the clusters fixed when its settling began */
    double x, y;
    fs_rng rng0; /* its settling stream as prepared: a recomputation restarts it */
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
    int sliding;  /* (one thread, fixed W) fix one head, then settle one more, in turn */
    int64_t msum; /* the particles of the clusters taken into the window so far */
    pjob *job;
    int njob, head, nwin;
    uint64_t next; /* the next cluster to enter the window */
    fs_sdd_worker **w;
    fs_sdd_stats *st;
} pctx;

/* CPU seconds of the calling thread (not counting the time it waits for a
 * core: the measure of the work whatever the machine's load). */
static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A thread with nothing to do watches for a change for up to POOL_SPIN
 * seconds (a settling takes tens of microseconds, and waking a sleeping
 * thread costs as much), yielding the core now and then for a machine with
 * more threads than cores; then it sleeps on a condition variable. */
#define POOL_SPIN 250e-6

/* The heads one commit run fixes at most (the run goes on after it); the
 * clusters one thread takes from the window at once, at most, and the
 * particles they may hold together (the first is taken whatever its size):
 * a small cluster settles in about a microsecond, which is what taking it
 * and handing it back alone cost in round trips of the lock. */
#define SJ_RUN_MAX 64
#define SJ_TAKE_MAX 8
#define SJ_TAKE_MASS 16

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

/* Prepare (once) and settle job j on worker w, on the sediment as it is. */
static void job_settle(pctx *c, fs_sdd_worker *w, pjob *j)
{
    const fs_sdd_batch *b = c->b;
    if (!j->prepared) {
        b->prepare(b->ctx, j->idx, j->body, &j->x, &j->y, &j->rng0);
        j->prepared = 1;
    }
    fs_rng r = j->rng0;
    fs_sdd_stats_init(&j->st);
    j->rc = fs_sdd_worker_settle(w, c->s, c->p, j->body, j->m, j->x, j->y, &r, j->out, &j->st,
                                 &j->rd, &j->err);
}

/* Take the next cluster into the window (at its tail), to be settled. */
static fs_status window_add(pctx *c, fs_error *e)
{
    pjob *j = &c->job[(c->head + c->nwin) % c->njob];
    fs_status rc = job_setup(c, j, c->next, e);
    if (rc)
        return rc;
    j->idx = c->next++;
    c->msum += j->m;
    j->state = SJ_TODO;
    j->prepared = 0;
    j->waited = 0;
    c->nwin++;
    return FS_OK;
}

/* ------------------------------------------------------------ the stream */

/* The fields that threads write often, each in a cache line of its own: a
 * line shared by the lock, the watched count and the commits' count would
 * move between the cores at each of them. */
#define SJ_LINE 64
/* (slot[SJ_SLOT t]: thread t's announcement, one line each) */
#define SJ_SLOT (SJ_LINE / sizeof(uint64_t))

/* bytes zeroed bytes, starting a cache line (freed with free) */
static void *lines_zalloc(size_t bytes)
{
    void *p = NULL;
    if (posix_memalign(&p, SJ_LINE, bytes))
        return NULL;
    memset(p, 0, bytes);
    return p;
}

typedef struct sctl {
    _Alignas(SJ_LINE) pthread_mutex_t mu;
    pthread_cond_t cv;
    int sleepers;
    _Alignas(SJ_LINE) _Atomic uint64_t ev; /* changes of the window (for the watch) */
    /* clusters fixed (high 32 bits) and their particles (low 32): both below
     * 2^32, since every cluster has a particle and a sediment fewer than 2^32 */
    _Alignas(SJ_LINE) _Atomic uint64_t committed;
    _Alignas(SJ_LINE) _Atomic uint64_t *slot; /* per thread (slot[SJ_SLOT t]): c0 of its
                                               * settling; UINT64_MAX: none */
    uint64_t *cver;                           /* per column: the commit that last wrote it */
    int lazy; /* one thread, fixed W: settle the whole window first */
    /* (the fields above are read without the lock and not written while
     * the stream runs; those below, written under the lock, begin a line) */
    _Alignas(SJ_LINE) int committing;
    int stop, W, wmin, wmax;
    /* since W last changed: the commits, their particles and those of the
     * stale heads */
    int64_t gen_n, gen_mass, gen_smass;
    int64_t commits, settled, stale, occupied; /* occupied: the window summed over commits */
    int64_t deferred;                          /* jobs passed over to wait for the head */
    /* settlings found stale as they ended, and done again at once (counted
     * without the lock) */
    _Alignas(SJ_LINE) _Atomic int64_t early;
    /* a cluster that could not be set up (window_add): reported when every
     * cluster before it is fixed, as the sequential loop reports it */
    int closed;
    fs_status setup_rc;
    uint64_t setup_at;
    fs_error setup_err;
    /* per thread: CPU seconds of its part of the deposition, waits left out
     * (read at its start and end and about each wait: the thread's CPU
     * clock is a system call, too dear to read about each settling) */
    double *busy;
    fs_status rc;
    fs_error *err;
    uint64_t *failed;
    pthread_t *th;
    int started;
    pctx *c;
} sctl;

/* (under the lock) something changed: wake the watchers and sleepers */
static void stream_poke(sctl *q)
{
    atomic_fetch_add(&q->ev, 1);
    if (q->sleepers)
        pthread_cond_broadcast(&q->cv);
}

/* (under the lock) stop every thread with the failure of cluster at, unless
 * an earlier failure stopped them already */
static void stream_stop(sctl *q, fs_status rc, uint64_t at, const fs_error *e)
{
    if (!q->stop) {
        q->stop = 1;
        q->rc = rc;
        *q->failed = at;
        *q->err = *e;
    }
    stream_poke(q);
}

static void stream_fail(sctl *q, fs_status rc, uint64_t at, const fs_error *e)
{
    pthread_mutex_lock(&q->mu);
    stream_stop(q, rc, at, e);
    pthread_mutex_unlock(&q->mu);
}

/* Thread t's announcement (a cache line each). */
static inline _Atomic uint64_t *slot_of(const sctl *q, int t)
{
    return &q->slot[SJ_SLOT * (size_t)t];
}

static uint64_t stream_safe(const sctl *q)
{
    uint64_t m = UINT64_MAX;
    for (int t = 0; t < q->c->threads; t++) {
        uint64_t v = atomic_load(slot_of(q, t));
        m = v < m ? v : m;
    }
    return m;
}

/* Has a commit since job j's settling began written a column it read, or
 * fixed a particle as high as a search it left out above the top?  (By a
 * settling thread, a commit under way may be missed: the committing
 * thread's own test of the head is the one that decides.) */
static int job_stale(const sctl *q, const pjob *j)
{
    if (fs_sdd_top(q->c->s) >= j->rd.zlow)
        return 1; /* a particle fixed since reaches a search it left out */
    for (size_t k = 0; k < j->rd.n; k++)
        if (__atomic_load_n(&q->cver[j->rd.col[k]], __ATOMIC_RELAXED) > j->c0)
            return 1;
    return 0;
}

#ifdef FS_ASSERTIONS
/* (checking builds) a settling found fresh is the one fs_sdd_drop gives on
 * the sediment as it now is: settled again there by the committing thread's
 * own worker (idle while it commits), the centres and the counters equal. */
static void check_fresh(pctx *c, int id, const pjob *j)
{
    fs_sdd_worker *w = c->w[id];
    double *o = malloc(3 * sizeof(double) * (size_t)j->m);
    fs_sdd_reads rd = {0};
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    fs_rng r = j->rng0;
    fs_error e;
    fs_sdd_worker_limit(w, fs_sdd_count(c->s));
    if (o && fs_sdd_worker_settle(w, c->s, c->p, j->body, j->m, j->x, j->y, &r, o, &st, &rd, &e) ==
                 FS_OK) {
        FS_ASSERT(memcmp(o, j->out, 3 * sizeof(double) * (size_t)j->m) == 0);
        FS_ASSERT(st.events == j->st.events && st.redrops == j->st.redrops);
    }
    free(rd.col);
    free(o);
}
#endif

/* Fix job j, the head, as it was settled or dropped again (fresh: whether it
 * was fresh; the committing thread, unlocked).  Returns 0 on failure (the
 * stream stopped). */
static int commit_one(sctl *q, int id, pjob *j, int *fresh_out)
{
    pctx *c = q->c;
    (void)id; /* (its worker checks the fresh heads in checking builds) */
    const uint64_t w = (atomic_load(&q->committed) >> 32) + 1;
    fs_sdd_retire_tag(c->s, w);
    const int fresh = !j->rc && !j->rd.overflow && !job_stale(q, j);
    fs_error e;
    fs_status rc;
    if (fresh) {
#ifdef FS_ASSERTIONS
        check_fresh(c, id, j);
#endif
        rc = fs_sdd_add_cluster(c->s, j->out, j->m, &e);
    } else {
        fs_rng r = j->rng0;
        fs_sdd_stats_init(&j->st);
        rc = fs_sdd_drop(c->s, c->p, j->body, j->m, j->x, j->y, &r, j->out, &j->st, &e);
    }
    if (rc) {
        stream_fail(q, rc, j->idx, &e);
        return 0;
    }
    /* (the dilated tops the commit raised are tagged w by it, fs_sdd_versions) */
    for (int a = 0; a < j->m; a++) /* (read by job_stale meanwhile) */
        __atomic_store_n(&q->cver[fs_sdd_column(c->s, j->out + 3 * a)], w, __ATOMIC_RELAXED);
    fs_sdd_stats_add(c->st, &j->st);
    /* (a release store: no fence per commit; stream_commit fences once per
     * run before it reads the announcements) */
    atomic_store_explicit(&q->committed, w << 32 | (uint64_t)fs_sdd_count(c->s),
                          memory_order_release);
    *fresh_out = fresh;
    return 1;
}

/* (under the lock) the head fixed (fresh: as it was settled) leaves the
 * window; W follows the share of the particles fixed that came in stale
 * heads (what the committing thread drops again alone costs about as much as
 * their particles; by counts, a window of many light clusters and a few
 * heavy ones shrank for cheap drops again). */
static void window_advance(sctl *q, int fresh)
{
    pctx *c = q->c;
    const int m = c->job[c->head].m;
    q->commits++;
    q->stale += !fresh;
    q->settled += !fresh; /* (the drop again) */
    q->occupied += c->nwin;
    c->head = (c->head + 1) % c->njob;
    c->nwin--;
    q->gen_n++;
    q->gen_mass += m;
    q->gen_smass += fresh ? 0 : m;
    if (q->gen_n >= q->W && q->wmin < q->wmax) {
        double rate = (double)q->gen_smass / (double)q->gen_mass;
        if (rate > 0.015 && q->W > q->wmin)
            q->W = q->W * 3 / 4 > q->wmin ? q->W * 3 / 4 : q->wmin;
        else if (rate < 0.0075 && q->W < q->wmax)
            q->W = q->W + q->W / 4 + 1 < q->wmax ? q->W + q->W / 4 + 1 : q->wmax;
        q->gen_n = q->gen_mass = q->gen_smass = 0;
    }
}

/* Fix the heads while they are settled (the committing thread id, unlocked):
 * the run of settled clusters at the head of the window, one after the
 * other, with the lock taken once before the run and once after it (a
 * settling of a single particle takes about as long as a round trip of the
 * lock between two cores). */
static void stream_commit(sctl *q, int id)
{
    pctx *c = q->c;
    const int one = q->lazy && c->sliding; /* (one head, then one more settling) */
    for (;;) {
        pthread_mutex_lock(&q->mu);
        int run = 0;
        while (!q->stop && run < c->nwin && (run == 0 || !one) &&
               c->job[(c->head + run) % c->njob].state == SJ_DONE)
            run++;
        pthread_mutex_unlock(&q->mu);
        if (run == 0)
            return;
        int fresh[SJ_RUN_MAX], done = 0;
        if (run > SJ_RUN_MAX)
            run = SJ_RUN_MAX;
        while (done < run && commit_one(q, id, &c->job[(c->head + done) % c->njob], &fresh[done]))
            done++;
        /* the arrays replaced by the run's commits are freed once no
         * settling that began before them runs: the fence orders the
         * counts published above before the reads of the announcements,
         * as stream_announce orders its announcement before its read of
         * the count (one of the two sees the other) */
        atomic_thread_fence(memory_order_seq_cst);
        fs_sdd_reclaim(c->s, stream_safe(q));
        pthread_mutex_lock(&q->mu);
        for (int k = 0; k < done; k++)
            window_advance(q, fresh[k]);
        stream_poke(q);
        pthread_mutex_unlock(&q->mu);
        if (done < run || one)
            return;
    }
}

/* (under the lock) is job j one that waits to be the head before it is
 * settled?  A cluster of more than 25 times the mean mass of the clusters
 * taken into the window so far (none of a batch of equal clusters) settles
 * for long, reading many columns, so that the commits made meanwhile nearly
 * always leave it stale, and the committing thread then drops it again
 * alone: settled as the head it is settled once, while the other threads
 * settle the lighter ones after it.  (In a 3D cycle at L = 128, ell = 32,
 * mean mass 46, the 1426 clusters above 1000 particles took 53 % of the
 * deposition, and two threads were slower than one until they waited:
 * bench/README.md.)  Not in the deterministic windows of FRAGSED_INFLIGHT on
 * one thread. */
static inline int deferred(sctl *q, pjob *j)
{
    const pctx *c = q->c;
    if (q->lazy || !((double)j->m * (double)c->next > 25.0 * (double)c->msum))
        return 0;
    q->deferred += !j->waited;
    j->waited = 1;
    return 1;
}

/* (under the lock) the lowest cluster of the window still to settle (one
 * that is deferred only when it is the head), or the next ones into the
 * window until one need not wait; NULL when there is none (or on failure). */
static pjob *stream_pick(sctl *q)
{
    pctx *c = q->c;
    for (int k = 0; k < c->nwin; k++) {
        pjob *j = &c->job[(c->head + k) % c->njob];
        if (j->state == SJ_TODO && (k == 0 || !deferred(q, j)))
            return j;
    }
    for (;;) {
        if (q->closed || c->nwin >= q->W || c->nwin >= c->njob || c->next >= c->b->count)
            return NULL;
        uint64_t at = c->next;
        fs_status rc = window_add(c, &q->setup_err);
        if (rc) {
            q->closed = 1;
            q->setup_rc = rc;
            q->setup_at = at;
            stream_poke(q);
            return NULL;
        }
        pjob *j = &c->job[(c->head + c->nwin - 1) % c->njob]; /* (SJ_TODO) */
        if (c->nwin == 1 || !deferred(q, j))
            return j;
    }
}

/* Announce in slot[id] the clusters fixed now, checking that nothing was
 * fixed meanwhile: the arrays that a settling beginning now, or on a later
 * count, may read stay allocated until the announcement is withdrawn. */
static void stream_announce(sctl *q, int id)
{
    uint64_t g = atomic_load(&q->committed);
    for (;;) {
        atomic_store(slot_of(q, id), g >> 32);
        uint64_t g2 = atomic_load(&q->committed);
        if (g2 == g)
            return;
        g = g2;
    }
}

/* Settle job j on the sediment as it is (the thread announced as many
 * commits or fewer); again at once while commits made during the settling
 * leave it stale, so that fewer heads are dropped again by the committing
 * thread alone. */
static void stream_settle(sctl *q, int id, pjob *j)
{
    pctx *c = q->c;
    for (;;) {
        const uint64_t g = atomic_load_explicit(&q->committed, memory_order_acquire);
        j->c0 = g >> 32;
        fs_sdd_worker_limit(c->w[id], (size_t)(g & 0xffffffffu));
        job_settle(c, c->w[id], j);
        if (q->lazy || j->rc || j->rd.overflow || !job_stale(q, j))
            return;
        atomic_fetch_add(&q->early, 1);
    }
}

/* (under the lock) the clusters this thread settles next, in window order:
 * j (still to settle) and those right after it that are still to settle,
 * taken into the window when they are new, up to SJ_TAKE_MAX and
 * SJ_TAKE_MASS particles, and to a share of W that leaves the other threads
 * their part (one in the sliding window of FRAGSED_SLIDING).  Marks them as
 * running; returns how many. */
static int stream_take(sctl *q, pjob *j, pjob **run)
{
    pctx *c = q->c;
    int most = q->lazy && c->sliding ? 1 : q->W / (2 * c->threads);
    most = most < 1 ? 1 : (most > SJ_TAKE_MAX ? SJ_TAKE_MAX : most);
    int n = 0, mass = 0;
    int k = (int)(((j - c->job) - c->head + c->njob) % c->njob); /* (its place in the window) */
    for (;;) {
        j->state = SJ_RUN;
        q->settled++;
        run[n++] = j;
        mass += j->m;
        if (n == most || mass >= SJ_TAKE_MASS)
            return n;
        /* the next one: in the window, or new (every one before it is taken, or
         * waits to be the head) */
        if (++k < c->nwin) {
            j = &c->job[(c->head + k) % c->njob];
            if (j->state != SJ_TODO || deferred(q, j))
                return n;
        } else if (!(j = stream_pick(q))) {
            return n;
        }
        if (mass + j->m > SJ_TAKE_MASS)
            return n;
    }
}

static void stream_work(sctl *q, int id)
{
    pctx *c = q->c;
    const double cpu0 = thread_cpu();
    double waited = 0;
    pthread_mutex_lock(&q->mu);
    for (;;) {
        if (q->closed && c->nwin == 0)
            stream_stop(q, q->setup_rc, q->setup_at, &q->setup_err);
        if (q->stop || (c->nwin == 0 && c->next >= c->b->count))
            break;
        pjob *j = q->lazy ? stream_pick(q) : NULL;
        if (!j && !q->committing && c->nwin > 0 && c->job[c->head].state == SJ_DONE) {
            q->committing = 1;
            pthread_mutex_unlock(&q->mu);
            stream_commit(q, id);
            pthread_mutex_lock(&q->mu);
            q->committing = 0;
            stream_poke(q);
            continue;
        }
        if (!j)
            j = stream_pick(q);
        if (!j && q->closed && c->nwin == 0)
            continue; /* (a setup failed with the window empty: stop, not wait) */
        if (j) {
            pjob *run[SJ_TAKE_MAX];
            const int n = stream_take(q, j, run);
            pthread_mutex_unlock(&q->mu);
            /* one announcement for the run: it holds for each of its
             * settlings, which begin on as many commits or more */
            stream_announce(q, id);
            for (int k = 0; k < n; k++)
                stream_settle(q, id, run[k]);
            /* (release: a committer that still sees the announcement frees less) */
            atomic_store_explicit(slot_of(q, id), UINT64_MAX, memory_order_release);
            pthread_mutex_lock(&q->mu);
            for (int k = 0; k < n; k++)
                run[k]->state = SJ_DONE;
            stream_poke(q);
            continue;
        }
        const uint64_t seen = atomic_load(&q->ev);
        pthread_mutex_unlock(&q->mu);
        const double w0 = thread_cpu();
        double until = fs_now() + POOL_SPIN;
        for (unsigned k = 1; atomic_load(&q->ev) == seen; k++) {
            fs_sdd_spin_pause();
            if (k % 64 == 0 && fs_now() > until)
                break;
            if (k % 1024 == 0)
                sched_yield();
        }
        pthread_mutex_lock(&q->mu);
        q->sleepers++;
        while (atomic_load(&q->ev) == seen)
            pthread_cond_wait(&q->cv, &q->mu);
        q->sleepers--;
        waited += thread_cpu() - w0;
    }
    stream_poke(q);
    pthread_mutex_unlock(&q->mu);
    q->busy[id] = thread_cpu() - cpu0 - waited;
}

typedef struct sworker {
    sctl *q;
    int id;
} sworker;

static void *stream_main(void *arg)
{
    sworker *sw = arg;
    stream_work(sw->q, sw->id);
    return NULL;
}

static fs_status run_stream(pctx *c, fs_sdd_pstats *ps, uint64_t *failed, fs_error *e)
{
    const int T = c->threads;
    sctl q = {.c = c, .err = e, .failed = failed};
    q.slot = lines_zalloc((size_t)T * SJ_LINE);
    q.cver = calloc(fs_sdd_columns(c->s), sizeof *q.cver);
    q.busy = calloc((size_t)T, sizeof *q.busy);
    q.th = calloc((size_t)T, sizeof *q.th);
    sworker *sw = calloc((size_t)T, sizeof *sw);
    if (!q.slot || !q.cver || !q.busy || !q.th || !sw) {
        free(q.slot);
        free(q.cver);
        free(q.busy);
        free(q.th);
        free(sw);
        return fs_fail(e, FS_ENOMEM, "out of memory for the deposition workers");
    }
    fs_sdd_versions(c->s, q.cver);
    for (int t = 0; t < T; t++)
        atomic_store(slot_of(&q, t), UINT64_MAX);
    atomic_store(&q.committed, (uint64_t)fs_sdd_count(c->s)); /* (none fixed yet) */
    q.wmin = c->fixed ? c->fixed : 2 * T;
    q.wmax = c->fixed ? c->fixed : c->njob;
    q.W = c->fixed ? c->fixed : 4 * T;
    q.lazy = T == 1;
    pthread_mutex_init(&q.mu, NULL);
    pthread_cond_init(&q.cv, NULL);
    fs_sdd_share(c->s, 1);
    for (int t = 1; t < T; t++) {
        sw[t].q = &q;
        sw[t].id = t;
        if (pthread_create(&q.th[q.started], NULL, stream_main, &sw[t]))
            break;
        q.started++;
    }
    stream_work(&q, 0);
    for (int t = 0; t < q.started; t++)
        pthread_join(q.th[t], NULL);
    fs_sdd_share(c->s, 0);
    pthread_mutex_destroy(&q.mu);
    pthread_cond_destroy(&q.cv);
    double all = 0, most = 0;
    for (int t = 0; t < T; t++) {
        all += q.busy[t];
        most = q.busy[t] > most ? q.busy[t] : most;
    }
    ps->cpu_seconds += all;
    ps->critical_seconds += most;
    /* no rounds: the rounds of the mean window that the settlings amount to,
     * so that computed / rounds is the clusters in flight */
    const int64_t early = atomic_load(&q.early), all_settled = q.settled + early;
    ps->computed += all_settled;
    ps->recomputed += q.stale + early;
    ps->deferred += q.deferred;
    if (q.commits > 0 && q.occupied > 0)
        ps->rounds += (int64_t)((double)all_settled * (double)q.commits / (double)q.occupied + 0.5);
    ps->rounds += ps->rounds == 0 && all_settled > 0;
    fs_sdd_versions(c->s, NULL);
    free(q.slot);
    free(q.cver);
    free(q.busy);
    free(q.th);
    free(sw);
    return q.rc;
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
}

/* Threads and window from the batch and the environment. */
static void ctx_mode(pctx *c, const fs_sdd_batch *b)
{
    const char *seq = getenv("FRAGSED_SEQUENTIAL"), *kf = getenv("FRAGSED_INFLIGHT"),
               *sl = getenv("FRAGSED_SLIDING");
    c->threads = b->threads > 1 ? b->threads : 1;
    c->fixed = b->inflight > 0 ? b->inflight : 0;
    if (kf && *kf) {
        long v = strtol(kf, NULL, 10);
        c->fixed = v >= 1 && v <= 4096 ? (int)v : c->fixed;
    }
    c->sliding = sl && !strcmp(sl, "1");
    if (seq && !strcmp(seq, "1")) {
        c->threads = 1;
        c->fixed = 0;
    }
}

fs_status fs_sdd_drop_batch(fs_sdd *s, const fs_sdd_params *p, const fs_sdd_batch *b,
                            fs_sdd_stats *st, fs_sdd_pstats *ps, uint64_t *failed, fs_error *e)
{
    pctx c = {.s = s, .p = p, .b = b, .st = st};
    fs_sdd_pstats ign;
    uint64_t fi;
    ps = ps ? ps : &ign;
    failed = failed ? failed : &fi;
    *failed = 0;
    ctx_mode(&c, b);
    const int stream = c.threads > 1 || c.fixed > 0;
    c.njob = !stream ? 1 : (c.fixed ? c.fixed : 32 * c.threads);
    c.job = calloc((size_t)c.njob, sizeof *c.job);
    fs_status rc = c.job ? FS_OK : fs_fail(e, FS_ENOMEM, "out of memory for the deposition");
    if (!rc && stream) {
        c.w = calloc((size_t)c.threads, sizeof *c.w);
        if (!c.w)
            rc = fs_fail(e, FS_ENOMEM, "out of memory for the deposition workers");
        for (int t = 0; t < c.threads && !rc; t++)
            rc = fs_sdd_worker_create(s, &c.w[t], e);
    }
    if (!rc && stream) {
        rc = run_stream(&c, ps, failed, e);
    } else if (!rc) {
        const double t0 = thread_cpu();
        rc = run_sequential(&c, st, failed, e);
        const double cpu = thread_cpu() - t0; /* (one thread: all of it critical) */
        ps->cpu_seconds += cpu;
        ps->critical_seconds += cpu;
    }
    ctx_free(&c);
    return rc;
}
