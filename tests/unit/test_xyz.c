/* test_xyz.c: the extended-XYZ module (xyz.c): packings of the four models
 * written and read back byte for byte, numbers as their shortest round-trip text, lines of
 * any length, and the reader's refusals with file, line and reason. */
#include "testutil.h"
#include "internal.h"
#include "sdd.h"
#include "xyz.h"
#include "dtoa.h"

#include <float.h>
#include <math.h>

static char tmp[256];

static int setup(void **st)
{
    (void)st;
    fs_test_tmpdir(tmp, sizeof tmp, "xyz");
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    fs_test_rmrf(tmp);
    return 0;
}

/* tmp/name holding text; its path in path. */
static void put(const char *name, const char *text, char *path, size_t n)
{
    snprintf(path, n, "%s/%s", tmp, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(fputs(text, f) >= 0, 1);
    assert_int_equal(fclose(f), 0);
}

/* Read text as file "t.xyz" (the name the messages quote). */
static fs_status read_text(const char *text, const fs_xyz_rules *r, fs_xyz *x, fs_error *e)
{
    char path[512];
    put("t.xyz", text, path, sizeof path);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    fs_status st = fs_xyz_read(f, "t.xyz", r, x, e);
    fclose(f);
    return st;
}

static void *model_create(const char *model, const char *init, fs_error *e, fs_status *st)
{
    fs_params p;
    fs_params_default(&p);
    const char *kv[][2] = {{"model", model}, {"L", "8"},    {"ell", "4"},
                           {"N", "60"},      {"seed", "3"}, {"init", init}};
    for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++)
        assert_int_equal(fs_params_set(&p, kv[i][0], kv[i][1], e), FS_OK);
    void *state = NULL;
    *st = fs_model_find(model)->ops->create(&p, fs_model_find(model)->info.dim, &state, e);
    return state;
}

static void model_write(const char *model, void *state, const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(fs_model_find(model)->ops->write_packing(state, 0, f, NULL, "cycle=0 model=x"),
                     FS_OK);
    assert_int_equal(fclose(f), 0);
}

/* A model's packing.xyz, read by the module, then used as --init: the same
 * packing, written again byte for byte. */
static void round_trip(const char *model)
{
    const fs_model *m = fs_model_find(model);
    assert_non_null(m);
    fs_error e;
    fs_status st;
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/%s-a.xyz", tmp, model);
    snprintf(b, sizeof b, "%s/%s-b.xyz", tmp, model);
    void *s1 = model_create(model, "dense", &e, &st);
    if (st)
        fail_msg("%s: %s", model, e.msg);
    model_write(model, s1, a);
    m->ops->destroy(s1);

    static const char *const cyc[] = {"cycle", NULL};
    const fs_xyz_rules rules = {1, 1000000000, cyc};
    fs_xyz x;
    FILE *f = fopen(a, "r");
    assert_non_null(f);
    assert_int_equal(fs_xyz_read(f, a, &rules, &x, &e), FS_OK);
    fclose(f);
    assert_int_equal(x.n, 60);
    /* species, pos, (radius), fragment, cycle: cycle -1 in a packing no cycle made */
    assert_int_equal(x.ncols, m->info.lattice ? 6 : 7);
    assert_non_null(x.prop);
    for (uint64_t i = 0; i < x.n; i++)
        assert_int_equal(x.prop[i], -1);
    assert_true(x.has_cell && x.cell[0] == 8 && x.cell[4] == (m->info.dim == 3 ? 8 : 1));
    assert_true(x.has_pbc && x.pbc[0] == 1 && x.pbc[1] == (m->info.dim == 3) && x.pbc[2] == 0);
    assert_non_null(strstr(x.comment, "cycle=0 model=x"));
    for (uint64_t i = 0; i < x.n; i++) {
        const double *q = x.pos + 3 * i;
        assert_true(q[0] >= 0 && q[0] < 8 && q[2] >= 0.5 - 1e-9 && q[2] < x.cell[8]);
        if (m->info.dim == 2)
            assert_true(q[1] == 0);
        if (m->info.lattice)
            assert_true(q[0] - floor(q[0]) == 0.5 && q[2] - floor(q[2]) == 0.5);
    }
    fs_xyz_free(&x);

    void *s2 = model_create(model, a, &e, &st);
    if (st)
        fail_msg("%s from %s: %s", model, a, e.msg);
    model_write(model, s2, b);
    m->ops->destroy(s2);
    size_t na = 0, nb = 1;
    char *ta = fs_test_slurp(a, &na), *tb = fs_test_slurp(b, &nb);
    assert_true(ta && tb);
    assert_true(na == nb && memcmp(ta, tb, na) == 0);
    free(ta);
    free(tb);
}

