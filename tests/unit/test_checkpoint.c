/* test_checkpoint.c: a CRC-valid checkpoint is held to the rules of an initial
 * packing (issue 12, items 5, 6 and 9).  Each test makes a real checkpoint by
 * a tiny run through the API, corrupts it at an exact place of the format
 * (src/checkpoint.c), stamps a valid CRC-32 again and expects --resume to
 * refuse it with FS_EINVAL, a message naming the checkpoint and the fault,
 * quickly and without a large allocation.  FS_CK_DUMP=DIR keeps each
 * corrupted file as DIR/NAME (the fuzz/crashes/checkpoint/ inputs). */
#include "testrun.h"

#include <math.h>
#include <time.h>
#include <zlib.h>

/* A checkpoint in memory, with the offsets of its blocks. */
typedef struct ck {
    uint8_t *d;
    size_t n;
    size_t text, t, rows, nrows, hist, nhist, ms, whist, nwhist, model;
} ck;

static uint64_t get64(const ck *c, size_t at)
{
    uint64_t v;
    memcpy(&v, c->d + at, 8);
    return v;
}

static void put64(ck *c, size_t at, uint64_t v) { memcpy(c->d + at, &v, 8); }

static void put_double(ck *c, size_t at, double v) { memcpy(c->d + at, &v, 8); }

/* Offsets of every block (the layout of checkpoint.c). */
static void ck_parse(ck *c)
{
    c->text = 24;
    c->t = c->text + get64(c, 16);
    c->nrows = get64(c, c->t + 16);
    c->rows = c->t + 24;
    c->hist = c->rows + 8 * FS_CHECKPOINT_ROW * c->nrows;
    c->nhist = get64(c, c->hist);
    c->ms = c->hist + 8 + 8 * c->nhist;
    c->nwhist = get64(c, c->ms + 8);
    c->whist = c->ms + 16;
    c->model = c->whist + 8 * c->nwhist; /* its u64 length, then the block */
    assert_int_equal(get64(c, c->model) + c->model + 8 + 4, c->n);
}

static void ck_set_param(ck *c, const char *key, const char *line);

static void ck_load(const char *dir, ck *c)
{
    char path[300];
    snprintf(path, sizeof path, "%s/checkpoint", dir);
    c->d = (uint8_t *)fs_test_slurp(path, &c->n);
    assert_non_null(c->d);
    ck_parse(c);
    /* a relative name (resume takes the directory it is given): no machine
     * path goes into the committed fuzz inputs */
    ck_set_param(c, "out =", "out = ck");
}

/* Replace len bytes at `at` by add[nadd] (sizes may differ), keeping the
 * declared lengths of the blocks around it right. */
static void ck_splice(ck *c, size_t at, size_t len, const void *add, size_t nadd)
{
    uint8_t *d = malloc(c->n - len + nadd + 1);
    assert_non_null(d);
    memcpy(d, c->d, at);
    if (nadd)
        memcpy(d + at, add, nadd);
    memcpy(d + at + nadd, c->d + at + len, c->n - at - len);
    size_t text = get64(c, 16), model = get64(c, c->model);
    const int in_text = at >= c->text && at < c->t;
    const int in_model = at > c->model + 8;
    size_t mat = c->model;
    free(c->d);
    c->d = d;
    c->n = c->n - len + nadd;
    if (in_text)
        put64(c, 16, text - len + nadd);
    if (in_model)
        put64(c, mat, model - len + nadd);
    ck_parse(c);
}

/* The CRC-32 of the rest, then the file back in dir (and a copy under
 * $FS_CK_DUMP/name for the fuzz regression corpus). */
static void ck_save(ck *c, const char *dir, const char *name)
{
    uint32_t crc = (uint32_t)crc32(0L, c->d, (uInt)(c->n - 4));
    memcpy(c->d + c->n - 4, &crc, 4);
    char path[4200];
    snprintf(path, sizeof path, "%s/checkpoint", dir);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(c->d, 1, c->n, f), c->n);
    assert_int_equal(fclose(f), 0);
    const char *dump = getenv("FS_CK_DUMP");
    if (dump && *dump) {
        snprintf(path, sizeof path, "%s/%s", dump, name);
        f = fopen(path, "wb");
        assert_non_null(f);
        assert_int_equal(fwrite(c->d, 1, c->n, f), c->n);
        assert_int_equal(fclose(f), 0);
    }
    free(c->d);
    c->d = NULL;
}

