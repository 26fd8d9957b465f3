/* test_sdd_parallel.c: the parallel deposition (fs_sdd_drop_batch, the
 * workers of sdd.h) gives the sequential sediment bit for bit: centres,
 * their order and the engine's counters, in both dimensions, on 1 to 4
 * threads, with the round size adapted or forced so large in a narrow cell
 * that most settlings conflict and are settled again, and with a few heavy
 * clusters among light ones, which wait until they are the head; and the
 * 3D dilated tops, read ids of their own. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "sdd.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Clusters of 1 to 4 particles in a row (spacing 1), each rotated at random
 * and placed at random: cluster i from its own keyed streams. */
typedef struct tb {
    int dim;
    double L;
    uint64_t seed;
} tb;

static int tb_mass(void *ctx, uint64_t i)
{
    (void)ctx;
    return 1 + (int)(i % 4);
}

/* Cluster i of t, its m particles in body (centred on their mean): rotated
 * and placed from its streams. */
static void place_body(const tb *t, uint64_t i, int m, double *body, double *x, double *y,
                       fs_rng *settle)
{
    fs_rng r = fs_rng_key(t->seed, 0, FS_RNG_TEST, i);
    fs_sdd_random_rotation(t->dim, &r, body, m);
    *x = t->L * fs_rng_uniform(&r);
    *y = t->dim == 3 ? t->L * fs_rng_uniform(&r) : 0;
    *settle = fs_rng_key(t->seed, 1, FS_RNG_TEST, i);
}

/* Cluster i of t: a rod of m particles, rotated and placed from its streams. */
static void rod(const tb *t, uint64_t i, int m, double *body, double *x, double *y, fs_rng *settle)
{
    for (int k = 0; k < m; k++) {
        body[3 * k] = k - 0.5 * (m - 1);
        body[3 * k + 1] = 0;
        body[3 * k + 2] = 0;
    }
    place_body(t, i, m, body, x, y, settle);
}

static void tb_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *settle)
{
    rod(ctx, i, tb_mass(ctx, i), body, x, y, settle);
}

/* The sediment of count clusters dropped one by one (fs_sdd_drop). */
static fs_sdd *sequential(const tb *t, uint64_t count, fs_sdd_stats *st)
{
    fs_sdd *s = NULL;
    fs_error e;
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    assert_int_equal(fs_sdd_create(t->dim, t->L, 16, &s, &e), FS_OK);
    fs_sdd_stats_init(st);
    double body[12], out[12];
    for (uint64_t i = 0; i < count; i++) {
        double x, y;
        fs_rng r;
        tb_prepare((void *)t, i, body, &x, &y, &r);
        assert_int_equal(fs_sdd_drop(s, &p, body, tb_mass(NULL, i), x, y, &r, out, st, &e), FS_OK);
    }
    return s;
}

/* The sediment of the clusters of b dropped by fs_sdd_drop_batch in the cell of t. */
static fs_sdd *run_batch(const tb *t, const fs_sdd_batch *b, fs_sdd_stats *st, fs_sdd_pstats *ps)
{
    fs_sdd *s = NULL;
    fs_error e;
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    assert_int_equal(fs_sdd_create(t->dim, t->L, 16, &s, &e), FS_OK);
    fs_sdd_stats_init(st);
    memset(ps, 0, sizeof *ps);
    uint64_t failed = 99;
    if (fs_sdd_drop_batch(s, &p, b, st, ps, &failed, &e))
        fail_msg("batch failed at cluster %llu: %s", (unsigned long long)failed, e.msg);
    return s;
}

static fs_sdd *batch(const tb *t, uint64_t count, int threads, int inflight, fs_sdd_stats *st,
                     fs_sdd_pstats *ps)
{
    const fs_sdd_batch b = {.count = count,
                            .mass = tb_mass,
                            .prepare = tb_prepare,
                            .ctx = (void *)t,
                            .threads = threads,
                            .inflight = inflight};
    return run_batch(t, &b, st, ps);
}

