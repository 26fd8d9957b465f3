/* params.c: the parameters of a run: defaults, ranges, parsing, validation,
 * and the canonical `key = value` text that is written to `params`, read back
 * by --config and stored in checkpoints.  One option table (options.h)
 * describes every key, so the help text, the parser and the file format
 * cannot disagree; `fragsed run` parses its flags with the same table.
 */
#include "fragsed.h"
#include "internal.h"
#include "options.h"
#include "parse.h"

#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

/* Bit of fs_opt.flags: the key determines the results (goes into the canonical text). */
#define RESULT 1u

#define OFF(f) offsetof(fs_params, f)
#define XSTR(x) STR(x)
#define STR(x) #x

/* The bounds of a 3D model, which the option table (2D) cannot state alone. */
#define MAX_L_3D 16384
#define MAX_ELL_3D 256

/* The largest cycle number (the cycles key's upper bound). */
#define MAX_CYCLES 100000000

static fs_status set_save_at(void *base, const char *value, const char *what, fs_error *e);
static fs_status check_snapshots(const fs_params *p, fs_error *e);

static const fs_opt keys[] = {
    {.name = "model",
     .kind = FS_OPT_TEXT,
     .offset = OFF(model),
     .size = FS_NAME_MAX,
     .def = "offlattice3d",
     .help = "model (the models of docs/model.md that this build has)",
     .allowed_fn = fs_model_names,
     .flags = RESULT},
    /* The table holds the 2D bounds; fs_params_validate the 3D ones, each model its own. */
    {.name = "L",
     .kind = FS_OPT_I64,
     .offset = OFF(L),
     .lo = 1,
     .hi = 65536,
     .def = "48",
     .help = "horizontal period, a multiple of ell",
     .allowed = "[1, 65536] in 2D, [1, " XSTR(MAX_L_3D) "] in 3D; off-lattice: L >= 2 ell",
     .flags = RESULT},
    {.name = "ell",
     .kind = FS_OPT_I64,
     .offset = OFF(ell),
     .lo = 1,
     .hi = 512,
     .def = "8",
     .help = "fragmentation length (knife spacing)",
     .allowed = "[1, 512] in 2D, [1, " XSTR(MAX_ELL_3D) "] in 3D, [1, 64] off-lattice",
     .flags = RESULT},
    {.name = "N",
     .kind = FS_OPT_I64,
     .offset = OFF(N),
     .lo = 1,
     .hi = 1000000000,
     .def = "60000",
     .help = "number of particles (with --init PATH: taken from the file)",
     .flags = RESULT},
    {.name = "cycles",
     .kind = FS_OPT_I64,
     .offset = OFF(cycles),
     .lo = 0,
     .hi = 100000000,
     .def = "60",
     .help = "number of fragmentation-sedimentation cycles T",
     .flags = RESULT},
    {.name = "seed",
     .kind = FS_OPT_U64,
     .offset = OFF(seed),
     .def = "1",
     .help = "random seed, 0 .. 2^64-1",
     .flags = RESULT},
    {.name = "init",
     .kind = FS_OPT_TEXT,
     .offset = OFF(init),
     .size = FS_PATH_MAX,
     .def = "dense",
     .help = "initial packing: dense, needle, or the path of an extended XYZ file",
     .allowed = "text",
     .flags = RESULT},
    {.name = "knife-shift",
     .kind = FS_OPT_BOOL,
     .offset = OFF(knife_shift),
     .def = "0",
     .help = "1: shift the knife mesh by a random offset every cycle",
     .flags = RESULT},
    {.name = "eps-c",
     .kind = FS_OPT_F64,
     .offset = OFF(eps_c),
     .flo = 1e-12,
     .fhi = 1e-3,
     .def = "1e-08",
     .help = "off-lattice: contact tolerance on the centre distance (docs/model.md §3)",
     .flags = RESULT},
    {.name = "dphi",
     .kind = FS_OPT_F64,
     .offset = OFF(dphi),
     .flo = 1e-6,
     .fhi = 1.0,
     .def = "0.01",
     .help = "off-lattice: angle of a frustrated step, radians (docs/model.md §7.6)",
     .flags = RESULT},
    {.name = "dust-free",
     .kind = FS_OPT_BOOL,
     .offset = OFF(dust_free),
     .def = "0",
     .help = "1: the dust-free variant (docs/model.md §9): dust replaced by duplicated chunks",
     .flags = RESULT},
    {.name = "dust-threshold",
     .kind = FS_OPT_I64,
     .offset = OFF(dust_threshold),
     .lo = 0,
     .hi = 1000000000,
     .def = "0",
     .help = "dust-free: fragments lighter than this are dust; 0: automatic (docs/design.md)",
     .flags = RESULT},
    {.name = "dust-warmup",
     .kind = FS_OPT_I64,
     .offset = OFF(dust_warmup),
     .lo = -1,
     .hi = 100000000,
     .def = "-1",
     .help = "dust-free, automatic threshold: normal cycles before the variant starts; -1: T/4",
     .flags = RESULT},
    {.name = "dust-from",
     .kind = FS_OPT_TEXT,
     .offset = OFF(dust_from),
     .size = FS_PATH_MAX,
     .def = "none",
     .help = "dust-free, automatic threshold: take it from this normal run's fragments.csv",
     .allowed = "text",
     .flags = RESULT},
    {.name = "steady-from",
     .kind = FS_OPT_I64,
     .offset = OFF(steady_from),
     .lo = -1,
     .hi = 100000000,
     .def = "-1",
     .help = "first cycle of the steady state for fragments.csv and the summary; -1: T/2",
     .flags = RESULT},
    {.name = "checkpoint-every",
     .kind = FS_OPT_I64,
     .offset = OFF(checkpoint_every),
     .lo = 1,
     .hi = 100000000,
     .def = "10",
     .help = "cycles between checkpoints (one is also written at the end)"},
    {.name = "save-initial",
     .kind = FS_OPT_BOOL,
     .offset = OFF(save_initial),
     .def = "1",
     .help = "1: also write the initial packing as packing-0.xyz (for snapshots)"},
    {.name = "vtk",
     .kind = FS_OPT_BOOL,
     .offset = OFF(vtk),
     .def = "0",
     .help = "1: also write every packing file as VTK PolyData (packing.vtp, ParaView)"},
    {.name = "save-every",
     .kind = FS_OPT_I64,
     .offset = OFF(save_every),
     .lo = 0,
     .hi = MAX_CYCLES,
     .def = "0",
     .metavar = "K",
     .allowed = "0, or [1, cycles]",
     .help = "also write packing t as packing-t.xyz for t = 0, K, 2K, ... <= T; 0: never"},
    {.name = "save-at",
     .kind = FS_OPT_FUNC,
     .offset = OFF(save_at),
     .set = set_save_at,
     .def = "none",
     .metavar = "T1,T2,...",
     .allowed = "none, or cycles in [0, cycles] separated by commas or blanks",
     .help = "also write packing t as packing-t.xyz for each listed t\n"
             "(e.g. 0,1,2,3,50,100: the chapter's Fig. 3; in a sweep\n"
             "file, where commas make an axis: 0 1 2 3 50 100)"},
    {.name = "threads",
     .kind = FS_OPT_I64,
     .offset = OFF(threads),
     .lo = 0,
     .hi = 1024,
     .def = "0",
     .help = "worker threads; 0: all cores; at most " XSTR(
         FS_THREADS_PER_CORE) " per core are used\n"
                              "(results do not depend on it)"},
    {.name = "check",
     .kind = FS_OPT_BOOL,
     .offset = OFF(check),
     .def = "0",
     .help = "1: verify mass, no double occupancy and support after every cycle"},
    {.name = "out",
     .kind = FS_OPT_TEXT,
     .offset = OFF(out),
     .size = FS_PATH_MAX,
     .def = "fragsed-run",
     .help = "run directory to create (must not exist, or be empty); when not given:\n"
             "fragsed-run, or the first free of fragsed-run-2, -3, ... (the out key\n"
             "of a --config file is not used, so --config DIR/params reruns a job)",
     .allowed = "text"},
};
#define NKEYS (sizeof keys / sizeof keys[0])

