/* test_dust.c: the dust-free variant (docs/model.md §9): the transformation of a
 * fragment list (mass conserved exactly, chunks kept and duplicated whole,
 * dust left lighter than the lightest chunk, made of whole dust fragments and
 * the leading part of the partly removed one), the automatic threshold, and
 * whole runs (check, determinism over threads, resume across the warm-up). */
#include "testrun.h"

#include <math.h>

/* A fragment list over the test's arrays (which fs_dustfree only reads). */
static fs_frags list_of(uint32_t nfrag, uint32_t *start, uint32_t *member)
{
    fs_frags in = {.nfrag = nfrag, .cap = start[nfrag], .start = start, .member = member};
    return in;
}

static void check_transform(uint32_t nfrag, uint32_t *start, uint32_t *member, uint32_t mstar,
                            uint64_t seed)
{
    fs_dust_out d = {0};
    const fs_frags in = list_of(nfrag, start, member);
    fs_error e;
    fs_rng r = fs_rng_key(seed, 0, FS_RNG_TEST, 3);
    assert_int_equal(fs_dustfree(&in, mstar, &r, &d, &e), FS_OK);
    const fs_frags o = d.fr; /* the list it made */
    const uint32_t n = start[nfrag];
    assert_int_equal(o.start[o.nfrag], n); /* mass conserved exactly */
    uint32_t nchunk = 0, mmin = UINT32_MAX;
    uint64_t dust = 0;
    for (uint32_t f = 0; f < nfrag; f++) {
        uint32_t m = start[f + 1] - start[f];
        if (m >= mstar) {
            /* the chunks come first, unchanged */
            assert_int_equal(o.start[nchunk + 1] - o.start[nchunk], m);
            assert_memory_equal(o.member + o.start[nchunk], member + start[f], m * 4);
            nchunk++;
            mmin = m < mmin ? m : mmin;
        } else
            dust += m;
    }
    uint64_t dupmass = 0, left = 0;
    for (uint32_t g = nchunk; g < o.nfrag; g++) {
        uint32_t m = o.start[g + 1] - o.start[g];
        const uint32_t *mem = o.member + o.start[g];
        /* each further fragment is a whole chunk, a whole dust fragment, or
         * the leading part of the partly removed one */
        int found = 0;
        for (uint32_t f = 0; f < nfrag && !found; f++) {
            uint32_t mf = start[f + 1] - start[f];
            if (mf >= mstar && mf == m && !memcmp(mem, member + start[f], m * 4)) {
                found = 1;
                dupmass += m;
            } else if (mf < mstar && m <= mf && !memcmp(mem, member + start[f], m * 4)) {
                found = 2; /* a dust fragment, or the leading part of the partly removed one */
                left += m;
            }
        }
        assert_true(found);
    }
    assert_true(dupmass == d.removed);
    assert_true(left + d.removed == dust);
    if (nchunk)
        assert_true(left < mmin); /* the stopping rule */
    else
        assert_true(d.removed == 0);
    fs_dust_out_free(&d);
}

static void transform_by_hand(void **st)
{
    (void)st;
    /* masses 10 1 2 12 3 1 1 4 20 2, m* = 5: chunks 10, 12, 20; dust 14 */
    const uint32_t mass[10] = {10, 1, 2, 12, 3, 1, 1, 4, 20, 2};
    uint32_t start[11] = {0}, member[56];
    for (int f = 0; f < 10; f++)
        start[f + 1] = start[f] + mass[f];
    for (uint32_t i = 0; i < start[10]; i++)
        member[i] = 1000 + i;
    for (uint64_t seed = 1; seed <= 50; seed++)
        check_transform(10, start, member, 5, seed);
    /* exactly one duplication (of the 10 or the 12: the 20 is heavier than the dust) */
    fs_dust_out o = {0};
    fs_error e;
    const fs_frags in = list_of(10, start, member);
    fs_rng r = fs_rng_key(1, 0, FS_RNG_TEST, 3);
    assert_int_equal(fs_dustfree(&in, 5, &r, &o, &e), FS_OK);
    assert_true(o.duplicated == 1);
    assert_true(o.removed == 10 || o.removed == 12);
    fs_dust_out_free(&o);
    /* no chunks: nothing changes */
    r = fs_rng_key(1, 0, FS_RNG_TEST, 3);
    assert_int_equal(fs_dustfree(&in, 100, &r, &o, &e), FS_OK);
    assert_true(o.duplicated == 0 && o.fr.nfrag == 10);
    fs_dust_out_free(&o);
}

static void transform_random_lists(void **st)
{
    (void)st;
    for (uint64_t seed = 1; seed <= 200; seed++) {
        fs_rng r = fs_rng_key(seed, 1, FS_RNG_TEST, 0);
        uint32_t nfrag = 1 + (uint32_t)fs_rng_below(&r, 60);
        uint32_t *start = malloc((nfrag + 1) * 4), *member = malloc(nfrag * 64 * 4);
        start[0] = 0;
        for (uint32_t f = 0; f < nfrag; f++) {
            /* power law-ish dust and some big chunks */
            uint32_t m = fs_rng_uniform(&r) < 0.2 ? 20 + (uint32_t)fs_rng_below(&r, 40)
                                                  : 1 + (uint32_t)fs_rng_below(&r, 6);
            start[f + 1] = start[f] + m;
        }
        for (uint32_t i = 0; i < start[nfrag]; i++)
            member[i] = (uint32_t)fs_rng_next(&r);
        check_transform(nfrag, start, member, 1 + (uint32_t)fs_rng_below(&r, 30), seed);
        free(start);
        free(member);
    }
}