/* Replace the parameter line starting with key (e.g. "cycles =") by line. */
static void ck_set_param(ck *c, const char *key, const char *line)
{
    const char *text = (const char *)c->d + c->text;
    size_t tl = c->t - c->text, kl = strlen(key);
    for (size_t i = 0; i + kl <= tl; i++)
        if ((i == 0 || text[i - 1] == '\n') && !memcmp(text + i, key, kl)) {
            const char *nl = memchr(text + i, '\n', tl - i);
            size_t len = nl ? (size_t)(nl - (text + i)) : tl - i;
            ck_splice(c, c->text + i, len, line, strlen(line));
            return;
        }
    fail_msg("no parameter line '%s' in the checkpoint", key);
}

static void params(fs_params *p, const char *model, int64_t L, int64_t ell, int64_t N,
                   int64_t cycles, const char *out)
{
    fs_params_default(p);
    snprintf(p->model, sizeof p->model, "%s", model);
    p->L = L;
    p->ell = ell;
    p->N = N;
    p->cycles = cycles;
    p->seed = 5;
    p->threads = 1;
    snprintf(p->out, sizeof p->out, "%s", out);
}

/* A run of p stopped after `steps` cycles (its checkpoint written at each). */
static void partial_run(fs_params *p, int steps)
{
    p->checkpoint_every = 1;
    fs_run *r;
    fs_error e;
    if (fs_run_create(p, &r, &e))
        fail_msg("create: %s", e.msg);
    for (int i = 0; i < steps; i++)
        if (fs_run_step(r, &e))
            fail_msg("step: %s", e.msg);
    fs_run_destroy(r);
}

/* --resume refuses dir: FS_EINVAL within a second, the message naming the
 * checkpoint and holding `words`. */
static void expect_refused(const char *dir, const char *words)
{
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    fs_run *r = NULL;
    fs_error e;
    fs_status st = fs_run_resume(dir, 1, &r, &e);
    clock_gettime(CLOCK_MONOTONIC, &b);
    if (st == FS_OK)
        fs_run_destroy(r);
    if (st != FS_EINVAL)
        fail_msg("resume gave status %d, expected FS_EINVAL (%s)", (int)st,
                 st ? e.msg : "accepted");
    assert_null(r);
    print_message("refused: %s\n", e.msg);
    if (!strstr(e.msg, "checkpoint") || !strstr(e.msg, words))
        fail_msg("message lacks 'checkpoint' or '%s': %s", words, e.msg);
    double dt = (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
    if (dt > 1.0)
        fail_msg("refusing took %.2f s", dt);
}

/* A lattice run of 200 particles, 4 cycles, stopped at cycle 2. */
static void lattice_run(char *dir, size_t n, const char *tag)
{
    fs_test_tmpdir(dir, n, tag);
    fs_params p;
    params(&p, "lattice2d", 16, 4, 200, 4, dir);
    partial_run(&p, 2);
}

/* A valid checkpoint resumes (the corruption is what the tests refuse). */
static void intact_checkpoint_resumes(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckok");
    ck c;
    ck_load(dir, &c);
    ck_save(&c, dir, "intact");
    fs_run *r;
    fs_error e;
    if (fs_run_resume(dir, 1, &r, &e))
        fail_msg("resume: %s", e.msg);
    assert_int_equal(fs_run_cycle(r), 2);
    fs_run_destroy(r);
    fs_test_rmrf(dir);
}

/* Every checkpoint a run writes resumes, at each cycle and for every way the
 * histograms and the dust threshold are kept: the checks refuse forgeries,
 * not fragsed's own files. */
static void every_checkpoint_resumes(void **st)
{
    (void)st;
    const struct {
        const char *model;
        int64_t L, ell, N, dust_free, threshold, warmup, steady;
    } k[] = {
        {"lattice2d", 16, 4, 200, 1, 0, -1, -1}, /* automatic threshold, warm-up 2 */
        {"lattice2d", 16, 4, 200, 1, 0, 5, 0},   /* warm-up 5, steady from 0 */
        {"lattice2d", 16, 4, 200, 1, 4, -1, -1}, /* threshold given */
        {"lattice3d", 8, 4, 300, 0, 0, -1, 0},   {"offlattice2d", 16, 4, 60, 1, 0, -1, -1},
        {"offlattice3d", 8, 4, 80, 0, 0, -1, 3},
    };
    const int cycles = 8;
    for (size_t i = 0; i < sizeof k / sizeof *k; i++)
        for (int stop = 0; stop <= cycles; stop++) {
            char dir[256];
            fs_test_tmpdir(dir, sizeof dir, "ckall");
            fs_params p;
            params(&p, k[i].model, k[i].L, k[i].ell, k[i].N, cycles, dir);
            p.dust_free = (int)k[i].dust_free;
            p.dust_threshold = k[i].threshold;
            p.dust_warmup = k[i].warmup;
            p.steady_from = k[i].steady;
            partial_run(&p, stop);
            fs_run *r;
            fs_error e;
            if (fs_run_resume(dir, 1, &r, &e))
                fail_msg("%s, case %zu, stopped at cycle %d: %s", k[i].model, i, stop, e.msg);
            while (!fs_run_done(r))
                assert_int_equal(fs_run_step(r, &e), FS_OK);
            assert_int_equal(fs_run_finish(r, &e), FS_OK);
            fs_run_destroy(r);
            if (fs_run_resume(dir, 1, &r, &e)) /* the final checkpoint (done) */
                fail_msg("%s, case %zu, finished: %s", k[i].model, i, e.msg);
            fs_run_destroy(r);
            fs_test_rmrf(dir);
        }
}

/* A site at z = 1e9: the init reader's bound is N + 1024 (issue: 25 s, 3.9 GB). */
static void lattice_site_too_high(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckz");
    ck c;
    ck_load(dir, &c);
    int32_t z = 1000000000;
    memcpy(c.d + c.n - 4 - 4, &z, 4); /* the last height of the packing block */
    ck_save(&c, dir, "lattice-site-z-1e9");
    expect_refused(dir, "height 1000000000");
    fs_test_rmrf(dir);
}

/* t past the end: 101 rows of a run whose parameters say 4 cycles. */
static void t_past_cycles(void **st)
{
    (void)st;
    char dir[256];
    fs_test_tmpdir(dir, sizeof dir, "ckt");
    fs_params p;
    params(&p, "lattice2d", 16, 4, 200, 100, dir);
    fs_test_run_all(&p);
    ck c;
    ck_load(dir, &c);
    assert_int_equal(c.nrows, 101);
    ck_set_param(&c, "cycles =", "cycles = 4");
    ck_set_param(&c, "steady-from =", "steady-from = 4");
    ck_save(&c, dir, "t-past-cycles");
    expect_refused(dir, "t = 100");
    fs_test_rmrf(dir);
}

static void row_nan_h(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "cknan");
    ck c;
    ck_load(dir, &c);
    put_double(&c, c.rows + 8 * FS_CHECKPOINT_ROW * 1 + 8, NAN);
    ck_save(&c, dir, "row-nan-h");
    expect_refused(dir, "row 1");
    fs_test_rmrf(dir);
}