const fs_opt *fs_params_options(size_t *n)
{
    *n = NKEYS;
    return keys;
}

static const fs_opt *find_key(const char *name) { return fs_opt_find(keys, NKEYS, name); }

static fs_status set_key(fs_params *p, const fs_opt *k, const char *value, fs_error *e)
{
    return fs_opt_set(k, p, value, k->name, e);
}

fs_status fs_params_unknown(const char *key, fs_error *e)
{
    char known[512];
    fs_params_keys(known, sizeof known);
    return fs_fail(e, FS_EINVAL, "unknown parameter '%s' (known: %s)", key, known);
}

void fs_params_default(fs_params *p)
{
    memset(p, 0, sizeof *p);
    fs_status st = fs_opt_defaults(keys, NKEYS, p, NULL);
    (void)st; /* the defaults are in range: test_options checks it */
    p->set_mask = 0;
}

fs_status fs_params_set(fs_params *p, const char *key, const char *value, fs_error *e)
{
    const fs_opt *k = find_key(key);
    if (!k)
        return fs_params_unknown(key, e);
    fs_status st = set_key(p, k, value, e);
    if (st == FS_OK)
        p->set_mask |= 1u << (k - keys);
    return st;
}

int fs_params_was_set(const fs_params *p, const char *key)
{
    const fs_opt *k = find_key(key);
    return k && (p->set_mask & (1u << (k - keys)));
}