static void assert_same(const fs_sdd *a, const fs_sdd *b, const fs_sdd_stats *sa,
                        const fs_sdd_stats *sb)
{
    assert_int_equal(fs_sdd_count(a), fs_sdd_count(b));
    for (size_t i = 0; i < fs_sdd_count(a); i++) {
        double p[3], q[3];
        fs_sdd_position(a, i, p);
        fs_sdd_position(b, i, q);
        if (memcmp(p, q, sizeof p))
            fail_msg("particle %zu: (%.17g %.17g %.17g) != (%.17g %.17g %.17g)", i, p[0], p[1],
                     p[2], q[0], q[1], q[2]);
    }
    assert_int_equal(sa->drops, sb->drops);
    assert_int_equal(sa->events, sb->events);
    assert_int_equal(sa->falls, sb->falls);
    assert_int_equal(sa->rolls1, sb->rolls1);
    assert_int_equal(sa->rolls2, sb->rolls2);
    assert_int_equal(sa->frustrated_steps, sb->frustrated_steps);
    assert_int_equal(sa->tilts + sa->stalls + sa->redrops, sb->tilts + sb->stalls + sb->redrops);
    assert_int_equal(sa->ground, sb->ground);
    assert_true(memcmp(&sa->max_rise, &sb->max_rise, sizeof sa->max_rise) == 0);
    assert_true(memcmp(&sa->min_dist, &sb->min_dist, sizeof sa->min_dist) == 0);
}

/* A wide cell (few conflicts, the window adapted) and a narrow one with 48
 * clusters in flight (most of them settled again), on 1, 2, 4 and 3 threads
 * (on one thread the window of 8 or 48 is settled whole, then fixed). */
static void same_as_sequential(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        const double Ls[2] = {dim == 3 ? 24 : 200, dim == 3 ? 6 : 10};
        for (int w = 0; w < 2; w++) {
            const tb t = {dim, Ls[w], 11 + (uint64_t)w};
            const uint64_t count = dim == 3 ? 400 : 600;
            fs_sdd_stats s0, s1;
            fs_sdd_pstats ps;
            fs_sdd *ref = sequential(&t, count, &s0);
            assert_int_equal(s0.drops, (int64_t)count);
            const int threads[4] = {1, 2, 4, 3};
            for (int k = 0; k < 4; k++) {
                int inflight = w == 1 ? 48 : (threads[k] == 1 ? 8 : 0);
                fs_sdd *s = batch(&t, count, threads[k], inflight, &s1, &ps);
                assert_same(ref, s, &s0, &s1);
                assert_true(ps.rounds > 0 && ps.computed >= (int64_t)count);
                /* every settling is either fixed or settled again */
                assert_int_equal(ps.computed - ps.recomputed, (int64_t)count);
                /* the narrow cell: conflicts must have happened (on one
                 * thread, where the window is settled whole; on more their
                 * number depends on the timing, settle_across_commit forces one) */
                if (w == 1 && threads[k] == 1)
                    assert_true(ps.recomputed > (int64_t)count / 4);
                fs_sdd_destroy(s);
            }
            /* one thread, no forced round size: the sequential loop itself */
            fs_sdd *s = batch(&t, count, 1, 0, &s1, &ps);
            assert_same(ref, s, &s0, &s1);
            assert_int_equal(ps.rounds, 0);
            fs_sdd_destroy(s);
            fs_sdd_destroy(ref);
        }
    }
}

/* One thread with a fixed window of K, in rounds (the window settled whole,
 * then fixed) and sliding (FRAGSED_SLIDING=1: the head fixed, then one more
 * settled): both give the sequential sediment; in rounds about (K + 1) / 2
 * clusters are in flight at a commit, sliding nearly K, so that sliding
 * settles more again. */
static void sliding_window(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        const tb t = {dim, dim == 3 ? 8 : 40, 21};
        const uint64_t count = 300;
        const int K = 8;
        fs_sdd_stats s0, s1;
        fs_sdd_pstats pr, psl;
        fs_sdd *ref = sequential(&t, count, &s0);
        fs_sdd *a = batch(&t, count, 1, K, &s1, &pr);
        assert_same(ref, a, &s0, &s1);
        setenv("FRAGSED_SLIDING", "1", 1);
        fs_sdd *b = batch(&t, count, 1, K, &s1, &psl);
        unsetenv("FRAGSED_SLIDING");
        assert_same(ref, b, &s0, &s1);
        const double in_rounds = (double)pr.computed / (double)pr.rounds;
        const double in_sliding = (double)psl.computed / (double)psl.rounds;
        assert_true(in_rounds > 0.4 * K && in_rounds < 0.7 * K);
        assert_true(in_sliding > 0.9 * K && in_sliding <= K);
        assert_true(psl.recomputed > pr.recomputed);
        assert_int_equal(psl.computed - psl.recomputed, (int64_t)count);
        fs_sdd_destroy(a);
        fs_sdd_destroy(b);
        fs_sdd_destroy(ref);
    }
}

