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
    if (m->ops->validate)
        return m->ops->validate(p, e);
    return FS_OK;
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