void fs_params_keys(char *buf, size_t n) { fs_opt_names(keys, NKEYS, "", buf, n); }

fs_status fs_params_parse_text(fs_params *p, const char *text, const char *origin,
                               unsigned keep_mask, fs_error *e)
{
    char line[FS_PATH_MAX + 128];
    int lineno = 0, first[NKEYS] = {0}; /* line of each key's first appearance */
    const char *s = text;
    if (!strncmp(text, FS_UTF8_BOM, 3))
        return fs_fail(e, FS_EINVAL, "%s: %s", origin, FS_BOM_ADVICE);
    char *l;
    int got;
    while ((got = fs_kv_line(&s, line, sizeof line, &lineno, &l)) > 0) {
        char *eq = strchr(l, '=');
        if (!eq)
            return fs_fail(e, FS_EINVAL, "%s:%d: expected 'key = value', got '%s'", origin, lineno,
                           l);
        *eq = 0;
        char *key = fs_trim(l), *val = fs_trim(eq + 1);
        const fs_opt *k = find_key(key);
        if (!k) {
            fs_error sub;
            fs_params_unknown(key, &sub);
            const char *names[64];
            for (size_t i = 0; i < NKEYS; i++)
                names[i] = keys[i].name;
            const char *sg = fs_opt_suggest(key, names, NKEYS);
            return fs_fail(e, FS_EINVAL, "%s:%d: %s%s%s%s", origin, lineno, sub.msg,
                           sg ? " (did you mean '" : "", sg ? sg : "", sg ? "'?)" : "");
        }
        /* A repeated key is an error, not "the last one wins": which of two
         * values a run used would otherwise depend on a rule nobody reads. */
        if (first[k - keys])
            return fs_fail(e, FS_EINVAL,
                           "%s:%d: key '%s' given twice (first on line %d); give "
                           "it once",
                           origin, lineno, k->name, first[k - keys]);
        first[k - keys] = lineno;
        if (keep_mask & (1u << (k - keys)))
            continue; /* given on the command line: the flag wins */
        fs_error sub;
        if (set_key(p, k, val, &sub) != FS_OK)
            return fs_fail(e, FS_EINVAL, "%s:%d: %s", origin, lineno, sub.msg);
        p->set_mask |= 1u << (k - keys);
    }
    if (got < 0)
        return fs_fail(e, FS_EINVAL,
                       "%s:%d: line too long (over %zu characters; no key or value is that long)",
                       origin, lineno, sizeof line - 1);
    return FS_OK;
}

fs_status fs_params_load(fs_params *p, const char *path, fs_error *e)
{
    char *text;
    fs_status st = fs_read_text(path, "config", &text, e);
    if (st)
        return st;
    st = fs_params_parse_text(p, text, path, p->set_mask, e);
    free(text);
    return st;
}

int64_t fs_params_steady_from(const fs_params *p)
{
    return p->steady_from < 0 ? p->cycles / 2 : p->steady_from;
}