static void lattice_round_trip(void **st)
{
    (void)st;
    round_trip("lattice3d");
    round_trip("lattice2d");
}

static void offlattice_round_trip(void **st)
{
    (void)st;
    round_trip("offlattice3d");
    round_trip("offlattice2d");
}

/* The writer's numbers are fs_fmt_double's (shortest round-trip text, tested
 * in test_dtoa.c), also on its fast path for halves, and read back exactly. */
static void numbers_as_printf(void **st)
{
    (void)st;
    const double v[] = {0,
                        -0.0,
                        0.5,
                        -0.5,
                        3,
                        -3.5,
                        1e15 - 0.5,
                        1e15,
                        1e15 + 2,
                        1e-300,
                        0.1,
                        123456789.5,
                        4503599627370495.5,
                        9007199254740993.0,
                        -1e300,
                        2.5e-8,
                        7.25,
                        1.0 / 3};
    size_t n = sizeof v / sizeof v[0];
    double pos[3 * 18];
    assert_int_equal(n, 18);
    for (size_t i = 0; i < n; i++) {
        pos[3 * i] = v[i];
        pos[3 * i + 1] = -v[i];
        pos[3 * i + 2] = v[n - 1 - i];
    }
    char path[512];
    snprintf(path, sizeof path, "%s/num.xyz", tmp);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    const fs_xyz_header h = {n, 3, {8, 8, 2.5}, 1, NULL, 0, NULL};
    assert_int_equal(fs_xyz_write(f, &h, pos), FS_OK);
    assert_int_equal(fclose(f), 0);
    char want[8192];
    size_t w = (size_t)snprintf(want, sizeof want,
                                "18\nLattice=\"8 0 0 0 8 0 0 0 2.5\" "
                                "Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T F\"\n");
    for (size_t i = 0; i < n; i++) {
        char t[3][32];
        for (int a = 0; a < 3; a++) {
            fs_fmt_double(pos[3 * i + a], t[a]);
            double back = strtod(t[a], NULL);
            assert_memory_equal(&back, &pos[3 * i + a], sizeof back);
        }
        w += (size_t)snprintf(want + w, sizeof want - w, "X %s %s %s 0.5\n", t[0], t[1], t[2]);
    }
    size_t got_n;
    char *got = fs_test_slurp(path, &got_n);
    assert_string_equal(got, want);
    free(got);
}

/* A 2D lattice header with a comment: no radius column, pbc "T F F". */
static void header_bytes(void **st)
{
    (void)st;
    char path[512];
    snprintf(path, sizeof path, "%s/h.xyz", tmp);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    const fs_xyz_header h = {1, 2, {16, 1, 3}, 0, "cycle=4", 0, NULL};
    fs_xyz_writer wr;
    assert_int_equal(fs_xyz_write_begin(&wr, f, &h), FS_OK);
    assert_int_equal(fs_xyz_write_row(&wr, 2.5, 0, 1.5), FS_OK);
    assert_int_equal(fs_xyz_write_end(&wr), FS_OK);
    assert_int_equal(fclose(f), 0);
    size_t n;
    char *got = fs_test_slurp(path, &n);
    assert_string_equal(got, "1\nLattice=\"16 0 0 0 1 0 0 0 3\" Properties=species:S:1:pos:R:3 "
                             "pbc=\"T F F\" cycle=4\nX 2.5 0 1.5\n");
    free(got);
}