/* Cluster 57 has no particles: every path stops there, with the same error
 * and the sediment of the 57 before it (the window never passes it), also
 * when the window is empty as its setup fails (one thread, a window of 1). */
static int bad_mass(void *ctx, uint64_t i) { return i == 57 ? 0 : tb_mass(ctx, i); }

static void bad_cluster(void **state)
{
    (void)state;
    const tb t = {3, 24, 3};
    for (int v = 0; v < 5; v++) {
        const int threads = v <= 1 || v == 4 ? 1 : v, inflight = v == 1 ? 8 : (v == 4 ? 1 : 0);
        fs_sdd *s = NULL;
        fs_error e;
        fs_sdd_params p;
        fs_sdd_params_default(&p);
        assert_int_equal(fs_sdd_create(3, t.L, 16, &s, &e), FS_OK);
        fs_sdd_stats st;
        fs_sdd_pstats ps;
        fs_sdd_stats_init(&st);
        const fs_sdd_batch b = {.count = 200,
                                .mass = bad_mass,
                                .prepare = tb_prepare,
                                .ctx = (void *)&t,
                                .threads = threads,
                                .inflight = inflight};
        uint64_t failed = 0;
        assert_int_equal(fs_sdd_drop_batch(s, &p, &b, &st, &ps, &failed, &e), FS_EINVAL);
        assert_int_equal(failed, 57);
        assert_non_null(strstr(e.msg, "at least one particle"));
        size_t want = 0;
        for (uint64_t i = 0; i < 57; i++)
            want += (size_t)tb_mass(NULL, i);
        assert_int_equal(fs_sdd_count(s), want);
        fs_sdd_destroy(s);
    }
}

/* A settling that runs across a commit, forced at an exact point on two and
 * four threads: clusters 0 and 1 are rods of 9 dropped at the same place (1
 * lands on 0).  The preparation of 0 waits until 1's has begun (so two threads
 * hold them, and 1's settling began, its count of fixed clusters taken,
 * before 0 was fixed), and 1's waits until some thread has asked for the mass
 * of cluster W0, which the window (W0 clusters at the start) reaches only once
 * 0 is fixed.  So 0 was written into the columns that 1 reads while 1 was
 * being settled: 1 must be found stale and dropped again, and the sediment is
 * the sequential one.  (The waits' 10 s bound exists only so that a broken
 * path fails instead of hanging.) */
typedef struct xb {
    tb t;
    int wait;               /* the mass asked for beyond which 1 goes on (0: no waits) */
    _Atomic uint64_t asked; /* 1 + the highest cluster whose mass was asked for */
    _Atomic int started1;   /* the preparation of 1 has begun */
    _Atomic int late;       /* waits that ran out */
} xb;

static int xb_m(uint64_t i) { return i < 2 ? 9 : 1 + (int)(i % 2); }

/* *asked = max(*asked, i + 1): the mass of cluster i was asked for. */
static void note_asked(_Atomic uint64_t *asked, uint64_t i)
{
    uint64_t a = atomic_load(asked);
    while (a < i + 1 && !atomic_compare_exchange_weak(asked, &a, i + 1))
        ;
}

static int xb_mass(void *ctx, uint64_t i)
{
    note_asked(&((xb *)ctx)->asked, i);
    return xb_m(i);
}

/* Wait (bounded) until *u (or *f) >= v; a wait that runs out counts in *late. */
static void wait_for(_Atomic uint64_t *u, _Atomic int *f, uint64_t v, _Atomic int *late)
{
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    while (u ? atomic_load(u) < v : (uint64_t)atomic_load(f) < v) {
        clock_gettime(CLOCK_MONOTONIC, &t1);
        if (t1.tv_sec - t0.tv_sec > 10) {
            atomic_fetch_add(late, 1);
            return;
        }
    }
}