fs_status fs_params_validate(const fs_params *p, fs_error *e)
{
    const fs_model *m = fs_model_find(p->model);
    if (!m) {
        char names[256], words[256];
        fs_model_names(names, sizeof names);
        memcpy(words, names, sizeof words);
        const char *w[16];
        size_t nw = 0;
        char *save = NULL;
        for (char *t = strtok_r(words, ", ", &save); t && nw < 16; t = strtok_r(NULL, ", ", &save))
            w[nw++] = t;
        const char *sg = fs_opt_suggest(p->model, w, nw);
        return fs_fail(e, FS_EINVAL, "model must be one of: %s; got '%s'%s%s%s", names, p->model,
                       sg ? " (did you mean '" : "", sg ? sg : "", sg ? "'?)" : "");
    }
    if (p->L % p->ell != 0)
        return fs_fail(e, FS_EINVAL,
                       "L must be a multiple of ell: got L = %" PRId64 ", ell = %" PRId64, p->L,
                       p->ell);
    if (m->info.dim == 3 && p->ell > MAX_ELL_3D)
        return fs_fail(e, FS_EINVAL, "ell must be in [1, %d] for a 3D model (%s), got %" PRId64,
                       MAX_ELL_3D, p->model, p->ell);
    if (m->info.dim == 3 && p->L > MAX_L_3D)
        return fs_fail(e, FS_EINVAL, "L must be in [1, %d] for a 3D model (%s), got %" PRId64,
                       MAX_L_3D, p->model, p->L);
    if (p->steady_from > p->cycles)
        return fs_fail(e, FS_EINVAL,
                       "steady-from must be -1 or in [0, cycles = %" PRId64 "], got %" PRId64,
                       p->cycles, p->steady_from);
    if (p->dust_free && !m->ops->dustfree)
        return fs_fail(e, FS_EINVAL, "dust-free is not available for model %s", p->model);
    if (p->dust_warmup > p->cycles)
        return fs_fail(e, FS_EINVAL,
                       "dust-warmup must be -1 or in [0, cycles = %" PRId64 "], got %" PRId64,
                       p->cycles, p->dust_warmup);
    fs_status st = check_snapshots(p, e);
    if (st)
        return st;
    if (m->ops->validate)
        return m->ops->validate(p, e);
    return FS_OK;
}

/* The cycles of a save-at list: "none" (n = 0), or decimal integers in
 * [0, MAX_CYCLES] separated by commas or blanks (a sweep file reads commas as
 * an axis: `save-at = 0 1 2 50` there); at most max of them. */