/* Integer columns: declared NAME:I:1 after the radius, written in full
 * (negative, 64-bit), and read back by name; a row without values says -1. */
static void integer_columns(void **st)
{
    (void)st;
    char path[512];
    snprintf(path, sizeof path, "%s/i.xyz", tmp);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    static const char *const names[] = {"fragment", "cycle"};
    const fs_xyz_header h = {3, 3, {4, 4, 2}, 1, NULL, 2, names};
    fs_xyz_writer wr;
    const int64_t v[3][2] = {{0, 12}, {-7, INT64_MIN}, {INT64_MAX, 0}};
    assert_int_equal(fs_xyz_write_begin(&wr, f, &h), FS_OK);
    assert_int_equal(fs_xyz_write_rowi(&wr, 0.5, 1, 1.5, v[0]), FS_OK);
    assert_int_equal(fs_xyz_write_rowi(&wr, 1.5, 2, 0.5, v[1]), FS_OK);
    assert_int_equal(fs_xyz_write_rowi(&wr, 2.5, 3, 0.5, v[2]), FS_OK);
    assert_int_equal(fs_xyz_write_end(&wr), FS_OK);
    assert_int_equal(fclose(f), 0);
    char *got = fs_test_slurp(path, NULL);
    assert_string_equal(got, "3\nLattice=\"4 0 0 0 4 0 0 0 2\" "
                             "Properties=species:S:1:pos:R:3:radius:R:1:fragment:I:1:cycle:I:1 "
                             "pbc=\"T T F\"\n"
                             "X 0.5 1 1.5 0.5 0 12\n"
                             "X 1.5 2 0.5 0.5 -7 -9223372036854775808\n"
                             "X 2.5 3 0.5 0.5 9223372036854775807 0\n");
    free(got);
    for (int k = 0; k < 3; k++) {
        const char *const want[] = {names[k % 2], NULL};
        const fs_xyz_rules r = {1, 10, k < 2 ? want : NULL};
        fs_xyz x;
        fs_error e;
        f = fopen(path, "r");
        assert_int_equal(fs_xyz_read(f, path, &r, &x, &e), FS_OK);
        fclose(f);
        assert_int_equal(x.ncols, 7);
        assert_true(x.pos[3] == 1.5 && x.pos[4] == 2 && x.pos[5] == 0.5);
        if (k < 2)
            for (int i = 0; i < 3; i++)
                assert_true(x.prop[i] == v[i][k]);
        else
            assert_null(x.prop);
        fs_xyz_free(&x);
    }
}

/* A 10000-character comment line and a long row: fgets into 4096 bytes took
 * the rest of such a line for the next rows. */
static void long_lines(void **st)
{
    (void)st;
    size_t cap = 40000;
    char *text = malloc(cap), *pad = malloc(10001);
    assert_non_null(text);
    assert_non_null(pad);
    memset(pad, 'a', 10000);
    pad[10000] = '\0';
    snprintf(text, cap,
             "2\nnote=%s Lattice=\"8 0 0 0 8 0 0 0 4\" "
             "Properties=species:S:1:pos:R:3:radius:R:1\nX 0.5 0.5 0.5 0.5 %s\nX 1.5 0.5 0.5 0.5\n",
             pad, pad);
    assert_true(strlen(text) > 20000);
    const fs_xyz_rules rules = {1, 100, NULL};
    fs_xyz x;
    fs_error e;
    if (read_text(text, &rules, &x, &e))
        fail_msg("%s", e.msg);
    assert_int_equal(x.n, 2);
    assert_int_equal(x.ncols, 5);
    assert_true(strlen(x.comment) > 10000);
    assert_true(x.has_cell && x.cell[8] == 4);
    assert_true(x.pos[3] == 1.5 && x.pos[4] == 0.5 && x.pos[5] == 0.5);
    fs_xyz_free(&x);

    /* and as a model's --init */
    char path[512];
    put("long.xyz", text, path, sizeof path);
    fs_status s;
    void *lat = model_create("lattice3d", path, &e, &s);
    if (s)
        fail_msg("lattice3d: %s", e.msg);
    assert_int_equal(fs_model_lattice3d.ops->count(lat), 2);
    fs_model_lattice3d.ops->destroy(lat);
    free(text);
    free(pad);
}