static void xb_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *settle)
{
    xb *b = ctx;
    if (b->wait && i == 0)
        wait_for(NULL, &b->started1, 1, &b->late);
    if (b->wait && i == 1) {
        atomic_store(&b->started1, 1);
        wait_for(&b->asked, NULL, (uint64_t)b->wait + 1, &b->late);
    }
    rod(&b->t, i < 2 ? 0 : i, xb_m(i), body, x, y, settle);
}

static fs_sdd *xb_run(xb *x, uint64_t count, int threads, fs_sdd_stats *st, fs_sdd_pstats *ps)
{
    const fs_sdd_batch b = {
        .count = count, .mass = xb_mass, .prepare = xb_prepare, .ctx = x, .threads = threads};
    return run_batch(&x->t, &b, st, ps);
}

static void settle_across_commit(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        const uint64_t count = 300;
        xb ref = {.t = {dim, dim == 3 ? 40 : 400, 31}};
        fs_sdd_stats s0, s1;
        fs_sdd_pstats ps;
        fs_sdd *r = xb_run(&ref, count, 1, &s0, &ps); /* the sequential loop */
        assert_int_equal(ps.rounds, 0);
        for (int threads = 2; threads <= 4; threads += 2) {
            xb x = {.t = ref.t, .wait = 4 * threads}; /* the window at the start */
            fs_sdd *s = xb_run(&x, count, threads, &s1, &ps);
            assert_same(r, s, &s0, &s1);
            assert_int_equal(atomic_load(&x.late), 0);
            assert_true(ps.recomputed >= 1);
            assert_int_equal(ps.computed - ps.recomputed, (int64_t)count);
            fs_sdd_destroy(s);
        }
        fs_sdd_destroy(r);
    }
}

/* Heavy clusters among light ones wait until they are the head.  Single
 * particles, but clusters 60 and 130 are cubes of 4 x 4 x 4 (2D: squares of
 * 8 x 8), 64 particles: when cluster 60 is taken into the window, the mean
 * mass so far is 124 / 61, and 64 is above 25 times that.  The preparation of
 * cluster 0 waits until the mass of cluster 60 has been asked for, so that 60
 * joins a window whose head is 0 (a fixed window of 64 on 2 and 4 threads):
 * it must wait (pstats.deferred), and the sediment is the sequential one.
 * The rods of 1 to 4 particles of tb (mean 2.5) never wait, nor does a
 * fixed window on one thread.  (The wait's 10 s bound exists only so that a
 * broken path fails instead of hanging.) */
typedef struct hb {
    tb t;
    int wait;               /* 1: cluster 0 waits for the mass of 60 to be asked for */
    _Atomic uint64_t asked; /* 1 + the highest cluster whose mass was asked for */
    _Atomic int late;
} hb;

static int hb_m(uint64_t i) { return i == 60 || i == 130 ? 64 : 1; }

static int hb_mass(void *ctx, uint64_t i)
{
    note_asked(&((hb *)ctx)->asked, i);
    return hb_m(i);
}

static void hb_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *settle)
{
    hb *h = ctx;
    if (h->wait && i == 0)
        wait_for(&h->asked, NULL, 61, &h->late);
    const int m = hb_m(i);
    if (m == 1) {
        rod(&h->t, i, 1, body, x, y, settle);
        return;
    }
    for (int k = 0; k < m; k++) {
        const int three = h->t.dim == 3;
        body[3 * k] = three ? k % 4 - 1.5 : k % 8 - 3.5;
        body[3 * k + 1] = three ? k / 4 % 4 - 1.5 : 0;
        body[3 * k + 2] = three ? k / 16 - 1.5 : k / 8 - 3.5;
    }
    place_body(&h->t, i, m, body, x, y, settle);
}