static void row_t_out_of_sequence(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckseq");
    ck c;
    ck_load(dir, &c);
    put_double(&c, c.rows + 8 * FS_CHECKPOINT_ROW * 2, 5.0);
    ck_save(&c, dir, "row-t-out-of-sequence");
    expect_refused(dir, "row 2");
    fs_test_rmrf(dir);
}

/* Counts of a row that no cast to an integer survives (float-cast-overflow). */
static void row_huge_fragments(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckfr");
    ck c;
    ck_load(dir, &c);
    put_double(&c, c.rows + 8 * FS_CHECKPOINT_ROW * 1 + 24, 1e300);
    ck_save(&c, dir, "row-fragments-1e300");
    expect_refused(dir, "row 1");
    fs_test_rmrf(dir);
}

/* The packing holds 199 particles, its parameters (and rows) say 200. */
static void lattice_n_mismatch(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckn");
    ck c;
    ck_load(dir, &c);
    size_t blk = c.model + 8;
    int32_t head[3];
    memcpy(head, c.d + blk, sizeof head);
    assert_int_equal(head[2], 200);
    head[2] = 199;
    memcpy(c.d + blk, head, sizeof head);
    /* the top of the last non-empty column dropped: a valid packing of 199 */
    size_t col = blk + 12 + 4 * 15; /* 16 columns */
    uint32_t m;
    for (;; col -= 4) {
        memcpy(&m, c.d + col, 4);
        if (m)
            break;
    }
    m--;
    memcpy(c.d + col, &m, 4);
    ck_splice(&c, c.n - 4 - 4, 4, NULL, 0);
    ck_save(&c, dir, "lattice-n-mismatch");
    expect_refused(dir, "N = 200");
    fs_test_rmrf(dir);
}

/* An off-lattice run of 2D disks stopped at cycle 2. */
static void offlattice_run(char *dir, size_t n, const char *tag, int64_t steady_from)
{
    fs_test_tmpdir(dir, n, tag);
    fs_params p;
    params(&p, "offlattice2d", 16, 4, 60, 4, dir);
    p.steady_from = steady_from;
    partial_run(&p, 2);
}