/* What the reader accepts: CRLF, blanks, tabs, pos anywhere, blank lines at
 * the end. */
static void accepted(void **st)
{
    (void)st;
    static const char *const frag[] = {"fragment", "cluster", NULL};
    const fs_xyz_rules rules = {0, 10, frag};
    fs_xyz x;
    fs_error e;
    assert_int_equal(
        read_text(" 2 \r\nc\r\nX 1 2 3\r\n\tX\t4 5  6 \r\n\n \t\r\n\n", &rules, &x, &e), FS_OK);
    assert_true(x.n == 2 && x.pos[3] == 4 && x.pos[5] == 6 && x.prop == NULL);
    assert_string_equal(x.comment, "c");
    assert_true(!x.has_cell && !x.has_pbc);
    fs_xyz_free(&x);
    assert_int_equal(read_text("2\npbc=\"F T F\" Properties=id:I:1:species:S:1:pos:R:3:"
                               "cluster:I:1\n7 X 1 2 3 -4\n8 Y 4 5 6 9\n",
                               &rules, &x, &e),
                     FS_OK);
    assert_true(x.ncols == 6 && x.pos[0] == 1 && x.pos[5] == 6);
    assert_true(x.prop && x.prop[0] == -4 && x.prop[1] == 9);
    assert_true(x.has_pbc && !x.pbc[0] && x.pbc[1] && !x.pbc[2]);
    fs_xyz_free(&x);
    assert_int_equal(read_text("0\n\n", &rules, &x, &e), FS_OK);
    assert_int_equal(x.n, 0);
    fs_xyz_free(&x);
    char v[16];
    assert_int_equal(fs_xyz_comment_value("a=1 model=lattice2d ell=\"4\"", "ell", v, sizeof v), 1);
    assert_string_equal(v, "4");
    assert_int_equal(fs_xyz_comment_value("xmodel=3", "model", v, sizeof v), 0);
    /* the count alone */
    char path[512];
    put("c.xyz", "2\nc\nX 0 0 0\nX 1 1 1\n", path, sizeof path);
    FILE *f = fopen(path, "r");
    uint64_t n = 0;
    assert_int_equal(fs_xyz_read_count(f, "c.xyz", 1, 20, &n, &e), FS_OK);
    assert_int_equal(n, 2);
    rewind(f);
    assert_int_equal(fs_xyz_read_count(f, "c.xyz", 1, 1, &n, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "c.xyz:1: line 1 (the number of particles) must be an integer "
                                  "in [1, 1], got '2'"));
    fclose(f);
}