static void heavy_clusters_wait(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        const uint64_t count = 200;
        hb ref = {.t = {dim, dim == 3 ? 24 : 200, 41}};
        fs_sdd_stats s0, s1;
        fs_sdd_pstats ps;
        const fs_sdd_batch b0 = {
            .count = count, .mass = hb_mass, .prepare = hb_prepare, .ctx = &ref, .threads = 1};
        fs_sdd *r = run_batch(&ref.t, &b0, &s0, &ps); /* the sequential loop */
        assert_int_equal(fs_sdd_count(r), count - 2 + 2 * 64);
        assert_int_equal(ps.deferred, 0);
        for (int threads = 2; threads <= 4; threads += 2) {
            hb h = {.t = ref.t, .wait = 1};
            const fs_sdd_batch b = {.count = count,
                                    .mass = hb_mass,
                                    .prepare = hb_prepare,
                                    .ctx = &h,
                                    .threads = threads,
                                    .inflight = 64};
            fs_sdd *s = run_batch(&h.t, &b, &s1, &ps);
            assert_same(r, s, &s0, &s1);
            assert_int_equal(atomic_load(&h.late), 0);
            assert_true(ps.deferred >= 1 && ps.deferred <= 2);
            assert_int_equal(ps.computed - ps.recomputed, (int64_t)count);
            fs_sdd_destroy(s);
        }
        /* one thread, a fixed window: settled whole, nothing waits */
        hb h1 = {.t = ref.t};
        const fs_sdd_batch b1 = {.count = count,
                                 .mass = hb_mass,
                                 .prepare = hb_prepare,
                                 .ctx = &h1,
                                 .threads = 1,
                                 .inflight = 64};
        fs_sdd *s = run_batch(&h1.t, &b1, &s1, &ps);
        assert_same(r, s, &s0, &s1);
        assert_int_equal(ps.deferred, 0);
        fs_sdd_destroy(s);
        fs_sdd_destroy(r);
        /* equal-ish clusters (rods of 1 to 4) on two threads: none waits */
        const tb t = {dim, dim == 3 ? 24 : 200, 43};
        s = batch(&t, 300, 2, 0, &s1, &ps);
        assert_int_equal(ps.deferred, 0);
        fs_sdd_destroy(s);
    }
}

/* A settling leaves out the searches that lie wholly above the sediment's top
 * as it began, and reads no column for them: it must be found stale when a
 * commit since reaches their height.  2D, one disk fixed at x = 10 on the
 * floor.  Cluster 0 is a tower of 3 standing on the floor at x = 14.33 (its
 * top at 2.5); cluster 1, a rod of 5 tilted 0.02 from upright, lands on the
 * fixed disk and tips towards the tower, so that in the sequential order its
 * upper end comes to rest on the tower's top.  Settled on the sediment
 * without the tower (one thread, a window of 2: both settle first), its
 * upper disks sweep over the tower's columns higher than anything there was,
 * so that only the rule of the top (fs_sdd_reads.zlow) finds it stale; without
 * it, cluster 1 would be fixed through the tower.  The same in 3D, in the
 * plane y = 10. */
static int at_mass(void *ctx, uint64_t i)
{
    (void)ctx;
    return i == 0 ? 3 : 5;
}

static void at_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *settle)
{
    const int dim = *(const int *)ctx;
    const int m = at_mass(NULL, i);
    const double tilt = i == 0 ? 0 : 0.02;
    for (int k = 0; k < m; k++) {
        double u = k - 0.5 * (m - 1);
        body[3 * k] = u * sin(tilt);
        body[3 * k + 1] = 0;
        body[3 * k + 2] = u * cos(tilt);
    }
    *x = i == 0 ? 14.33 : 10.71;
    *y = dim == 3 ? 10 : 0;
    *settle = fs_rng_key(1, 1, FS_RNG_TEST, i);
}

static fs_sdd *at_run(int dim, int threads, int inflight, fs_sdd_stats *st, fs_sdd_pstats *ps)
{
    fs_sdd *s = NULL;
    fs_error e;
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    assert_int_equal(fs_sdd_create(dim, 40, 16, &s, &e), FS_OK);
    const double fixed[3] = {10, dim == 3 ? 10 : 0, 0.5};
    assert_int_equal(fs_sdd_add_fixed(s, fixed, &e), FS_OK);
    fs_sdd_stats_init(st);
    memset(ps, 0, sizeof *ps);
    const fs_sdd_batch b = {.count = 2,
                            .mass = at_mass,
                            .prepare = at_prepare,
                            .ctx = &dim,
                            .threads = threads,
                            .inflight = inflight};
    uint64_t failed = 99;
    if (fs_sdd_drop_batch(s, &p, &b, st, ps, &failed, &e))
        fail_msg("batch failed at cluster %llu: %s", (unsigned long long)failed, e.msg);
    return s;
}

