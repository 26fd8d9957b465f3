/* test_options.c: the option tables (options.c): a table with every kind,
 * `--k v` and `--k=v`, flags, positional arguments, unknown options, missing
 * values, range errors that name the option and its range, and a help text
 * that lists every option with its default and range. */
#include "testutil.h"
#include "internal.h"
#include "options.h"

#include <math.h>

struct t_opts {
    int i;
    int64_t l;
    uint64_t u;
    double d, open;
    const char *s;
    char txt[8];
    int en;
    int64_t b;
    int fl, on;
    double z0, z1;
};

static fs_status set_pair(void *base, const char *v, const char *what, fs_error *e)
{
    struct t_opts *o = base;
    char *end;
    o->z0 = strtod(v, &end);
    if (*end != ':')
        return fs_fail(e, FS_EINVAL, "%s: expected Z0:Z1, got '%s'", what, v);
    o->z1 = strtod(end + 1, NULL);
    return FS_OK;
}

static const char *const views[] = {"side", "top", "perspective", NULL};

#define O(f) offsetof(struct t_opts, f)
static const fs_opt table[] = {
    {.name = "i",
     .kind = FS_OPT_INT,
     .offset = O(i),
     .lo = 0,
     .hi = 10,
     .def = "4",
     .metavar = "I",
     .help = "an int"},
    {.name = "l", .kind = FS_OPT_I64, .offset = O(l), .lo = -100, .hi = 100, .help = "an int64"},
    {.name = "u", .kind = FS_OPT_U64, .offset = O(u), .help = "a seed"},
    {.name = "d", .kind = FS_OPT_F64, .offset = O(d), .flo = 0.5, .fhi = 2, .help = "a double"},
    {.name = "open",
     .kind = FS_OPT_F64,
     .offset = O(open),
     .flo = 0,
     .fhi = 1,
     .open_lo = 1,
     .help = "open at 0"},
    {.name = "s", .kind = FS_OPT_STR, .offset = O(s), .metavar = "DIR", .help = "a string"},
    {.name = "txt", .kind = FS_OPT_TEXT, .offset = O(txt), .size = 8, .help = "a short copy"},
    {.name = "view",
     .kind = FS_OPT_ENUM,
     .offset = O(en),
     .words = views,
     .help = "a word\nsecond line of help"},
    {.name = "bool-key", .kind = FS_OPT_BOOL, .offset = O(b), .help = "0 or 1"},
    {.name = "fl", .kind = FS_OPT_FLAG, .offset = O(fl), .help = "a flag"},
    {.name = "no-on", .kind = FS_OPT_FLAG_OFF, .offset = O(on), .help = "clears on"},
    {.name = "slab",
     .kind = FS_OPT_FUNC,
     .offset = 0,
     .set = set_pair,
     .metavar = "Z0:Z1",
     .allowed = "Z0 < Z1",
     .help = "a pair"},
};
#define NT (sizeof table / sizeof table[0])

static struct t_opts defaults(void)
{
    struct t_opts o = {
        .i = 0, .l = 7, .u = 1, .d = 1, .open = 0.5, .s = NULL, .en = 1, .b = 0, .fl = 0, .on = 1};
    snprintf(o.txt, sizeof o.txt, "abc");
    assert_int_equal(fs_opt_defaults(table, NT, &o, NULL), FS_OK);
    return o;
}

/* Parse a NULL-terminated argument list (argv[0] is the command). */
static fs_status parse(struct t_opts *o, fs_opt_args *a, const char **pos, size_t maxpos,
                       char **argv, fs_error *e)
{
    static fs_opt_table t;
    t = (fs_opt_table){.opt = table, .n = NT, .base = o};
    *a = (fs_opt_args){.tables = &t, .ntables = 1, .pos = pos, .maxpos = maxpos};
    int argc = 0;
    while (argv[argc])
        argc++;
    return fs_opt_parse(a, argc, argv, e);
}

