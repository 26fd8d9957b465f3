/* params.c: the parameters of a run: defaults, ranges, parsing, validation,
 * and the canonical `key = value` text that is written to `params`, read back
 * by --config and stored in checkpoints.  One table describes every key, so
 * the help text, the parser and the file format cannot disagree.
 */
#include "fragsed.h"
#include "internal.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

enum kind { K_INT, K_U64, K_NAME, K_PATH, K_BOOL, K_DBL };

struct key {
    const char *name;
    enum kind kind;
    size_t offset;
    int64_t lo, hi;       /* allowed range for K_INT */
    const char *def;      /* default, as text */
    const char *help;
    int result;           /* 1: determines the results (goes into the canonical text) */
    double dlo, dhi;      /* allowed range for K_DBL */
};

#define OFF(f) offsetof(fs_params, f)

static const struct key keys[] = {
    {"model", K_NAME, OFF(model), 0, 0, "offlattice3d",
     "model (the models of MODEL.md that this build has)", 1, 0, 0},
    {"L", K_INT, OFF(L), 1, 65536, "48",
     "horizontal period, a multiple of ell", 1, 0, 0},
    {"ell", K_INT, OFF(ell), 1, 512, "8",
     "fragmentation length (knife spacing); at most 256 in 3D", 1, 0, 0},
    {"N", K_INT, OFF(N), 1, 1000000000, "60000",
     "number of particles (with --init PATH: taken from the file)", 1, 0, 0},
    {"cycles", K_INT, OFF(cycles), 0, 100000000, "60",
     "number of fragmentation-sedimentation cycles T", 1, 0, 0},
    {"seed", K_U64, OFF(seed), 0, 0, "1",
     "random seed, 0 .. 2^64-1", 1, 0, 0},
    {"init", K_PATH, OFF(init), 0, 0, "dense",
     "initial packing: dense, needle, or the path of an extended XYZ file", 1, 0, 0},
    {"knife-shift", K_BOOL, OFF(knife_shift), 0, 1, "0",
     "1: shift the knife mesh by a random offset every cycle", 1, 0, 0},
    {"eps-c", K_DBL, OFF(eps_c), 0, 0, "1e-08",
     "off-lattice: contact tolerance on the centre distance (MODEL.md 2)", 1, 1e-12, 1e-3},
    {"dphi", K_DBL, OFF(dphi), 0, 0, "0.01",
     "off-lattice: angle of a frustrated step, radians (sdd.md 4)", 1, 1e-6, 1.0},
    {"dust-free", K_BOOL, OFF(dust_free), 0, 1, "0",
     "1: the dust-free variant (MODEL.md 7): dust replaced by duplicated chunks", 1, 0, 0},
    {"dust-threshold", K_INT, OFF(dust_threshold), 0, 1000000000, "0",
     "dust-free: fragments lighter than this are dust; 0: automatic (docs/design.md)", 1, 0, 0},
    {"dust-warmup", K_INT, OFF(dust_warmup), -1, 100000000, "-1",
     "dust-free, automatic threshold: normal cycles before the variant starts; -1: T/4", 1, 0, 0},
    {"dust-from", K_PATH, OFF(dust_from), 0, 0, "none",
     "dust-free, automatic threshold: take it from this normal run's fragments.csv", 1, 0, 0},
    {"steady-from", K_INT, OFF(steady_from), -1, 100000000, "-1",
     "first cycle of the steady state for fragments.csv and the summary; -1: T/2", 1, 0, 0},
    {"checkpoint-every", K_INT, OFF(checkpoint_every), 1, 100000000, "10",
     "cycles between checkpoints (one is also written at the end)", 0, 0, 0},
    {"save-initial", K_BOOL, OFF(save_initial), 0, 1, "1",
     "1: also write the initial packing as packing-0.xyz (for snapshots)", 0, 0, 0},
    {"threads", K_INT, OFF(threads), 0, 1024, "0",
     "worker threads; 0: all cores (results do not depend on it)", 0, 0, 0},
    {"check", K_BOOL, OFF(check), 0, 1, "0",
     "1: verify mass, no double occupancy and support after every cycle", 0, 0, 0},
    {"out", K_PATH, OFF(out), 0, 0, "fragsed-run",
     "run directory to create (must not exist, or be empty)", 0, 0, 0},
};
#define NKEYS (sizeof keys / sizeof keys[0])

static const struct key *find_key(const char *name)
{
    char norm[64];
    size_t n = strlen(name);
    if (n >= sizeof norm)
        return NULL;
    for (size_t i = 0; i <= n; i++)
        norm[i] = name[i] == '_' ? '-' : name[i];
    for (size_t i = 0; i < NKEYS; i++)
        if (strcmp(keys[i].name, norm) == 0)
            return &keys[i];
    return NULL;
}

