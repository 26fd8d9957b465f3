/* test_sweep.c: sweeps (issue 6).  The expansion of sweep files (products in
 * the order of the file, ranges, lists, single values, job names, the
 * `seeds` alias) and every kind of bad sweep file, through the library; then
 * the command: bad input exits 2 and writes nothing; a small local sweep makes
 * the right directories, each job's files are identical to the same job run
 * alone with `fragsed run`; a resume of a finished sweep reruns nothing; a job
 * that fails does not stop the others and is rerun by a resume; a half-made
 * job directory is removed and the job started again. */
#include "testcmd.h"

#include "internal.h"
#include "sweep/sweep.h"

#include <sys/wait.h>

FS_CMD_GROUP("sweep")


static char *slurp(const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    return fs_test_slurp(path, NULL);
}

/* Identity of a file (a rewrite by rename gives a new inode). */
static void file_id(const char *name, ino_t *ino, struct timespec *mt)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    *ino = sb.st_ino;
    *mt = sb.st_mtim;
}

/* The run directories a and b (under tmp) hold the same results. */
static void same_results(const char *a, const char *b)
{
    const char *files[] = {"packing.xyz", "fragments.csv"};
    for (size_t i = 0; i < 2; i++) {
        char pa[1024], pb[1024];
        snprintf(pa, sizeof pa, "%s/%s", a, files[i]);
        snprintf(pb, sizeof pb, "%s/%s", b, files[i]);
        char *x = slurp(pa), *y = slurp(pb);
        assert_non_null(x);
        assert_non_null(y);
        if (strcmp(x, y))
            fail_msg("%s differs between %s and %s", files[i], a, b);
        free(x);
        free(y);
    }
    char da[1024], db[1024];
    snprintf(da, sizeof da, "%s/%s", tmp, a);
    snprintf(db, sizeof db, "%s/%s", tmp, b);
    char *x = fs_test_cycles_without_seconds(da), *y = fs_test_cycles_without_seconds(db);
    assert_true(strlen(x) > 50);
    if (strcmp(x, y))
        fail_msg("cycles.csv differs between %s and %s", a, b);
    free(x);
    free(y);
}

/* --------------------------------------------------------- expansion */

static void expansion_product(void **st)
{
    (void)st;
    fs_sweep sw;
    fs_error e;
    const char *text = "# a comment\nmodel = lattice3d\nL = 64\nell = 4, 8,16\nseeds = 1..3\n"
                       "init = dense,needle\nN = 1000\ncycles = 2\n";
    assert_int_equal(fs_sweep_parse(text, "t.sweep", &sw, &e), FS_OK);
    assert_int_equal(sw.njobs, 18);
    assert_int_equal(sw.naxes, 3);
    assert_string_equal(sw.axis_keys[0], "ell");
    assert_string_equal(sw.axis_keys[1], "seed");
    assert_string_equal(sw.axis_keys[2], "init");
    /* The first axis varies slowest, the last fastest. */
    assert_string_equal(sw.jobs[0].name, "model=lattice3d_ell=4_seed=1_init=dense");
    assert_string_equal(sw.jobs[1].name, "model=lattice3d_ell=4_seed=1_init=needle");
    assert_string_equal(sw.jobs[2].name, "model=lattice3d_ell=4_seed=2_init=dense");
    assert_string_equal(sw.jobs[17].name, "model=lattice3d_ell=16_seed=3_init=needle");
    for (size_t k = 0; k < sw.njobs; k++) {
        const fs_params *p = &sw.jobs[k].p;
        int64_t ells[3] = {4, 8, 16};
        assert_int_equal(p->ell, ells[k / 6]);
        assert_int_equal(p->seed, 1 + (k / 2) % 3);
        assert_string_equal(p->init, k % 2 ? "needle" : "dense");
        assert_int_equal(p->L, 64);
        assert_int_equal(p->N, 1000);
        assert_int_equal(p->cycles, 2);
        /* The job's conf file is a --config file that gives the same parameters. */
        fs_params q;
        fs_params_default(&q);
        assert_int_equal(fs_params_parse_text(&q, sw.jobs[k].conf, "conf", 0, &e), FS_OK);
        char a[4096], b[4096];
        fs_params_format(p, a, sizeof a);
        fs_params_format(&q, b, sizeof b);
        assert_string_equal(a, b);
        assert_true(sw.jobs[k].work == 2000.0);
    }
    fs_sweep_free(&sw);
}