static void above_the_top(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        fs_sdd_stats s0, s1;
        fs_sdd_pstats ps;
        fs_sdd *ref = at_run(dim, 1, 0, &s0, &ps); /* the sequential loop */
        assert_int_equal(fs_sdd_count(ref), 9);
        /* the rod's upper end rests on the tower's top (index 3), not beside it */
        double top[3], end[3];
        fs_sdd_position(ref, 3, top);
        fs_sdd_position(ref, 8, end);
        double d2 = 0;
        for (int a = 0; a < 3; a++)
            d2 += (end[a] - top[a]) * (end[a] - top[a]);
        assert_true(fabs(sqrt(d2) - 1) < 1e-6);
        assert_true(end[2] > top[2]);
        const int threads[3] = {1, 2, 4};
        for (int k = 0; k < 3; k++) {
            fs_sdd *s = at_run(dim, threads[k], threads[k] == 1 ? 2 : 0, &s1, &ps);
            assert_same(ref, s, &s0, &s1);
            if (threads[k] == 1)
                assert_int_equal(ps.recomputed, 1); /* cluster 1, found stale */
            fs_sdd_destroy(s);
        }
        fs_sdd_destroy(ref);
    }
}

/* A worker's settling on a sediment, then its commit, is fs_sdd_drop; the
 * columns it read hold the footprint under its release point. */
static void worker_is_drop(void **state)
{
    (void)state;
    for (int dim = 2; dim <= 3; dim++) {
        const tb t = {dim, 20, 5};
        fs_sdd_stats s0, s1;
        fs_sdd *ref = sequential(&t, 300, &s0);
        fs_sdd *s = sequential(&t, 299, &s1);
        fs_sdd_worker *w = NULL;
        fs_error e;
        assert_int_equal(fs_sdd_worker_create(s, &w, &e), FS_OK);
        double body[12], out[12], x, y;
        fs_rng r;
        tb_prepare((void *)&t, 299, body, &x, &y, &r);
        fs_sdd_reads rd = {0};
        fs_sdd_params p;
        fs_sdd_params_default(&p);
        int m = tb_mass(NULL, 299);
        assert_int_equal(fs_sdd_worker_settle(w, s, &p, body, m, x, y, &r, out, &s1, &rd, &e),
                         FS_OK);
        size_t n0 = fs_sdd_count(s);
        assert_int_equal(fs_sdd_count(ref), n0 + (size_t)tb_mass(NULL, 299));
        assert_false(rd.overflow);
        const double c[3] = {x - floor(x / t.L) * t.L, dim == 3 ? y : 0, 1};
        size_t home = fs_sdd_column(s, c);
        int found = 0;
        for (size_t q = 0; q < rd.n; q++) {
            assert_true(rd.col[q] < fs_sdd_columns(s));
            found |= rd.col[q] == home;
            for (size_t u = 0; u < q; u++)
                assert_true(rd.col[u] != rd.col[q]); /* each column once */
        }
        assert_true(found);
        assert_int_equal(fs_sdd_count(s), n0); /* nothing added yet */
        assert_int_equal(fs_sdd_add_cluster(s, out, m, &e), FS_OK);
        assert_same(ref, s, &s0, &s1);
        free(rd.col);
        fs_sdd_worker_destroy(w);
        fs_sdd_destroy(s);
        fs_sdd_destroy(ref);
    }
}

/* 3D: each column's highest top of the 3 x 3 columns about it is a read of
 * its own (id columns/2 + c): a settling that ruled a ball out by it lists
 * it, and a commit that raises it tags it with the commit's retire tag
 * (fs_sdd_versions), so that such a settling is stale after that commit
 * although it read none of the columns the commit wrote.  A tower of three
 * at x = 10 (cell width 2: column 5); a horizontal rod of 9 comes to rest
 * on it, its end at x = 14 over columns where the 3 x 3 holds nothing. */