/* Every refusal names the file, the line and what is wrong. */
static void refused(void **st)
{
    (void)st;
    static const struct {
        const char *text, *say;
    } cases[] = {
        {"", "t.xyz:1: empty file: line 1 must be the number of particles"},
        {"x\nc\n", "t.xyz:1: line 1 (the number of particles) must be an integer in [1, 100], "
                   "got 'x'"},
        {"5 6\nc\n", "t.xyz:1: line 1"},
        {"-1\nc\n", "t.xyz:1: line 1"},
        {"\n3\nc\n", "t.xyz:1: line 1"},
        {"101\nc\n", "[1, 100], got '101'"},
        {"2\n", "t.xyz:1: the header says 2 particles but the file has room for at most 0"},
        {"1e3\nc\n", "t.xyz:1: line 1 (the number of particles) must be an integer in [1, 100], "
                     "got '1e3'"},
        {"3\nc\nX 0.5 0.5 0.5\nX 1 1 1\n", "t.xyz:5: the file ends after 2 particle lines, the "
                                           "header says 3"},
        {"1\nc\nX 0.5 zz 0.5\n", "t.xyz:3: line 3, particle 1 of 1: y must be a finite number, "
                                 "got 'zz'"},
        {"2\nc\nX 1 1 1\nX 0.5 0.5 nan\n", "t.xyz:4: line 4, particle 2 of 2: z must be"},
        {"1\nc\nX inf 0 0\n", "t.xyz:3: line 3, particle 1 of 1: x must be"},
        {"1\nc\nX 1e999 0 0\n", "x must be a finite number"},
        {"1\nc\nX 1.5abc 0 0\n", "got '1.5abc'"},
        {"1\nc\nX 1 2\n", "t.xyz:3: line 3, particle 1 of 1: expected 4 columns (species x y z), "
                          "found 3"},
        {"1\nc\n        \n", "expected 4 columns"},
        {"1\nProperties=species:S:1:pos:R:3:radius:R:1\nX 1 2 3\n", "expected 5 columns"},
        {"1\nProperties=species:S:1:position:R:3\nX 1 2 3\n",
         "t.xyz:2: Properties has no pos:R:3 column"},
        {"1\nProperties=species:S:1:pos:R\nX 1 2 3\n", "t.xyz:2: Properties must be"},
        {"1\nProperties=species:S:0:pos:R:3\nX 1 2 3\n", "t.xyz:2: Properties must be"},
        {"2\nProperties=species:S:1:pos:R:3:fragment:I:1\nX 1 2 3 4\nX 1 2 3 x\n",
         "t.xyz:4: line 4, particle 2 of 2: column 5 must be an integer, got 'x'"},
    };
    static const char *const frag[] = {"fragment", NULL};
    const fs_xyz_rules rules = {1, 100, frag};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fs_xyz x;
        fs_error e;
        fs_status s = read_text(cases[i].text, &rules, &x, &e);
        if (s != FS_EINVAL)
            fail_msg("case %zu: status %d", i, (int)s);
        if (!strstr(e.msg, cases[i].say))
            fail_msg("case %zu: '%s' does not say '%s'", i, e.msg, cases[i].say);
    }
}

/* The announced count is bounded by the bytes that follow it (a row takes at
 * least 8, "S 0 0 0" and its break) before anything is allocated: 12 bytes
 * announcing 866888888 particles asked for 20 GB. */
static void count_bounded_by_length(void **st)
{
    (void)st;
    const fs_xyz_rules rules = {1, 1000000000, NULL};
    fs_xyz x;
    fs_error e;
    assert_int_equal(read_text("866888888\nc\n", &rules, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "t.xyz:1: the header says 866888888 particles but the file "
                                  "has room for at most 0"));
    /* the tightest file that holds 2 rows, and one byte short of 3 */
    assert_int_equal(read_text("2\n\nS 0 0 0\nS 0 0 0", &rules, &x, &e), FS_OK);
    assert_int_equal(x.n, 2);
    fs_xyz_free(&x);
    assert_int_equal(read_text("3\n\nS 0 0 0\nS 0 0 0\nS 0 0", &rules, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "the header says 3 particles but the file has room for at "
                                  "most 2"));
    /* the count alone (the off-lattice models size their state by it) */
    char path[512];
    put("big.xyz", "866888888\nc\n", path, sizeof path);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    uint64_t n = 0;
    assert_int_equal(fs_xyz_read_count(f, "big.xyz", 1, 1000000000, &n, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "big.xyz:1: the header says 866888888 particles"));
    fclose(f);
    /* and as a model's --init, at once */
    fs_status s;
    void *m = model_create("offlattice3d", path, &e, &s);
    assert_null(m);
    assert_int_equal(s, FS_EINVAL);
    assert_non_null(strstr(e.msg, "room for at most 0"));
    m = model_create("lattice2d", path, &e, &s);
    assert_null(m);
    assert_int_equal(s, FS_EINVAL);
    assert_non_null(strstr(e.msg, "room for at most 0"));
}

