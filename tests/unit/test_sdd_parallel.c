/* test_sdd_parallel.c: the parallel deposition (fs_sdd_drop_batch, the
 * workers of sdd.h) gives the sequential sediment bit for bit: centres,
 * their order and the engine's counters, in both dimensions, on 1 to 4
 * threads, with the round size adapted or forced so large in a narrow cell
 * that most settlings conflict and are settled again. */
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

/* Cluster i of t: a rod of m particles, rotated and placed from its streams. */
static void rod(const tb *t, uint64_t i, int m, double *body, double *x, double *y, fs_rng *settle)
{
    for (int k = 0; k < m; k++) {
        body[3 * k] = k - 0.5 * (m - 1);
        body[3 * k + 1] = 0;
        body[3 * k + 2] = 0;
    }
    fs_rng r = fs_rng_key(t->seed, 0, FS_RNG_TEST, i);
    fs_sdd_random_rotation(t->dim, &r, body, m);
    *x = t->L * fs_rng_uniform(&r);
    *y = t->dim == 3 ? t->L * fs_rng_uniform(&r) : 0;
    *settle = fs_rng_key(t->seed, 1, FS_RNG_TEST, i);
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

/* A wide cell (few conflicts, adapted rounds) and a narrow one with 48
 * clusters in flight (most of them settled again), on 1, 2 and 4 threads;
 * and on one thread with FRAGSED_EXTEND=5, the idle workers' extra clusters
 * (pool_drain) made deterministic: every round takes 5 more into the window
 * beyond its own while it has room (most of them go stale in the narrow cell). */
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
            const int threads[4] = {1, 2, 4, 1};
            for (int k = 0; k < 4; k++) {
                int inflight = w == 1 ? 48 : (threads[k] == 1 ? 8 : 0);
                if (k == 3)
                    assert_int_equal(setenv("FRAGSED_EXTEND", "5", 1), 0);
                fs_sdd *s = batch(&t, count, threads[k], inflight, &s1, &ps);
                assert_int_equal(unsetenv("FRAGSED_EXTEND"), 0);
                assert_same(ref, s, &s0, &s1);
                if (k == 3)
                    assert_true(ps.extra > ps.rounds / 2);
                assert_true(ps.rounds > 0 && ps.computed >= (int64_t)count);
                /* every settling is either fixed or settled again */
                assert_int_equal(ps.computed - ps.recomputed, (int64_t)count);
                if (w == 1) /* the narrow cell: conflicts must have happened */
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

/* Cluster 57 has no particles: every path stops there, with the same error,
 * the extra clusters of the idle workers included (they leave it out). */
static int bad_mass(void *ctx, uint64_t i) { return i == 57 ? 0 : tb_mass(ctx, i); }

static void bad_cluster(void **state)
{
    (void)state;
    const tb t = {3, 24, 3};
    for (int v = 0; v < 4; v++) {
        const int threads = v == 0 || v == 1 ? 1 : v, inflight = v == 1 ? 8 : 0;
        if (v == 1)
            assert_int_equal(setenv("FRAGSED_EXTEND", "7", 1), 0);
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
        /* none after it was fixed (the rounds may stop with some before it
         * still in flight) */
        size_t want = 0;
        for (uint64_t i = 0; i < 57; i++)
            want += (size_t)tb_mass(NULL, i);
        assert_true(fs_sdd_count(s) <= want);
        if (v == 0)
            assert_int_equal(fs_sdd_count(s), want);
        fs_sdd_destroy(s);
        assert_int_equal(unsetenv("FRAGSED_EXTEND"), 0);
    }
}

/* The idle workers' path on two and four threads, forced at an exact point:
 * every 25th cluster is a rod of 9; the first (5) is one of the first round's
 * own clusters (0 .. 4 threads - 1, the initial round size), the only rod
 * among them, and its preparation waits until some thread has asked for the
 * mass of a cluster beyond them, which during that round only an idle worker
 * looking for an extra does (10 s bound, only so that a broken path fails
 * instead of hanging).  The sediment is the sequential one, extras were
 * taken, and the wait did not run out. */
typedef struct xb {
    tb t;
    int wait;                /* cluster 5 waits for an extra beyond this (0: not at all) */
    _Atomic uint64_t asked;  /* 1 + the highest cluster whose mass was asked for */
    _Atomic int waits, late; /* waits done, and those that ran out */
} xb;

static int xb_m(uint64_t i) { return i % 25 == 5 ? 9 : 1 + (int)(i % 2); }

static int xb_mass(void *ctx, uint64_t i)
{
    xb *x = ctx;
    uint64_t a = atomic_load(&x->asked);
    while (a < i + 1 && !atomic_compare_exchange_weak(&x->asked, &a, i + 1))
        ;
    return xb_m(i);
}

static void xb_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *settle)
{
    xb *b = ctx;
    if (b->wait && i == 5) {
        const uint64_t a0 = (uint64_t)b->wait;
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (;;) {
            if (atomic_load(&b->asked) > a0)
                break;
            clock_gettime(CLOCK_MONOTONIC, &t1);
            if (t1.tv_sec - t0.tv_sec > 10) {
                atomic_fetch_add(&b->late, 1);
                break;
            }
        }
        atomic_fetch_add(&b->waits, 1);
    }
    rod(&b->t, i, xb_m(i), body, x, y, settle);
}

static fs_sdd *xb_run(xb *x, uint64_t count, int threads, fs_sdd_stats *st, fs_sdd_pstats *ps)
{
    const fs_sdd_batch b = {
        .count = count, .mass = xb_mass, .prepare = xb_prepare, .ctx = x, .threads = threads};
    return run_batch(&x->t, &b, st, ps);
}

static void idle_workers(void **state)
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
            /* the first round's own clusters: 0 .. 4 threads - 1 (its K) */
            xb x = {.t = ref.t, .wait = 4 * threads};
            fs_sdd *s = xb_run(&x, count, threads, &s1, &ps);
            assert_same(r, s, &s0, &s1);
            assert_int_equal(atomic_load(&x.late), 0);
            assert_int_equal(atomic_load(&x.waits), 1);
            assert_true(ps.extra > 0);
            assert_int_equal(ps.computed - ps.recomputed, (int64_t)count);
            fs_sdd_destroy(s);
        }
        fs_sdd_destroy(r);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_as_sequential),
        cmocka_unit_test(worker_is_drop),
        cmocka_unit_test(bad_cluster),
        cmocka_unit_test(idle_workers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