static int parse_i64(const char *s, int64_t *v)
{
    char *end;
    errno = 0;
    long long x = strtoll(s, &end, 10);
    if (errno || end == s)
        return -1;
    while (isspace((unsigned char)*end))
        end++;
    if (*end)
        return -1;
    *v = x;
    return 0;
}

static int parse_u64(const char *s, uint64_t *v)
{
    char *end;
    while (isspace((unsigned char)*s))
        s++;
    if (*s == '-' || *s == '+')
        return -1;
    errno = 0;
    unsigned long long x = strtoull(s, &end, 10);
    if (errno || end == s)
        return -1;
    while (isspace((unsigned char)*end))
        end++;
    if (*end)
        return -1;
    *v = x;
    return 0;
}

static fs_status set_key(fs_params *p, const struct key *k, const char *value, fs_error *e)
{
    char *base = (char *)p + k->offset;
    switch (k->kind) {
    case K_INT:
    case K_BOOL: {
        int64_t v;
        if (parse_i64(value, &v) || v < k->lo || v > k->hi)
            return fs_fail(e, FS_EINVAL,
                           "%s must be an integer in [%" PRId64 ", %" PRId64 "], got '%s'",
                           k->name, k->lo, k->hi, value);
        memcpy(base, &v, sizeof v);
        return FS_OK;
    }
    case K_U64: {
        uint64_t v;
        if (parse_u64(value, &v))
            return fs_fail(e, FS_EINVAL,
                           "%s must be an integer in [0, 18446744073709551615], got '%s'",
                           k->name, value);
        memcpy(base, &v, sizeof v);
        return FS_OK;
    }
    case K_DBL: {
        char *end;
        errno = 0;
        double v = strtod(value, &end);
        while (isspace((unsigned char)*end))
            end++;
        if (errno || end == value || *end || !(v >= k->dlo && v <= k->dhi))
            return fs_fail(e, FS_EINVAL, "%s must be a number in [%g, %g], got '%s'", k->name,
                           k->dlo, k->dhi, value);
        memcpy(base, &v, sizeof v);
        return FS_OK;
    }
    case K_NAME:
    case K_PATH: {
        size_t cap = k->kind == K_NAME ? FS_NAME_MAX : FS_PATH_MAX;
        size_t n = strlen(value);
        if (n == 0 || n >= cap)
            return fs_fail(e, FS_EINVAL, "%s must be a non-empty text of at most %zu characters",
                           k->name, cap - 1);
        if (strchr(value, '\n'))
            return fs_fail(e, FS_EINVAL, "%s must not contain a line break", k->name);
        memcpy(base, value, n + 1);
        return FS_OK;
    }
    }
    return FS_EINVAL;
}

void fs_params_default(fs_params *p)
{
    memset(p, 0, sizeof *p);
    for (size_t i = 0; i < NKEYS; i++) {
        fs_status st = set_key(p, &keys[i], keys[i].def, NULL);
        (void)st;
    }
    p->set_mask = 0;
}

fs_status fs_params_set(fs_params *p, const char *key, const char *value, fs_error *e)
{
    const struct key *k = find_key(key);
    if (!k) {
        fs_error tmp;
        fs_params_keys(tmp.msg, sizeof tmp.msg);
        return fs_fail(e, FS_EINVAL, "unknown parameter '%s' (known: %s)", key, tmp.msg);
    }
    fs_status st = set_key(p, k, value, e);
    if (st == FS_OK)
        p->set_mask |= 1u << (k - keys);
    return st;
}

int fs_params_was_set(const fs_params *p, const char *key)
{
    const struct key *k = find_key(key);
    return k && (p->set_mask & (1u << (k - keys)));
}

void fs_params_keys(char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = 0;
    for (size_t i = 0; i < NKEYS && used < n; i++)
        used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", keys[i].name);
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *t = s + strlen(s);
    while (t > s && isspace((unsigned char)t[-1]))
        *--t = 0;
    return s;
}