static void every_kind(void **st)
{
    (void)st;
    struct t_opts o = defaults();
    assert_int_equal(o.i, 4);
    fs_opt_args a;
    fs_error e;
    const char *pos[2];
    char *argv[] = {
        "cmd",           "--i",    "9",           "--l=-100",   "--u",  "18446744073709551615",
        "--d=2",         "--open", "1e-9",        "--s",        "here", "first",
        "--txt=1234567", "--view", "perspective", "--bool-key", "--fl", "--no-on",
        "--slab=1:2.5",  "second", NULL};
    assert_int_equal(parse(&o, &a, pos, 2, argv, &e), FS_OK);
    assert_int_equal(o.i, 9);
    assert_true(o.l == -100);
    assert_true(o.u == UINT64_MAX);
    assert_true(o.d == 2 && o.open == 1e-9);
    assert_string_equal(o.s, "here");
    assert_string_equal(o.txt, "1234567");
    assert_int_equal(o.en, 2);
    assert_true(o.b == 1);
    assert_int_equal(o.fl, 1);
    assert_int_equal(o.on, 0);
    assert_true(o.z0 == 1 && o.z1 == 2.5);
    assert_int_equal(a.npos, 2);
    assert_string_equal(pos[0], "first");
    assert_string_equal(pos[1], "second");
    assert_true(a.tables[0].seen == (UINT64_C(1) << NT) - 1);
    assert_false(a.help);
}

static void bools_repeats_and_help(void **st)
{
    (void)st;
    struct t_opts o = defaults();
    fs_opt_args a;
    fs_error e;
    /* "--bool-key 0" reads its value; alone it means 1; the last one wins;
     * '_' is '-' in names */
    char *a1[] = {"cmd", "--bool_key", "0", "--i", "1", "--i=2", NULL};
    assert_int_equal(parse(&o, &a, NULL, 0, a1, &e), FS_OK);
    assert_true(o.b == 0);
    assert_int_equal(o.i, 2);
    char *a2[] = {"cmd", "--bool-key", "--fl", NULL};
    assert_int_equal(parse(&o, &a, NULL, 0, a2, &e), FS_OK);
    assert_true(o.b == 1 && o.fl == 1);
    /* --help stops the parse, before a later bad option */
    char *a3[] = {"cmd", "--i", "3", "-h", "--bogus", NULL};
    assert_int_equal(parse(&o, &a, NULL, 0, a3, &e), FS_OK);
    assert_true(a.help);
}

struct bad {
    char *argv[6];
    const char *must_say[2];
};

static fs_status my_unknown(const char *key, fs_error *e)
{
    return fs_fail(e, FS_EINVAL, "no such thing as %s", key);
}

