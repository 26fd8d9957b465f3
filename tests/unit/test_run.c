/* test_run.c: whole runs through the library API: invariants over many
 * cycles (--check), initial packings, determinism (same seed, 1 vs 2
 * threads), crash and resume, and the run directory contract. */
#include "testrun.h"

#include <math.h>

static void params(fs_params *p, const char *model, int64_t L, int64_t ell, int64_t N,
                   int64_t cycles, uint64_t seed, const char *out)
{
    fs_params_default(p);
    snprintf(p->model, sizeof p->model, "%s", model);
    p->L = L;
    p->ell = ell;
    p->N = N;
    p->cycles = cycles;
    p->seed = seed;
    p->threads = 1;
    snprintf(p->out, sizeof p->out, "%s", out);
}

static void many_cycles_checked(void **st)
{
    (void)st;
    const char *models[2] = {"lattice3d", "lattice2d"};
    for (int m = 0; m < 2; m++) {
        char dir[256];
        fs_test_tmpdir(dir, sizeof dir, "check");
        fs_params p;
        if (m == 0)
            params(&p, models[m], 32, 8, 20000, 40, 3, dir);
        else
            params(&p, models[m], 256, 16, 20000, 40, 3, dir);
        p.check = 1;
        p.knife_shift = 1;
        fs_test_run_all(&p); /* a violated invariant fails the step */
        /* mass: the packing holds N particles */
        char path[300];
        snprintf(path, sizeof path, "%s/packing.xyz", dir);
        FILE *f = fopen(path, "r");
        long n;
        assert_int_equal(fscanf(f, "%ld", &n), 1);
        assert_int_equal(n, 20000);
        fclose(f);
        fs_test_rmrf(dir);
    }
}

static void initial_heights(void **st)
{
    (void)st;
    /* dense: N = 3 full layers of 16 x 16 -> h = 3 = h0, phi = 1; needle: h = N. */
    fs_params p;
    fs_run *r;
    fs_error e;
    char dir[256];
    fs_test_tmpdir(dir, sizeof dir, "init");
    params(&p, "lattice3d", 16, 4, 768, 0, 1, dir);
    assert_int_equal(fs_run_create(&p, &r, &e), FS_OK);
    int64_t n;
    const fs_row *rows = fs_run_rows(r, &n);
    assert_int_equal(n, 1);
    assert_true(fabs(rows[0].h - 3.0) < 1e-12);
    assert_true(fabs(rows[0].phi - 1.0) < 1e-12);
    /* 3 full layers: bonds 3*2*256 horizontal + 2*256 vertical; coordination = 2*bonds/N */
    assert_true(fabs(rows[0].coordination - 2.0 * (3 * 2 * 256 + 2 * 256) / 768) < 1e-12);
    /* ell = 4 boxes: 16 box columns, one box high: 16 fragments of 48 */
    assert_int_equal(rows[0].fragments, 16);
    fs_run_destroy(r);
    fs_test_rmrf(dir);
    fs_test_tmpdir(dir, sizeof dir, "needle");
    params(&p, "lattice2d", 16, 4, 100, 0, 1, dir);
    snprintf(p.init, sizeof p.init, "needle");
    assert_int_equal(fs_run_create(&p, &r, &e), FS_OK);
    rows = fs_run_rows(r, &n);
    assert_true(fabs(rows[0].h - 100.0) < 1e-12); /* 2 <z + 1/2> = N */
    assert_int_equal(rows[0].fragments, 25);      /* cut every 4 */
    fs_run_destroy(r);
    fs_test_rmrf(dir);
}

static void deterministic_and_thread_independent(void **st)
{
    (void)st;
    char a[256], b[256], c[256], d[256];
    fs_test_tmpdir(a, sizeof a, "detA");
    fs_test_tmpdir(b, sizeof b, "detB");
    fs_test_tmpdir(c, sizeof c, "detC");
    fs_test_tmpdir(d, sizeof d, "detD");
    fs_params p;
    params(&p, "lattice3d", 32, 8, 30000, 25, 11, a);
    p.knife_shift = 1;
    fs_test_run_all(&p);
    snprintf(p.out, sizeof p.out, "%s", b);
    fs_test_run_all(&p);
    snprintf(p.out, sizeof p.out, "%s", c);
    p.threads = 2;
    fs_test_run_all(&p);
    fs_test_same_results(a, b);
    fs_test_same_results(a, c);
    /* A different seed gives a different packing (the comparison can fail). */
    snprintf(p.out, sizeof p.out, "%s", d);
    p.seed = 12;
    fs_test_run_all(&p);
    char pa[300], pd[300];
    snprintf(pa, sizeof pa, "%s/packing.xyz", a);
    snprintf(pd, sizeof pd, "%s/packing.xyz", d);
    assert_false(fs_test_same_file(pa, pd));
    fs_test_rmrf(a);
    fs_test_rmrf(b);
    fs_test_rmrf(c);
    fs_test_rmrf(d);
}