/* Two coincident disks: the init reader refuses any overlap past 1e-9. */
static void offlattice_overlap(void **st)
{
    (void)st;
    char dir[256];
    offlattice_run(dir, sizeof dir, "ckov", -1);
    ck c;
    ck_load(dir, &c);
    size_t blk = c.model + 8, n = 60;
    size_t x = blk + 8, z = x + 16 * n;
    memcpy(c.d + x + 8, c.d + x, 8); /* disk 2 where disk 1 is */
    memcpy(c.d + z + 8, c.d + z, 8);
    ck_save(&c, dir, "offlattice-overlap");
    expect_refused(dir, "overlap");
    fs_test_rmrf(dir);
}

/* Settling counters of the off-lattice engine at INT64_MAX: their sum (the
 * remedies of a cut) would overflow. */
static void offlattice_counters_overflow(void **st)
{
    (void)st;
    char dir[256];
    offlattice_run(dir, sizeof dir, "ckst", -1);
    ck c;
    ck_load(dir, &c);
    size_t stats = c.model + 8 + 8 + 3 * 8 * 60;
    for (int k = 0; k < 12; k++)
        put64(&c, stats + 8 * (size_t)k, (uint64_t)INT64_MAX);
    ck_save(&c, dir, "offlattice-counters-int64-max");
    expect_refused(dir, "counter");
    fs_test_rmrf(dir);
}

/* A particle count of 10^9 in a 3 KB file: refused before anything of that
 * size is allocated (no cycle is steady yet, so the histogram is empty). */
static void offlattice_huge_n(void **st)
{
    (void)st;
    char dir[256];
    offlattice_run(dir, sizeof dir, "ckhn", 4);
    ck c;
    ck_load(dir, &c);
    ck_set_param(&c, "N =", "N = 1000000000");
    uint32_t n = 1000000000;
    memcpy(c.d + c.model + 8 + 4, &n, 4);
    ck_save(&c, dir, "offlattice-n-1e9");
    expect_refused(dir, "bytes");
    fs_test_rmrf(dir);
}

static void trailing_bytes(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "cktr");
    ck c;
    ck_load(dir, &c);
    const uint8_t junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    ck_splice(&c, c.n - 4, 0, junk, sizeof junk);
    ck_save(&c, dir, "trailing-bytes");
    expect_refused(dir, "trailing");
    fs_test_rmrf(dir);
}

static void huge_histogram_length(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckh");
    ck c;
    ck_load(dir, &c);
    put64(&c, c.hist, (uint64_t)1 << 61);
    ck_save(&c, dir, "histogram-length-2e61");
    expect_refused(dir, "histogram");
    fs_test_rmrf(dir);
}

/* Histogram counts that do not add up to N per steady cycle (and whose sum
 * would overflow). */
static void histogram_mass_wrong(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckhm");
    ck c;
    ck_load(dir, &c);
    assert_true(c.nhist > 2);
    put64(&c, c.hist + 8 + 8 * 1, UINT64_MAX);
    put64(&c, c.hist + 8 + 8 * 2, UINT64_MAX);
    ck_save(&c, dir, "histogram-counts-overflow");
    expect_refused(dir, "histogram");
    fs_test_rmrf(dir);
}

/* A dust threshold in a run that is not dust-free. */
static void mstar_inconsistent(void **st)
{
    (void)st;
    char dir[256];
    lattice_run(dir, sizeof dir, "ckms");
    ck c;
    ck_load(dir, &c);
    uint32_t ms = 7;
    memcpy(c.d + c.ms, &ms, 4);
    ck_save(&c, dir, "mstar-not-dust-free");
    expect_refused(dir, "dust threshold");
    fs_test_rmrf(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(intact_checkpoint_resumes),
        cmocka_unit_test(every_checkpoint_resumes),
        cmocka_unit_test(lattice_site_too_high),
        cmocka_unit_test(t_past_cycles),
        cmocka_unit_test(row_nan_h),
        cmocka_unit_test(row_t_out_of_sequence),
        cmocka_unit_test(row_huge_fragments),
        cmocka_unit_test(lattice_n_mismatch),
        cmocka_unit_test(offlattice_overlap),
        cmocka_unit_test(offlattice_counters_overflow),
        cmocka_unit_test(offlattice_huge_n),
        cmocka_unit_test(trailing_bytes),
        cmocka_unit_test(huge_histogram_length),
        cmocka_unit_test(histogram_mass_wrong),
        cmocka_unit_test(mstar_inconsistent),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