static void errors_name_the_option(void **st)
{
    (void)st;
    struct bad cases[] = {
        {{"cmd", "--colour", "blue"}, {"unknown option '--colour'", "--i, --l, --u"}},
        {{"cmd", "--i"}, {"option --i needs a value"}},
        {{"cmd", "--fl=1"}, {"option --fl takes no value"}},
        {{"cmd", "--i", "11"}, {"--i must be an integer in [0, 10], got '11'"}},
        {{"cmd", "--l", "x"}, {"--l must be an integer in [-100, 100], got 'x'"}},
        {{"cmd", "--u", "-1"}, {"--u must be an integer in [0, 18446744073709551615]"}},
        {{"cmd", "--d=0.25"}, {"--d must be a number in [0.5, 2], got '0.25'"}},
        {{"cmd", "--open", "0"}, {"--open must be a number in (0, 1], got '0'"}},
        {{"cmd", "--s="}, {"--s must not be empty"}},
        {{"cmd", "--txt", "12345678"}, {"--txt must be a non-empty text of at most 7"}},
        {{"cmd", "--view", "front"}, {"--view must be one of: side, top, perspective", "front"}},
        {{"cmd", "--bool-key=2"}, {"--bool-key must be an integer in [0, 1]"}},
        {{"cmd", "--bool-key", "2"}, {"--bool-key must be an integer in [0, 1], got '2'"}},
        {{"cmd", "--bool-key", "-1"}, {"--bool-key must be an integer in [0, 1], got '-1'"}},
        {{"cmd", "--slab", "1"}, {"--slab: expected Z0:Z1"}},
        {{"cmd", "stray"}, {"unexpected argument 'stray'"}},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        struct t_opts o = defaults();
        fs_opt_args a;
        fs_error e;
        assert_int_equal(parse(&o, &a, NULL, 0, cases[k].argv, &e), FS_EINVAL);
        for (int m = 0; m < 2 && cases[k].must_say[m]; m++)
            if (!strstr(e.msg, cases[k].must_say[m]))
                fail_msg("case %zu: '%s' lacks '%s'", k, e.msg, cases[k].must_say[m]);
    }
    /* a command may word the unknown-option message itself */
    struct t_opts o = defaults();
    fs_opt_table t = {.opt = table, .n = NT, .base = &o};
    fs_opt_args a = {.tables = &t, .ntables = 1, .unknown = my_unknown};
    fs_error e;
    char *argv[] = {"cmd", "--colour=blue", NULL};
    assert_int_equal(fs_opt_parse(&a, 2, argv, &e), FS_EINVAL);
    assert_string_equal(e.msg, "no such thing as colour");
}

static char *help_text(const fs_opt_table *t, size_t nt)
{
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    assert_non_null(f);
    fs_opt_help_all(f, t, nt);
    fclose(f);
    return buf;
}

static void help_lists_defaults_and_ranges(void **st)
{
    (void)st;
    struct t_opts o = defaults();
    fs_opt_table t = {.opt = table, .n = NT, .base = &o};
    char *h = help_text(&t, 1);
    const char *must[] = {
        "  --i I               an int\n                      default 4, allowed [0, 10]\n",
        "  --l                 an int64\n                      default 7, allowed [-100, 100]\n",
        "default 1, allowed [0, 2^64-1]",
        "default 1, allowed [0.5, 2]",
        "default 0.5, allowed (0, 1]",
        "  --s DIR             a string\n  --txt",
        "default abc\n",
        ("a word\n                      second line of help\n"
         "                      default top, allowed side, top, perspective\n"),
        "default 0, allowed 0 or 1",
        "  --fl                a flag\n  --no-on",
        "  --slab Z0:Z1        a pair\n                      allowed Z0 < Z1\n",
        "  --help              this text\n"};
    for (size_t k = 0; k < sizeof must / sizeof must[0]; k++)
        if (!strstr(h, must[k]))
            fail_msg("help lacks '%s':\n%s", must[k], h);
    free(h);
}

/* Suggestions: a slip of one or two edits (a swap counts one), or a prefix. */
static void suggestions(void **st)
{
    (void)st;
    static const char *const w[] = {"model",     "cycles", "checkpoint-every", "check", "seed",
                                    "dust-free", "L"};
    const size_t n = sizeof w / sizeof *w;
    const char *cases[][2] = {{"modle", "model"},
                              {"mdel", "model"},
                              {"cycle", "cycles"},
                              {"chek", "check"},
                              {"checkpoint", "checkpoint-every"},
                              {"dust_fre", "dust-free"},
                              {"sed", "seed"},
                              {"l", "L"},
                              {"zzzz", NULL},
                              {"colour", NULL},
                              {"x", NULL}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *got = fs_opt_suggest(cases[i][0], w, n);
        if (!got != !cases[i][1] || (got && strcmp(got, cases[i][1])))
            fail_msg("'%s': suggested %s, expected %s", cases[i][0], got ? got : "nothing",
                     cases[i][1] ? cases[i][1] : "nothing");
    }
}