/* A stream without a length (a pipe) has nothing to bound the count by. */
static void stream_without_length(void **st)
{
    (void)st;
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    const char text[] = "1\nc\nX 0 0 0\n";
    assert_int_equal(write(fd[1], text, sizeof text - 1), (ssize_t)(sizeof text - 1));
    close(fd[1]);
    FILE *f = fdopen(fd[0], "r");
    assert_non_null(f);
    const fs_xyz_rules rules = {1, 10, NULL};
    fs_xyz x;
    fs_error e;
    assert_int_equal(fs_xyz_read(f, "pipe", &rules, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "pipe: not a regular file"));
    fclose(f);
}

/* A line after the n-th row other than a blank one is refused: it was
 * ignored, so a file with a wrong count (or several frames) was read in part
 * without a word. */
static void lines_after_the_last_row(void **st)
{
    (void)st;
    const fs_xyz_rules rules = {1, 100, NULL};
    fs_xyz x;
    fs_error e;
    assert_int_equal(read_text("2\nc\nX 1 2 3\nX 4 5 6\nX 7 8 9\n", &rules, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "t.xyz:5: line 5: more lines than the 2 particles the header "
                                  "announces"));
    assert_int_equal(read_text("1\nc\nX 1 2 3\n\n  \njunk", &rules, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "t.xyz:6: line 6: more lines than the 1 particles"));
    /* a second frame */
    assert_int_equal(read_text("1\nc\nX 1 2 3\n1\nc\nX 1 2 4\n", &rules, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "t.xyz:4: line 4: more lines"));
    assert_non_null(strstr(e.msg, "several frames"));
}

/* Every XYZ reader opens its file as a regular file: fopen on a FIFO waited
 * for a writer forever, and a device was read as a file.  (An alarm turns a
 * reader that blocks into a failure instead of a hung test.) */
static void readers_refuse_what_is_not_a_file(void **st)
{
    (void)st;
    char fifo[512];
    snprintf(fifo, sizeof fifo, "%s/fifo.xyz", tmp);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    const char *const paths[] = {fifo, "/dev/null", tmp};
    alarm(30);
    for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++) {
        const char *models[] = {"lattice3d", "lattice2d", "offlattice3d", "offlattice2d"};
        for (size_t k = 0; k < 4; k++) {
            fs_error e;
            fs_status s;
            void *m = model_create(models[k], paths[i], &e, &s);
            assert_null(m);
            assert_int_equal(s, FS_EINVAL);
            if (!strstr(e.msg, i < 2 ? "not a regular file" : "it is a directory"))
                fail_msg("%s --init %s: %s", models[k], paths[i], e.msg);
        }
        fs_sdd_cluster c;
        fs_error e;
        assert_int_equal(fs_sdd_cluster_parse(paths[i], &c, &e), FS_EINVAL);
        if (!strstr(e.msg, i < 2 ? "not a regular file" : "it is a directory"))
            fail_msg("3D --shape %s: %s", paths[i], e.msg);
        assert_int_equal(fs_sdd2_cluster_parse(paths[i], &c, &e), FS_EINVAL);
        if (!strstr(e.msg, i < 2 ? "not a regular file" : "it is a directory"))
            fail_msg("2D --shape %s: %s", paths[i], e.msg);
    }
    alarm(0);
}

/* A NUL byte ended a line for the parsers, so "X 1 2 3\0junk" was read as a
 * clean row; and a read error was taken for the end of the file. */