static void dilated_tops(void **state)
{
    (void)state;
    fs_sdd *s = NULL;
    fs_error e;
    assert_int_equal(fs_sdd_create(3, 40, 64, &s, &e), FS_OK);
    const size_t ids = fs_sdd_columns(s), nc = ids / 2;
    assert_int_equal(nc, 20 * 20);
    uint64_t *ver = calloc(ids, sizeof *ver);
    assert_non_null(ver);
    fs_sdd_versions(s, ver);
    for (int k = 0; k < 3; k++) {
        const double q[3] = {10, 10, 0.5 + k};
        fs_sdd_retire_tag(s, 1);
        assert_int_equal(fs_sdd_add_fixed(s, q, &e), FS_OK);
    }
    /* a particle at x = 20.5 (column 10 of row 5) raises the 3 x 3 about it */
    const double a[3] = {20.5, 10, 0.5}, b[3] = {21.6, 10, 0.5};
    fs_sdd_retire_tag(s, 7);
    assert_int_equal(fs_sdd_add_cluster(s, a, 1, &e), FS_OK);
    for (size_t c = 0; c < nc; c++) {
        const long ix = (long)(c % 20), iy = (long)(c / 20);
        const int near_a = labs(ix - 10) <= 1 && labs(iy - 5) <= 1;
        const int near_t = labs(ix - 5) <= 1 && labs(iy - 5) <= 1;
        assert_int_equal(ver[nc + c], near_a ? 7 : near_t ? 1 : 0);
        assert_int_equal(ver[c], 0); /* (the columns' own: the caller's) */
    }
    /* a particle of the same column no higher raises none: no tag */
    fs_sdd_retire_tag(s, 8);
    assert_int_equal(fs_sdd_add_cluster(s, b, 1, &e), FS_OK);
    for (size_t c = 0; c < nc; c++)
        assert_true(ver[nc + c] != 8);
    fs_sdd_versions(s, NULL);
    /* the rod on the tower lists the dilated top of its far end's column */
    fs_sdd_worker *w = NULL;
    assert_int_equal(fs_sdd_worker_create(s, &w, &e), FS_OK);
    double body[27], out[27];
    for (int k = 0; k < 9; k++) {
        body[3 * k] = k - 4;
        body[3 * k + 1] = 0;
        body[3 * k + 2] = 0;
    }
    fs_sdd_params p;
    fs_sdd_params_default(&p);
    fs_sdd_stats st;
    fs_sdd_stats_init(&st);
    fs_sdd_reads rd = {0};
    fs_rng r = fs_rng_key(3, 1, FS_RNG_TEST, 0);
    assert_int_equal(fs_sdd_worker_settle(w, s, &p, body, 9, 10, 10, &r, out, &st, &rd, &e), FS_OK);
    assert_false(rd.overflow);
    const double end[3] = {14, 10, 0};
    const size_t far = nc + fs_sdd_column(s, end);
    int found = 0;
    for (size_t q = 0; q < rd.n; q++) {
        assert_true(rd.col[q] < ids);
        found |= rd.col[q] == far;
    }
    assert_true(found);
    /* fixed, it overlaps nothing */
    assert_int_equal(fs_sdd_add_cluster(s, out, 9, &e), FS_OK);
    double dmin = 0;
    assert_int_equal(fs_sdd_min_distance(s, &dmin, &e), FS_OK);
    assert_true(dmin > 1 - 1e-6);
    free(rd.col);
    fs_sdd_worker_destroy(w);
    fs_sdd_destroy(s);
    free(ver);
}

int main(void)
{
    /* (the environment's overrides of the window would change what the
     * tests force) */
    unsetenv("FRAGSED_INFLIGHT");
    unsetenv("FRAGSED_SEQUENTIAL");
    unsetenv("FRAGSED_SLIDING");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_as_sequential),  cmocka_unit_test(worker_is_drop),
        cmocka_unit_test(bad_cluster),         cmocka_unit_test(settle_across_commit),
        cmocka_unit_test(above_the_top),       cmocka_unit_test(sliding_window),
        cmocka_unit_test(heavy_clusters_wait), cmocka_unit_test(dilated_tops),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