static void automatic_threshold(void **st)
{
    (void)st;
    /* f(m) = 10^6 m^-1.5 for m < 30 (dust), a chunk bump around m = 200, almost
     * nothing between: the threshold falls in the gap (30, 150). */
    uint64_t h[400] = {0};
    for (int m = 1; m < 30; m++)
        h[m] = (uint64_t)(1e6 * pow(m, -1.5));
    for (int m = 150; m < 260; m++)
        h[m] = 400;
    h[60] = 1;
    uint32_t t = fs_dust_threshold(h, 400);
    assert_true(t > 30 && t < 150);
    /* a pure power law: the threshold sits just below the mass peak */
    uint64_t g[200] = {0};
    for (int m = 1; m < 200; m++)
        g[m] = (uint64_t)(1e7 * pow(m, -1.3));
    t = fs_dust_threshold(g, 200);
    assert_true(t >= 100 && t < 200);
}

static void runs(void **st)
{
    (void)st;
    const char *models[2] = {"lattice2d", "lattice3d"};
    for (int k = 0; k < 2; k++) {
        char a[256], b[256], c[256];
        fs_test_tmpdir(a, sizeof a, "dustA");
        fs_test_tmpdir(b, sizeof b, "dustB");
        fs_test_tmpdir(c, sizeof c, "dustC");
        fs_params p;
        fs_params_default(&p);
        snprintf(p.model, sizeof p.model, "%s", models[k]);
        p.L = k ? 32 : 256;
        p.ell = 8;
        p.N = 20000;
        p.cycles = 16;
        p.threads = 1;
        p.dust_free = 1;
        p.check = 1; /* mass, occupancy, support after every cycle */
        p.checkpoint_every = 3;
        snprintf(p.out, sizeof p.out, "%s", a);
        fs_test_run_all(&p);
        /* warm-up T/4 = 4 cycles: rows 0..3 without, rows 4.. with the variant */
        char path[300];
        snprintf(path, sizeof path, "%s/cycles.csv", a);
        char *t = fs_test_slurp(path, NULL);
        assert_non_null(strstr(t, ",dust_removed,chunks_duplicated,seconds\n"));
        char *line = strchr(t, '\n') + 1;
        long removed_total = 0;
        for (int row = 0; *line; row++) {
            long tt, fr, rem, dup;
            double h, phi, mm, co;
            assert_int_equal(sscanf(line, "%ld,%lf,%lf,%ld,%lf,%lf,%ld,%ld", &tt, &h, &phi, &fr,
                                    &mm, &co, &rem, &dup),
                             8);
            if (tt < 4)
                assert_true(rem == 0 && dup == 0);
            else
                assert_true(rem > 0 && dup > 0);
            removed_total += rem;
            line = strchr(line, '\n') + 1;
        }
        assert_true(removed_total > 0);
        free(t);
        /* 2 threads: the same; killed after 5 cycles (checkpoint at 3, before the
         * threshold is known) and resumed: the same */
        snprintf(p.out, sizeof p.out, "%s", b);
        p.threads = 2;
        p.check = 0;
        fs_test_run_all(&p);
        snprintf(p.out, sizeof p.out, "%s", c);
        fs_run *r;
        fs_error e;
        assert_int_equal(fs_run_create(&p, &r, &e), FS_OK);
        for (int i = 0; i < 5; i++)
            assert_int_equal(fs_run_step(r, &e), FS_OK);
        fs_run_destroy(r);
        assert_int_equal(fs_run_resume(c, 1, &r, &e), FS_OK);
        while (!fs_run_done(r))
            assert_int_equal(fs_run_step(r, &e), FS_OK);
        assert_int_equal(fs_run_finish(r, &e), FS_OK);
        fs_run_destroy(r);
        const char *files[2] = {"packing.xyz", "fragments.csv"};
        for (int i = 0; i < 2; i++) {
            char pa[300], pb[300], pc[300];
            snprintf(pa, sizeof pa, "%s/%s", a, files[i]);
            snprintf(pb, sizeof pb, "%s/%s", b, files[i]);
            snprintf(pc, sizeof pc, "%s/%s", c, files[i]);
            assert_true(fs_test_same_file(pa, pb));
            assert_true(fs_test_same_file(pa, pc));
        }
        char *ca = fs_test_cycles_without_seconds(a), *cc = fs_test_cycles_without_seconds(c);
        assert_string_equal(ca, cc);
        free(ca);
        free(cc);
        fs_test_rmrf(a);
        fs_test_rmrf(b);
        fs_test_rmrf(c);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(transform_by_hand),
        cmocka_unit_test(transform_random_lists),
        cmocka_unit_test(automatic_threshold),
        cmocka_unit_test(runs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