static void crash_and_resume(void **st)
{
    (void)st;
    const char *models[2] = {"lattice3d", "lattice2d"};
    for (int m = 0; m < 2; m++) {
        char a[256], b[256];
        fs_test_tmpdir(a, sizeof a, "resA");
        fs_test_tmpdir(b, sizeof b, "resB");
        fs_params p;
        params(&p, models[m], m ? 128 : 32, 8, 20000, 17, 5, a);
        p.checkpoint_every = 5;
        fs_test_run_all(&p);
        /* The same run, "killed" after 8 cycles: checkpoint at 5, cycles.csv
         * already holds rows up to 8, no final files. */
        snprintf(p.out, sizeof p.out, "%s", b);
        fs_run *r;
        fs_error e;
        assert_int_equal(fs_run_create(&p, &r, &e), FS_OK);
        for (int i = 0; i < 8; i++)
            assert_int_equal(fs_run_step(r, &e), FS_OK);
        fs_run_destroy(r);
        /* Resume on 2 threads, run to the end. */
        if (fs_run_resume(b, 2, &r, &e))
            fail_msg("resume: %s", e.msg);
        assert_int_equal(fs_run_cycle(r), 5);
        while (!fs_run_done(r))
            assert_int_equal(fs_run_step(r, &e), FS_OK);
        assert_int_equal(fs_run_finish(r, &e), FS_OK);
        fs_run_destroy(r);
        fs_test_same_results(a, b);
        /* Resuming a finished run changes nothing. */
        assert_int_equal(fs_run_resume(b, 1, &r, &e), FS_OK);
        assert_true(fs_run_done(r));
        assert_int_equal(fs_run_finish(r, &e), FS_OK);
        fs_run_destroy(r);
        fs_test_same_results(a, b);
        fs_test_rmrf(a);
        fs_test_rmrf(b);
    }
}

/* Cut every row of an XYZ text after its fourth column (species x y z), in place. */
static void strip_to_sites(char *t)
{
    char *w = t;
    for (int col = 0, line = 0; *t; t++) {
        if (*t == '\n') {
            col = 0;
            line++;
        } else if (*t == ' ' && line >= 2 && ++col >= 4) {
            continue;
        } else if (line >= 2 && col >= 4) {
            continue;
        }
        *w++ = *t;
    }
    *w = 0;
}

/* Resume with overrides through the API: threads and check change, the
 * results do not; an override out of range is FS_EINVAL and runs nothing. */
static void resume_with_overrides(void **st)
{
    (void)st;
    char a[256], b[256];
    fs_test_tmpdir(a, sizeof a, "rwA");
    fs_test_tmpdir(b, sizeof b, "rwB");
    fs_params p;
    params(&p, "lattice2d", 64, 8, 3000, 9, 4, a);
    p.checkpoint_every = 3;
    fs_test_run_all(&p);
    snprintf(p.out, sizeof p.out, "%s", b);
    fs_run *r;
    fs_error e;
    assert_int_equal(fs_run_create(&p, &r, &e), FS_OK);
    for (int i = 0; i < 4; i++)
        assert_int_equal(fs_run_step(r, &e), FS_OK);
    fs_run_destroy(r);
    fs_resume_opts o;
    fs_resume_opts_default(&o);
    assert_true(o.threads == 0 && o.check == -1);
    o.check = 2;
    assert_int_equal(fs_run_resume_with(b, &o, &r, &e), FS_EINVAL);
    assert_null(r);
    assert_non_null(strstr(e.msg, "check"));
    o.check = 1;
    o.threads = -1;
    assert_int_equal(fs_run_resume_with(b, &o, &r, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "threads"));
    o.threads = 2;
    if (fs_run_resume_with(b, &o, &r, &e))
        fail_msg("resume: %s", e.msg);
    assert_int_equal(fs_run_cycle(r), 3);
    assert_int_equal(fs_run_params(r)->threads, 2);
    assert_int_equal(fs_run_params(r)->check, 1);
    while (!fs_run_done(r))
        assert_int_equal(fs_run_step(r, &e), FS_OK); /* checked after every cycle */
    assert_int_equal(fs_run_finish(r, &e), FS_OK);
    fs_run_destroy(r);
    fs_test_same_results(a, b);
    /* no overrides: the checkpoint's settings (check stays on, as recorded) */
    assert_int_equal(fs_run_resume_with(b, NULL, &r, &e), FS_OK);
    assert_int_equal(fs_run_params(r)->check, 1);
    assert_true(fs_run_done(r));
    fs_run_destroy(r);
    fs_test_rmrf(a);
    fs_test_rmrf(b);
}