fs_status fs_params_parse_text(fs_params *p, const char *text, const char *origin,
                               unsigned keep_mask, fs_error *e)
{
    char line[FS_PATH_MAX + 128];
    int lineno = 0;
    const char *s = text;
    while (*s) {
        const char *nl = strchr(s, '\n');
        size_t len = nl ? (size_t)(nl - s) : strlen(s);
        lineno++;
        if (len >= sizeof line)
            return fs_fail(e, FS_EINVAL, "%s:%d: line too long", origin, lineno);
        memcpy(line, s, len);
        line[len] = 0;
        s += len + (nl ? 1 : 0);
        char *l = trim(line);
        if (!*l || *l == '#')
            continue;
        char *eq = strchr(l, '=');
        if (!eq)
            return fs_fail(e, FS_EINVAL, "%s:%d: expected 'key = value', got '%s'", origin,
                           lineno, l);
        *eq = 0;
        char *key = trim(l), *val = trim(eq + 1);
        const struct key *k = find_key(key);
        if (!k) {
            fs_error tmp;
            fs_params_keys(tmp.msg, sizeof tmp.msg);
            return fs_fail(e, FS_EINVAL, "%s:%d: unknown parameter '%s' (known: %s)", origin,
                           lineno, key, tmp.msg);
        }
        if (keep_mask & (1u << (k - keys)))
            continue; /* given on the command line: the flag wins */
        fs_error sub;
        if (set_key(p, k, val, &sub) != FS_OK)
            return fs_fail(e, FS_EINVAL, "%s:%d: %s", origin, lineno, sub.msg);
        p->set_mask |= 1u << (k - keys);
    }
    return FS_OK;
}

fs_status fs_params_load(fs_params *p, const char *path, fs_error *e)
{
    char *text;
    size_t n;
    fs_status st = fs_read_file(path, &text, &n, 1 << 20, e);
    if (st)
        return fs_fail(e, FS_EINVAL, "config: %s", e->msg);
    if (memchr(text, 0, n)) {
        free(text);
        return fs_fail(e, FS_EINVAL, "config: %s is not a text file", path);
    }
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
        char names[256];
        fs_model_names(names, sizeof names);
        return fs_fail(e, FS_EINVAL, "model must be one of: %s; got '%s'", names, p->model);
    }
    if (p->L % p->ell != 0)
        return fs_fail(e, FS_EINVAL, "L must be a multiple of ell: got L = %" PRId64
                       ", ell = %" PRId64, p->L, p->ell);
    if (m->info.dim == 3 && p->ell > 256)
        return fs_fail(e, FS_EINVAL, "ell must be in [1, 256] for a 3D model, got %" PRId64,
                       p->ell);
    if (m->info.dim == 3 && p->L > 16384)
        return fs_fail(e, FS_EINVAL, "L must be in [1, 16384] for a 3D model, got %" PRId64,
                       p->L);
    if (p->steady_from > p->cycles)
        return fs_fail(e, FS_EINVAL, "steady-from must be -1 or in [0, cycles = %" PRId64
                       "], got %" PRId64, p->cycles, p->steady_from);
    if (p->dust_free && !m->dustfree)
        return fs_fail(e, FS_EINVAL, "dust-free is not available for model %s", p->model);
    if (p->dust_warmup > p->cycles)
        return fs_fail(e, FS_EINVAL, "dust-warmup must be -1 or in [0, cycles = %" PRId64
                       "], got %" PRId64, p->cycles, p->dust_warmup);
    if (m->validate)
        return m->validate(p, e);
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
        const struct key *k = &keys[i];
        if (!k->result && !all)
            continue;
        const char *base = (const char *)p + k->offset;
        char val[FS_PATH_MAX + 32];
        switch (k->kind) {
        case K_INT:
        case K_BOOL: {
            int64_t v;
            memcpy(&v, base, sizeof v);
            snprintf(val, sizeof val, "%" PRId64, v);
            break;
        }
        case K_U64: {
            uint64_t v;
            memcpy(&v, base, sizeof v);
            snprintf(val, sizeof val, "%" PRIu64, v);
            break;
        }
        case K_DBL: {
            double v;
            memcpy(&v, base, sizeof v);
            snprintf(val, sizeof val, "%.17g", v);
            break;
        }
        default:
            snprintf(val, sizeof val, "%s", base);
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
    for (size_t i = 0; i < NKEYS; i++) {
        const struct key *k = &keys[i];
        char range[96];
        switch (k->kind) {
        case K_INT:
            snprintf(range, sizeof range, "[%" PRId64 ", %" PRId64 "]", k->lo, k->hi);
            break;
        case K_BOOL:
            snprintf(range, sizeof range, "0 or 1");
            break;
        case K_U64:
            snprintf(range, sizeof range, "[0, 2^64-1]");
            break;
        case K_DBL:
            snprintf(range, sizeof range, "[%g, %g]", k->dlo, k->dhi);
            break;
        default:
            if (k->offset == OFF(model))
                fs_model_names(range, sizeof range);
            else
                snprintf(range, sizeof range, "text");
        }
        fprintf(f, "  --%-17s %s\n  %-19s default %s, allowed %s\n", k->name, k->help, "",
                k->def, range);
    }
}