static fs_status save_at_parse(const char *text, int64_t *out, size_t max, size_t *n,
                               const char *what, fs_error *e)
{
    *n = 0;
    if (!strcmp(text, "none"))
        return FS_OK;
    const char *s = text + strspn(text, " \t");
    while (*s) {
        char num[32];
        size_t len = strcspn(s, ", \t");
        if (len == 0 || len >= sizeof num || *n == max)
            return fs_fail(e, FS_EINVAL,
                           "%s must be none or at most %zu cycles in [0, %d] separated by "
                           "commas or blanks (e.g. 0,1,2,3,50,100), got '%s'",
                           what, max, MAX_CYCLES, text);
        memcpy(num, s, len);
        num[len] = '\0';
        if (fs_parse_i64(num, 0, MAX_CYCLES, what, &out[*n], NULL))
            return fs_fail(e, FS_EINVAL,
                           "%s must be none or cycles in [0, %d] separated by commas or "
                           "blanks (e.g. 0,1,2,3,50,100); '%s' is not one",
                           what, MAX_CYCLES, num);
        (*n)++;
        s += len + strspn(s + len, " \t");
        if (*s == ',') { /* a comma must be followed by another cycle */
            s++;
            s += strspn(s, " \t");
            if (!*s || *s == ',')
                return fs_fail(e, FS_EINVAL,
                               "%s must be none or at most %zu cycles in [0, %d] separated by "
                               "commas or blanks (e.g. 0,1,2,3,50,100), got '%s'",
                               what, max, MAX_CYCLES, text);
        }
    }
    if (*n == 0)
        return fs_fail(e, FS_EINVAL, "%s must be none or a list of cycles, got '%s'", what, text);
    return FS_OK;
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* save-at: checked, then kept sorted and without repeats ("none" when empty). */
static fs_status set_save_at(void *base, const char *value, const char *what, fs_error *e)
{
    int64_t t[FS_SAVE_AT_MAX / 2];
    size_t n;
    if (strlen(value) >= FS_SAVE_AT_MAX)
        return fs_fail(e, FS_EINVAL, "%s: a list of at most %d characters, got %zu", what,
                       FS_SAVE_AT_MAX - 1, strlen(value));
    fs_status st = save_at_parse(value, t, sizeof t / sizeof *t, &n, what, e);
    if (st)
        return st;
    qsort(t, n, sizeof *t, cmp_i64);
    char *out = (char *)base + OFF(save_at);
    size_t used = 0;
    strcpy(out, "none");
    /* never longer than the value (no blanks, no leading zeros, no repeats) */
    for (size_t i = 0; i < n && used < FS_SAVE_AT_MAX; i++)
        if (i == 0 || t[i] != t[i - 1])
            used += (size_t)snprintf(out + used, FS_SAVE_AT_MAX - used, "%s%" PRId64,
                                     used ? "," : "", t[i]);
    return FS_OK;
}

/* save-every and save-at against the number of cycles (the list is read
 * again: a caller of the library may have filled it in by hand). */
static fs_status check_snapshots(const fs_params *p, fs_error *e)
{
    if (p->save_every < 0 || p->save_every > p->cycles)
        return fs_fail(e, FS_EINVAL,
                       "save-every must be 0 or in [1, cycles = %" PRId64 "], got %" PRId64,
                       p->cycles, p->save_every);
    int64_t t[FS_SAVE_AT_MAX / 2];
    size_t n;
    if (!memchr(p->save_at, '\0', sizeof p->save_at))
        return fs_fail(e, FS_EINVAL, "save-at: a list of at most %d characters",
                       FS_SAVE_AT_MAX - 1);
    fs_status st = save_at_parse(p->save_at, t, sizeof t / sizeof *t, &n, "save-at", e);
    for (size_t i = 0; !st && i < n; i++)
        if (t[i] > p->cycles)
            st = fs_fail(e, FS_EINVAL,
                         "save-at: every cycle must be in [0, cycles = %" PRId64 "], got %" PRId64,
                         p->cycles, t[i]);
    return st;
}

int fs_params_snapshot_due(const fs_params *p, int64_t t)
{
    if (p->save_every > 0 && t % p->save_every == 0)
        return 1;
    if (!strcmp(p->save_at, "none"))
        return 0;
    /* the list as fs_params_validate read it (also one filled in by hand) */
    int64_t c[FS_SAVE_AT_MAX / 2];
    size_t n;
    if (!memchr(p->save_at, '\0', sizeof p->save_at) ||
        save_at_parse(p->save_at, c, sizeof c / sizeof *c, &n, "save-at", NULL))
        return 0;
    for (size_t i = 0; i < n; i++)
        if (c[i] == t)
            return 1;
    return 0;
}

int64_t fs_params_dust_warmup(const fs_params *p)
{
    if (!p->dust_free)
        return INT64_MAX;
    if (p->dust_threshold > 0 || strcmp(p->dust_from, "none"))
        return 0; /* the threshold is known from the start */
    return p->dust_warmup < 0 ? p->cycles / 4 : p->dust_warmup;
}

static size_t format_keys(const fs_params *p, char *buf, size_t n, int all)
{
    size_t used = 0;
    for (size_t i = 0; i < NKEYS; i++) {
        const fs_opt *k = &keys[i];
        if (!(k->flags & RESULT) && !all)
            continue;
        const char *base = (const char *)p + k->offset;
        char val[FS_PATH_MAX + 32];
        switch (k->kind) {
        case FS_OPT_I64:
        case FS_OPT_BOOL: {
            int64_t v;
            memcpy(&v, base, sizeof v);
            snprintf(val, sizeof val, "%" PRId64, v);
            break;
        }
        case FS_OPT_U64: {
            uint64_t v;
            memcpy(&v, base, sizeof v);
            snprintf(val, sizeof val, "%" PRIu64, v);
            break;
        }
        case FS_OPT_F64: {
            double v;
            memcpy(&v, base, sizeof v);
            snprintf(val, sizeof val, "%.17g", v);
            break;
        }
        default: snprintf(val, sizeof val, "%s", base);
        }
        int w = snprintf(buf + used, used < n ? n - used : 0, "%s = %s\n", k->name, val);
        used += (size_t)w;
    }
    return used;
}

size_t fs_params_format(const fs_params *p, char *buf, size_t n)
{
    return format_keys(p, buf, n, 0);
}

size_t fs_params_format_all(const fs_params *p, char *buf, size_t n)
{
    return format_keys(p, buf, n, 1);
}

void fs_params_help(FILE *f)
{
    fs_opt_table t = {.opt = keys, .n = NKEYS};
    fs_opt_help(f, &t);
}