/* The run parameters are an instance: their defaults are in range and their
 * help keeps its two lines per key. */
static void params_table(void **st)
{
    (void)st;
    size_t n;
    const fs_opt *k = fs_params_options(&n);
    assert_int_equal(n, 23);
    fs_params p;
    memset(&p, 0, sizeof p);
    fs_error e;
    assert_int_equal(fs_opt_defaults(k, n, &p, &e), FS_OK);
    assert_true(p.L == 48 && p.seed == 1 && p.eps_c == 1e-8 && p.save_initial == 1);
    assert_string_equal(p.model, "offlattice3d");
    fs_opt_table t = {.opt = k, .n = n};
    char *h = help_text(&t, 1);
    assert_non_null(strstr(h, "  --seed              random seed, 0 .. 2^64-1\n"
                              "                      default 1, allowed [0, 2^64-1]\n"));
    assert_non_null(strstr(h, "default offlattice3d, allowed lattice3d, "));
    free(h);
    assert_int_equal(fs_params_set(&p, "knife_shift", "1", &e), FS_OK);
    assert_true(fs_params_was_set(&p, "knife-shift"));
    assert_int_equal(fs_params_set(&p, "colour", "1", &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "unknown parameter 'colour' (known: model, L, ell"));
    /* save-at is kept sorted without repeats; due cycles are its own and
     * save-every's multiples */
    assert_string_equal(p.save_at, "none");
    assert_int_equal(fs_params_set(&p, "save-at", " 9,3 ,3,0", &e), FS_OK);
    assert_string_equal(p.save_at, "0,3,9");
    assert_int_equal(fs_params_set(&p, "save-every", "4", &e), FS_OK);
    const int due[13] = {1, 0, 0, 1, 1, 0, 0, 0, 1, 1, 0, 0, 1};
    for (int c = 0; c < 13; c++)
        assert_int_equal(fs_params_snapshot_due(&p, c), due[c]);
    p.cycles = 8;
    assert_int_equal(fs_params_validate(&p, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "save-at: every cycle must be in [0, cycles = 8], got 9"));
    p.cycles = 9;
    assert_int_equal(fs_params_validate(&p, &e), FS_OK);
    assert_int_equal(fs_params_set(&p, "save-at", "3;4", &e), FS_EINVAL);
    /* one wording for a bad cycle and a bad list */
    assert_non_null(strstr(e.msg, "save-at must be none or cycles in [0, 100000000] separated by "
                                  "commas or blanks (e.g. 0,1,2,3,50,100); '3;4' is not one"));
    assert_string_equal(p.save_at, "0,3,9"); /* a refused value changes nothing */
    /* blanks separate too (a sweep file's commas make an axis) */
    assert_int_equal(fs_params_set(&p, "save-at", "9 3  0", &e), FS_OK);
    assert_string_equal(p.save_at, "0,3,9");
    assert_int_equal(fs_params_set(&p, "save-at", "1, ,2", &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "cycles in [0, 100000000] separated by commas or blanks"));
    assert_int_equal(fs_params_set(&p, "save-at", "none", &e), FS_OK);
    assert_string_equal(p.save_at, "none");
    /* a list filled in by a library caller is read as the parser reads it */
    p.save_every = 0;
    strcpy(p.save_at, "4 7");
    assert_int_equal(fs_params_validate(&p, &e), FS_OK);
    assert_true(fs_params_snapshot_due(&p, 7) && fs_params_snapshot_due(&p, 4));
    assert_false(fs_params_snapshot_due(&p, 5));
    strcpy(p.save_at, "4,x");
    assert_int_equal(fs_params_validate(&p, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "save-at must be none or"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_kind),
        cmocka_unit_test(bools_repeats_and_help),
        cmocka_unit_test(errors_name_the_option),
        cmocka_unit_test(help_lists_defaults_and_ranges),
        cmocka_unit_test(params_table),
        cmocka_unit_test(suggestions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