static void expansion_ranges_and_singles(void **st)
{
    (void)st;
    fs_sweep sw;
    fs_error e;
    /* A list whose items are ranges and values. */
    assert_int_equal(
        fs_sweep_parse("model = lattice2d\nL = 64\nell = 4\nseed = 1..3,7\n", "t", &sw, &e), FS_OK);
    assert_int_equal(sw.njobs, 4);
    uint64_t seeds[4] = {1, 2, 3, 7};
    for (size_t k = 0; k < 4; k++)
        assert_int_equal(sw.jobs[k].p.seed, seeds[k]);
    assert_string_equal(sw.jobs[3].name, "model=lattice2d_seed=7");
    fs_sweep_free(&sw);
    /* A one-value range is an axis (it appears in the name). */
    assert_int_equal(
        fs_sweep_parse("model = lattice3d\nseed = 4..4\nL = 64\nell = 8\n", "t", &sw, &e), FS_OK);
    assert_int_equal(sw.njobs, 1);
    assert_string_equal(sw.jobs[0].name, "model=lattice3d_seed=4");
    fs_sweep_free(&sw);
    /* Only single values: one job, named by its model; threads is not a job key. */
    assert_int_equal(
        fs_sweep_parse("model = lattice3d\nL = 64\nell = 8\nseed = 9\nthreads = 2\n", "t", &sw, &e),
        FS_OK);
    assert_int_equal(sw.njobs, 1);
    assert_int_equal(sw.naxes, 0);
    assert_int_equal(sw.threads, 2);
    assert_string_equal(sw.jobs[0].name, "model=lattice3d");
    assert_int_equal(sw.jobs[0].p.seed, 9);
    assert_null(strstr(sw.jobs[0].conf, "threads"));
    fs_sweep_free(&sw);
    /* A model axis comes first in the name; knife_shift is spelled knife-shift. */
    assert_int_equal(fs_sweep_parse("L = 64\nell = 4,8\nmodel = lattice2d,lattice3d\n"
                                    "knife_shift = 0,1\n",
                                    "t", &sw, &e),
                     FS_OK);
    assert_int_equal(sw.njobs, 8);
    assert_string_equal(sw.jobs[0].name, "model=lattice2d_ell=4_knife-shift=0");
    assert_string_equal(sw.jobs[3].name, "model=lattice3d_ell=4_knife-shift=1");
    assert_int_equal(sw.jobs[3].p.knife_shift, 1);
    fs_sweep_free(&sw);
    /* A relative init path is made absolute in the job, named as written. */
    write_file("start.xyz", "1\ncomment\nX 0.5 0.5 0.5\n");
    char text[1024];
    snprintf(text, sizeof text, "model = lattice3d\nL = 64\nell = 8\ninit = dense,%s/start.xyz\n",
             tmp);
    assert_int_equal(fs_sweep_parse(text, "t", &sw, &e), FS_OK);
    assert_int_equal(sw.njobs, 2);
    assert_true(sw.jobs[1].p.init[0] == '/');
    assert_non_null(strstr(sw.jobs[1].name, "start.xyz"));
    assert_null(strchr(sw.jobs[1].name, '/'));
    fs_sweep_free(&sw);
}

/* The example sweep of the documentation expands as it says. */
static void example_sweep(void **st)
{
    (void)st;
    fs_sweep sw;
    fs_error e;
    fs_status s = fs_sweep_load(FS_SRC_DIR "/examples/sweep/lattice3d.sweep", &sw, &e);
    if (s)
        fail_msg("examples/sweep/lattice3d.sweep: %s", e.msg);
    assert_int_equal(sw.njobs, 40);
    assert_string_equal(sw.jobs[0].name, "model=lattice3d_ell=4_seed=1_init=dense");
    assert_string_equal(sw.jobs[39].name, "model=lattice3d_ell=32_seed=5_init=needle");
    assert_int_equal(sw.jobs[39].p.L, 256);
    fs_sweep_free(&sw);
}