static void binary_and_unreadable(void **st)
{
    (void)st;
    static const struct {
        const char *text;
        size_t len;
        const char *say;
    } cases[] = {
        {"1\0x\nc\nX 1 2 3\n", 14, "t.xyz:1: line 1 holds a NUL byte"},
        {"1\nc\0x\nX 1 2 3\n", 14, "t.xyz:2: line 2 holds a NUL byte"},
        {"1\nc\nX 1 2 3\0junk\n", 17, "t.xyz:3: line 3 holds a NUL byte"},
        {"1\nc\nX 1 2 3\n\0\n", 14, "t.xyz:4: line 4 holds a NUL byte"},
    };
    const fs_xyz_rules rules = {1, 100, NULL};
    char path[512];
    snprintf(path, sizeof path, "%s/t.xyz", tmp);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        assert_int_equal(fwrite(cases[i].text, 1, cases[i].len, f), cases[i].len);
        assert_int_equal(fclose(f), 0);
        assert_non_null(f = fopen(path, "rb"));
        fs_xyz x;
        fs_error e;
        fs_status s = fs_xyz_read(f, "t.xyz", &rules, &x, &e);
        fclose(f);
        if (s != FS_EINVAL || !strstr(e.msg, cases[i].say))
            fail_msg("case %zu: status %d, '%s' does not say '%s'", i, (int)s, s ? e.msg : "",
                     cases[i].say);
    }
    /* a stream that cannot be read (open for appending) */
    FILE *f = fopen(path, "a");
    assert_non_null(f);
    fs_xyz x;
    fs_error e;
    assert_int_equal(fs_xyz_read(f, "t.xyz", &rules, &x, &e), FS_EIO);
    assert_non_null(strstr(e.msg, "cannot read t.xyz at line 1"));
    fclose(f);
}

/* Every double the writer writes is read back: a subnormal coordinate (below
 * DBL_MIN, which strtod reports as an underflow) was refused, so fragsed could
 * write a packing.xyz it would not read.  (Found by reasoning about the
 * fuzz_xyz round trip; the input is in fuzz/crashes/xyz/.) */
static void subnormal_round_trip(void **st)
{
    (void)st;
    const double pos[6] = {0x1p-1070, -4.9406564584124654e-324, DBL_MIN / 3, 0.5, 1, 2};
    char path[512];
    snprintf(path, sizeof path, "%s/sub.xyz", tmp);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    const fs_xyz_header h = {2, 3, {8, 8, 8}, 0, NULL, 0, NULL};
    assert_int_equal(fs_xyz_write(f, &h, pos), FS_OK);
    assert_int_equal(fclose(f), 0);
    const fs_xyz_rules rules = {2, 2, NULL};
    fs_xyz x;
    fs_error e;
    assert_non_null(f = fopen(path, "r"));
    if (fs_xyz_read(f, "sub.xyz", &rules, &x, &e))
        fail_msg("%s", e.msg);
    fclose(f);
    assert_memory_equal(x.pos, pos, sizeof pos);
    fs_xyz_free(&x);
    /* an overflow is still refused */
    const fs_xyz_rules one = {1, 1, NULL};
    assert_int_equal(read_text("1\nc\nX 1e-400 1e400 0\n", &one, &x, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "y must be a finite number, got '1e400'"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lattice_round_trip),
        cmocka_unit_test(offlattice_round_trip),
        cmocka_unit_test(numbers_as_printf),
        cmocka_unit_test(integer_columns),
        cmocka_unit_test(header_bytes),
        cmocka_unit_test(long_lines),
        cmocka_unit_test(accepted),
        cmocka_unit_test(refused),
        cmocka_unit_test(count_bounded_by_length),
        cmocka_unit_test(stream_without_length),
        cmocka_unit_test(lines_after_the_last_row),
        cmocka_unit_test(readers_refuse_what_is_not_a_file),
        cmocka_unit_test(binary_and_unreadable),
        cmocka_unit_test(subnormal_round_trip),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