static void run_directory_contract(void **st)
{
    (void)st;
    char dir[256];
    fs_test_tmpdir(dir, sizeof dir, "contract");
    fs_params p;
    params(&p, "lattice2d", 64, 8, 4000, 10, 2, dir);
    p.steady_from = 4;
    fs_test_run_all(&p);
    char path[300];
    snprintf(path, sizeof path, "%s/cycles.csv", dir);
    char *t = fs_test_slurp(path, NULL);
    assert_non_null(t);
    assert_true(strncmp(t, "t,h,phi,fragments,mean_mass,coordination,seconds\n", 49) == 0);
    /* rows 0..10, and the fragments of rows 4..10 add up to the histogram */
    long frag_sum = 0, rows = 0;
    char *line = strchr(t, '\n') + 1;
    while (*line) {
        long tt, fr;
        double h, phi;
        assert_int_equal(sscanf(line, "%ld,%lf,%lf,%ld", &tt, &h, &phi, &fr), 4);
        assert_int_equal(tt, rows);
        /* phi = h0 / h with h0 = N / L */
        assert_true(fabs(phi - (4000.0 / 64) / h) < 1e-9 * phi);
        if (tt >= 4)
            frag_sum += fr;
        rows++;
        line = strchr(line, '\n') + 1;
    }
    assert_int_equal(rows, 11);
    free(t);
    snprintf(path, sizeof path, "%s/fragments.csv", dir);
    t = fs_test_slurp(path, NULL);
    assert_true(strncmp(t, "m,count\n", 8) == 0);
    long hist_sum = 0, mass_sum = 0, m, c;
    for (line = t + 8; *line; line = strchr(line, '\n') + 1) {
        assert_int_equal(sscanf(line, "%ld,%ld", &m, &c), 2);
        hist_sum += c;
        mass_sum += m * c;
    }
    assert_int_equal(hist_sum, frag_sum);
    assert_int_equal(mass_sum, 4000L * 7); /* every particle in one fragment per cycle */
    free(t);
    snprintf(path, sizeof path, "%s/params", dir);
    t = fs_test_slurp(path, NULL);
    const char *need[] = {
        "model = lattice2d\n", "L = 64\n",    "ell = 8\n", "N = 4000\n", "seed = 2\n",
        "# version = ",        "# commit = ", "# host = ", "# start = "};
    for (size_t i = 0; i < sizeof need / sizeof need[0]; i++)
        if (!strstr(t, need[i]))
            fail_msg("params lacks '%s'", need[i]);
    free(t);
    /* packing.xyz read back as an initial packing reproduces itself. */
    char dir2[256];
    fs_test_tmpdir(dir2, sizeof dir2, "contract2");
    fs_params q;
    params(&q, "lattice2d", 64, 8, 1, 0, 2, dir2);
    snprintf(q.init, sizeof q.init, "%s/packing.xyz", dir);
    fs_test_run_all(&q);
    char a[300], b[300];
    snprintf(a, sizeof a, "%s/packing.xyz", dir);
    snprintf(b, sizeof b, "%s/packing.xyz", dir2);
    char *x = fs_test_slurp(a, NULL), *y = fs_test_slurp(b, NULL);
    /* same sites; only the comment line (cycle) and the rows' cycle and
     * fragment columns (of another cut) differ */
    strip_to_sites(x);
    strip_to_sites(y);
    assert_string_equal(strchr(strchr(x, '\n') + 1, '\n'), strchr(strchr(y, '\n') + 1, '\n'));
    free(x);
    free(y);
    fs_test_rmrf(dir);
    fs_test_rmrf(dir2);
}

/* A run directory has one writer: while a run holds it, a resume of it (and a
 * second resume) fails with FS_EINVAL naming the holder; once the run is
 * destroyed the directory resumes normally (issue 12: two resumes at once
 * truncated cycles.csv). */
static void one_writer_per_directory(void **st)
{
    (void)st;
    char dir[256];
    fs_test_tmpdir(dir, sizeof dir, "lock");
    fs_params p;
    params(&p, "lattice2d", 64, 8, 2000, 4, 3, dir);
    fs_run *r = NULL, *r2 = NULL;
    fs_error e;
    assert_int_equal(fs_run_create(&p, &r, &e), FS_OK);
    assert_int_equal(fs_run_step(r, &e), FS_OK);
    assert_int_equal(fs_run_resume(dir, 1, &r2, &e), FS_EINVAL);
    assert_null(r2);
    char want[64];
    snprintf(want, sizeof want, "pid %ld", (long)getpid());
    assert_non_null(strstr(e.msg, want));
    assert_non_null(strstr(e.msg, "one writer"));
    /* the refused resume changed nothing: the run goes on to its end */
    while (!fs_run_done(r))
        assert_int_equal(fs_run_step(r, &e), FS_OK);
    assert_int_equal(fs_run_finish(r, &e), FS_OK);
    fs_run_destroy(r);
    assert_int_equal(fs_run_resume(dir, 1, &r2, &e), FS_OK);
    assert_true(fs_run_done(r2));
    fs_run_destroy(r2);
    fs_test_rmrf(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(many_cycles_checked),
        cmocka_unit_test(initial_heights),
        cmocka_unit_test(deterministic_and_thread_independent),
        cmocka_unit_test(crash_and_resume),
        cmocka_unit_test(resume_with_overrides),
        cmocka_unit_test(run_directory_contract),
        cmocka_unit_test(one_writer_per_directory),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