struct bad {
    const char *text;
    const char *must_say[2];
};

static void expansion_bad(void **st)
{
    (void)st;
    const struct bad cases[] = {
        {"ell = 4,,8\n", {"t.sweep:1: ell: empty value", "4,,8"}},
        {"L = 64\nell = 4,8,\n", {"t.sweep:2: ell: empty value"}},
        {"seed = 5..1\n", {"seed: the range 5..1 is empty"}},
        {"seeds = 1..x\n", {"seed: '1..x' is not a range"}},
        {"colour = 1,2\n", {"unknown parameter 'colour'", "known:"}},
        {"ell = 4,0\n", {"t.sweep:1:", "ell must be an integer in [1, 512], got '0'"}},
        {"model = lattice3d\nL = 64\nell = 4,6\n",
         {"job model=lattice3d_ell=6", "L must be a multiple of ell"}},
        {"model = lattice3d,sphere9d\nL = 64\nell = 8\n", {"model must be one of", "sphere9d"}},
        {"ell = 4\nell = 8\n", {"t.sweep:2: ell is given twice", "line 1"}},
        {"ell 4\n", {"t.sweep:1: expected 'key = value'"}},
        {"out = somewhere\n", {"out: a sweep sets each job's run directory"}},
        {"threads = 1,2\n", {"threads cannot be an axis"}},
        {"L = 64\nell = 4,4\n", {"ell: the value '4' is listed twice"}},
        {"init = /nonexistent/x.xyz\n", {"init: cannot read '/nonexistent/x.xyz'"}},
        {"seed = 1..200000\n", {"seed: the range 1..200000 has more than"}},
        {"seed = 1..400\nL = 64\nell = 1..400\n", {"more than 100000 jobs"}},
        {"L = 64\nell =\n", {"t.sweep:2: ell: missing value"}},
        {"N = 10..x,3\n", {"N: '10..x' is not a range"}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fs_sweep sw;
        fs_error e;
        memset(&e, 0, sizeof e);
        fs_status s = fs_sweep_parse(cases[i].text, "t.sweep", &sw, &e);
        if (s != FS_EINVAL)
            fail_msg("case %zu (%s): status %d, expected FS_EINVAL", i, cases[i].text, (int)s);
        for (size_t k = 0; k < 2 && cases[i].must_say[k]; k++)
            if (!strstr(e.msg, cases[i].must_say[k]))
                fail_msg("case %zu (%s): message '%s' lacks '%s'", i, cases[i].text, e.msg,
                         cases[i].must_say[k]);
        assert_int_equal(sw.njobs, 0);
        assert_null(sw.jobs);
    }
}

static void options(void **st)
{
    (void)st;
    fs_sweep_opts o;
    fs_error e;
    char *a1[] = {"sweep", "f.sweep", "--out", "D", "--jobs", "3", "--threads-per-job=2", NULL};
    assert_int_equal(fs_sweep_opts_parse(7, a1, &o, &e), FS_OK);
    assert_string_equal(o.file, "f.sweep");
    assert_string_equal(o.out, "D");
    assert_int_equal(o.jobs, 3);
    assert_int_equal(o.threads, 2);
    assert_false(o.resume);
    char *a2[] = {"sweep", "--resume", "D", NULL};
    assert_int_equal(fs_sweep_opts_parse(3, a2, &o, &e), FS_OK);
    assert_true(o.resume);
    assert_null(o.file);
    assert_string_equal(o.out, "D");
    char *a3[] = {"sweep", "f.sweep", "--out", "D", "--resume", NULL};
    assert_int_equal(fs_sweep_opts_parse(5, a3, &o, &e), FS_OK);
    assert_true(o.resume);
    assert_string_equal(o.file, "f.sweep");
    char *a4[] = {"sweep", "f.sweep", "--out", "D", "--jobs", "0", NULL};
    assert_int_equal(fs_sweep_opts_parse(6, a4, &o, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--jobs must be an integer in [1, 4096], got '0'"));
    char *a5[] = {"sweep", "f.sweep", NULL};
    assert_int_equal(fs_sweep_opts_parse(2, a5, &o, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--out"));
    char *a6[] = {"sweep", "f.sweep", "--out", "D", "--colour", "x", NULL};
    assert_int_equal(fs_sweep_opts_parse(6, a6, &o, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "unknown option '--colour'"));
}

/* ------------------------------------------------------------ command */

static void cli_bad_input_writes_nothing(void **st)
{
    (void)st;
    char out[8192];
    write_file("bad1.sweep", "model = lattice2d\nL = 64\nell = 4,6\nN = 100\ncycles = 2\n");
    assert_int_equal(fragsed("sweep bad1.sweep --out bad1", out, sizeof out), 2);
    assert_non_null(strstr(out, "ell = 6"));
    assert_non_null(strstr(out, "L must be a multiple of ell"));
    assert_false(exists("bad1"));
    write_file("bad2.sweep", "model = lattice2d\nL = 64\nell = 4\nseed = 3..1\n");
    assert_int_equal(fragsed("sweep bad2.sweep --out bad2", out, sizeof out), 2);
    assert_non_null(strstr(out, "bad2.sweep:4: seed: the range 3..1 is empty"));
    assert_false(exists("bad2"));
    assert_int_equal(fragsed("sweep missing.sweep --out bad3", out, sizeof out), 2);
    assert_non_null(strstr(out, "missing.sweep"));
    assert_false(exists("bad3"));
    assert_int_equal(fragsed("sweep --resume nosuchdir", out, sizeof out), 2);
    assert_non_null(strstr(out, "not a sweep directory"));
    assert_false(exists("nosuchdir"));
    assert_int_equal(fragsed("sweep bad2.sweep --out bad4 --jobs x", out, sizeof out), 2);
    assert_non_null(strstr(out, "--jobs must be"));
    assert_false(exists("bad4"));
    assert_int_equal(fragsed("sweep --help", out, sizeof out), 0);
    assert_non_null(strstr(out, "--threads-per-job"));
    assert_non_null(strstr(out, "--resume"));
}

static const char *small_sweep = "# lattice2d, two ell, two seeds\n"
                                 "model = lattice2d\nL = 64\nell = 4,8\nseeds = 1..2\n"
                                 "N = 2000\ncycles = 10\n";

static void local_sweep_matches_runs(void **st)
{
    (void)st;
    char out[16384];
    write_file("small.sweep", small_sweep);
    int code = fragsed("sweep small.sweep --out sw --jobs 2 --quiet", out, sizeof out);
    if (code)
        fail_msg("sweep exit %d: %s", code, out);
    const char *names[4] = {"model=lattice2d_ell=4_seed=1", "model=lattice2d_ell=4_seed=2",
                            "model=lattice2d_ell=8_seed=1", "model=lattice2d_ell=8_seed=2"};
    char *jobs = slurp("sw/sweep/jobs.tsv"), *status = slurp("sw/sweep/status.tsv");
    char *copy = slurp("sw/sweep/input.sweep");
    assert_non_null(jobs);
    assert_non_null(status);
    assert_non_null(copy);
    assert_string_equal(copy, small_sweep);
    assert_non_null(strstr(jobs, "job\tname\tell\tseed\n"));
    for (int k = 0; k < 4; k++) {
        char line[256], path[512];
        snprintf(line, sizeof line, "%d\t%s\t%d\t%d\n", k, names[k], k < 2 ? 4 : 8, 1 + k % 2);
        assert_non_null(strstr(jobs, line));
        snprintf(line, sizeof line, "%d\t%s\tdone\t0\t", k, names[k]);
        assert_non_null(strstr(status, line));
        snprintf(path, sizeof path, "sw/sweep/conf/%s.conf", names[k]);
        assert_true(exists(path));
        /* The same job alone, from flags written independently of the sweep. */
        char args[1024], alone[64];
        snprintf(alone, sizeof alone, "alone%d", k);
        snprintf(args, sizeof args,
                 "run --model lattice2d --L 64 --ell %d --N 2000 --cycles 10 "
                 "--seed %d --out %s --quiet",
                 k < 2 ? 4 : 8, 1 + k % 2, alone);
        assert_int_equal(fragsed(args, out, sizeof out), 0);
        snprintf(path, sizeof path, "sw/%s", names[k]);
        same_results(path, alone);
    }
    free(jobs);
    free(status);
    free(copy);
    /* Nothing else at the top of the sweep directory, and no file named params
     * outside the run directories (fragsed analyze looks for them). */
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "cd '%s/sw' && test $(ls | wc -l) = 5 && test $(find . -name params "
             "| wc -l) = 4 && test -z \"$(find sweep -name params)\"",
             tmp);
    assert_int_equal(system(cmd), 0);

    /* A resume of a finished sweep reruns nothing. */
    ino_t ino[4];
    struct timespec mt[4];
    for (int k = 0; k < 4; k++) {
        char path[512];
        snprintf(path, sizeof path, "sw/%s/packing.xyz", names[k]);
        file_id(path, &ino[k], &mt[k]);
    }
    assert_int_equal(fragsed("sweep --resume sw --quiet", out, sizeof out), 0);
    assert_int_equal(fragsed("sweep small.sweep --out sw --resume --quiet", out, sizeof out), 0);
    for (int k = 0; k < 4; k++) {
        char path[512];
        snprintf(path, sizeof path, "sw/%s/packing.xyz", names[k]);
        ino_t i2;
        struct timespec m2;
        file_id(path, &i2, &m2);
        assert_true(i2 == ino[k]);
        assert_true(m2.tv_sec == mt[k].tv_sec && m2.tv_nsec == mt[k].tv_nsec);
    }
    /* A sweep file that does not match the directory is refused. */
    write_file("other.sweep", "model = lattice2d\nL = 64\nell = 4,16\nseeds = 1..2\nN = 2000\n"
                              "cycles = 10\n");
    assert_int_equal(fragsed("sweep other.sweep --out sw --resume", out, sizeof out), 2);
    assert_non_null(strstr(out, "does not match"));
    /* A new sweep into a used directory is refused. */
    assert_int_equal(fragsed("sweep small.sweep --out sw", out, sizeof out), 2);
    assert_non_null(strstr(out, "--resume sw"));

    /* fragsed analyze reads the sweep directory (when this build has it). */
    fragsed("--help", out, sizeof out);
    if (strstr(out, "analyze")) {
        code = fragsed("analyze sw --out rep --no-snapshots --no-gnuplot --quiet", out, sizeof out);
        if (code)
            fail_msg("analyze of the sweep directory: exit %d: %s", code, out);
        char *sum = slurp("rep/summary.csv");
        assert_non_null(sum);
        assert_non_null(strstr(sum, "lattice2d"));
        free(sum);
    }
}

static void half_made_job_restarts(void **st)
{
    (void)st;
    char out[16384];
    write_file("half.sweep", small_sweep);
    assert_int_equal(fragsed("sweep half.sweep --out hs --jobs 2 --quiet", out, sizeof out), 0);
    assert_int_equal(system("true"), 0);
    char cmd[2048];
    /* Keep a copy of one job's results; make it half-made (params and a torn
     * cycles.csv, no checkpoint: killed inside fragsed run's start), remove
     * another job's directory entirely, and mark both as running. */
    snprintf(cmd, sizeof cmd,
             "cd '%s' && cp -r hs/model=lattice2d_ell=8_seed=2 keep && "
             "cd hs/model=lattice2d_ell=8_seed=2 && rm checkpoint packing.xyz fragments.csv && "
             "head -c 100 cycles.csv > c && mv c cycles.csv && touch checkpoint.tmp && cd ../.. && "
             "rm -r hs/model=lattice2d_ell=4_seed=1 && sed -i 's/\\tdone\\t/\\trunning\\t/' "
             "hs/sweep/status.tsv",
             tmp);
    assert_int_equal(system(cmd), 0);
    ino_t ino;
    struct timespec mt;
    file_id("hs/model=lattice2d_ell=4_seed=2/packing.xyz", &ino, &mt);
    int code = fragsed("sweep --resume hs --jobs 2", out, sizeof out);
    if (code)
        fail_msg("resume exit %d: %s", code, out);
    assert_non_null(strstr(out, "job model=lattice2d_ell=8_seed=2 was running"));
    assert_false(exists("hs/model=lattice2d_ell=8_seed=2/checkpoint.tmp"));
    same_results("hs/model=lattice2d_ell=8_seed=2", "keep");
    assert_true(exists("hs/model=lattice2d_ell=4_seed=1/packing.xyz"));
    ino_t i2;
    struct timespec m2;
    file_id("hs/model=lattice2d_ell=4_seed=2/packing.xyz", &i2, &m2);
    assert_true(i2 == ino);
    char *status = slurp("hs/sweep/status.tsv");
    assert_null(strstr(status, "running"));
    assert_null(strstr(status, "pending"));
    free(status);
}

static void failing_job_does_not_stop_the_sweep(void **st)
{
    (void)st;
    char out[16384];
    /* Readable but malformed: the up-front check passes, the job fails. */
    write_file("broken.xyz", "3\ncomment\nX 0.5 0.5 0.5\nX 0.5 0.5 0.5\nX 1.5 0.5 0.5\n");
    char text[1024];
    snprintf(text, sizeof text,
             "model = lattice3d\nL = 16\nell = 4\nN = 500\ncycles = 4\n"
             "init = dense,broken.xyz\nseed = 1,2\n");
    write_file("fail.sweep", text);
    int code = fragsed("sweep fail.sweep --out fs --jobs 2", out, sizeof out);
    assert_int_equal(code, 1);
    assert_non_null(strstr(out, "job model=lattice3d_init=broken.xyz_seed=1 failed (exit 2)"));
    assert_non_null(strstr(out, "sweep/log/model=lattice3d_init=broken.xyz_seed=1.log"));
    assert_non_null(strstr(out, "2 of 4 jobs failed"));
    assert_true(exists("fs/model=lattice3d_init=dense_seed=1/packing.xyz"));
    assert_true(exists("fs/model=lattice3d_init=dense_seed=2/packing.xyz"));
    char *status = slurp("fs/sweep/status.tsv");
    assert_non_null(strstr(status, "model=lattice3d_init=broken.xyz_seed=2\tfailed\t2\t"));
    assert_non_null(strstr(status, "model=lattice3d_init=dense_seed=2\tdone\t0\t"));
    free(status);
    /* A resume reruns the failed jobs (still failing), not the finished ones. */
    ino_t ino;
    struct timespec mt;
    file_id("fs/model=lattice3d_init=dense_seed=1/packing.xyz", &ino, &mt);
    assert_int_equal(fragsed("sweep --resume fs --quiet", out, sizeof out), 1);
    assert_non_null(strstr(out, "job model=lattice3d_init=broken.xyz_seed=2 failed"));
    ino_t i2;
    struct timespec m2;
    file_id("fs/model=lattice3d_init=dense_seed=1/packing.xyz", &i2, &m2);
    assert_true(i2 == ino);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(expansion_product),
        cmocka_unit_test(expansion_ranges_and_singles),
        cmocka_unit_test(example_sweep),
        cmocka_unit_test(expansion_bad),
        cmocka_unit_test(options),
        cmocka_unit_test(cli_bad_input_writes_nothing),
        cmocka_unit_test(local_sweep_matches_runs),
        cmocka_unit_test(half_made_job_restarts),
        cmocka_unit_test(failing_job_does_not_stop_the_sweep),
    };
    return cmocka_run_group_tests(tests, cmd_setup, cmd_teardown);
}
