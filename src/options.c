/* options.c: the option tables of options.h: reading one value by its kind
 * (numbers through parse.c), the command-line loop (`--key value`,
 * `--key=value`, flags, positional arguments) and the two-line help.
 */
#include "options.h"
#include "parse.h"

#include <ctype.h>
#include <float.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

/* Help layout: "  --NAME METAVAR" padded to this column, then the help. */
#define HELP_INDENT 22

const fs_opt *fs_opt_find(const fs_opt *opt, size_t n, const char *name)
{
    for (size_t i = 0; i < n; i++) {
        const char *a = opt[i].name, *b = name;
        while (*a && (*a == *b || (*a == '-' && *b == '_'))) {
            a++;
            b++;
        }
        if (!*a && !*b)
            return &opt[i];
    }
    return NULL;
}

/* Edit distance (insertions, deletions, substitutions and swaps of two
 * neighbours, each 1; '_' and '-' the same, and case ignored) between a and b,
 * stopping at 9. */
static int distance(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b);
    if (na > 40 || nb > 40)
        return 9;
    int d[41][41];
    for (size_t i = 0; i <= na; i++)
        for (size_t j = 0; j <= nb; j++) {
            if (!i || !j) {
                d[i][j] = (int)(i + j);
                continue;
            }
            char x = a[i - 1] == '_' ? '-' : (char)tolower((unsigned char)a[i - 1]);
            char y = b[j - 1] == '_' ? '-' : (char)tolower((unsigned char)b[j - 1]);
            int v = d[i - 1][j - 1] + (x != y);
            v = d[i - 1][j] + 1 < v ? d[i - 1][j] + 1 : v;
            v = d[i][j - 1] + 1 < v ? d[i][j - 1] + 1 : v;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < v)
                v = d[i - 2][j - 2] + 1;
            d[i][j] = v;
        }
    return d[na][nb] < 9 ? d[na][nb] : 9;
}

const char *fs_opt_suggest(const char *word, const char *const *cand, size_t n)
{
    /* close enough to be a typing slip: 1 edit in a short word, 2 from 5 letters, 3 from 9 */
    size_t len = strlen(word);
    int best = len >= 9 ? 3 : len >= 5 ? 2 : 1;
    const char *pick = NULL;
    for (size_t i = 0; i < n; i++) {
        int d = distance(word, cand[i]);
        if (d >= (int)len)
            continue; /* "x" is not a slip for "L" */
        /* a prefix of a long name (--check for --checkpoint-every) is also a slip */
        if (d < best + 1 && (d < best || !pick)) {
            best = d;
            pick = cand[i];
        }
        if (!pick && len >= 3 && !strncmp(cand[i], word, len))
            pick = cand[i];
    }
    return pick;
}

/* The suggestion for an unknown option KEY among the tables' names, as
 * " (did you mean --NAME?)", or "". */
static void suggest_option(const fs_opt_table *t, size_t nt, const char *key, char *buf, size_t n)
{
    const char *names[256];
    size_t k = 0;
    for (size_t a = 0; a < nt; a++)
        for (size_t i = 0; i < t[a].n && k < 256; i++)
            names[k++] = t[a].opt[i].name;
    const char *s = fs_opt_suggest(key, names, k);
    buf[0] = 0;
    if (s)
        snprintf(buf, n, " (did you mean --%s?)", s);
}

static fs_status set_text(const fs_opt *o, char *field, const char *value, const char *what,
                          fs_error *e)
{
    size_t n = strlen(value);
    if (n == 0 || n >= o->size)
        return fs_fail(e, FS_EINVAL, "%s must be a non-empty text of at most %zu characters", what,
                       o->size - 1);
    if (strchr(value, '\n'))
        return fs_fail(e, FS_EINVAL, "%s must not contain a line break", what);
    memcpy(field, value, n + 1);
    return FS_OK;
}

static fs_status set_enum(const fs_opt *o, char *field, const char *value, const char *what,
                          fs_error *e)
{
    for (int k = 0; o->words[k]; k++)
        if (!strcmp(o->words[k], value)) {
            memcpy(field, &k, sizeof k);
            return FS_OK;
        }
    char list[256] = "";
    size_t used = 0;
    for (int k = 0; o->words[k] && used < sizeof list; k++)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "",
                                 o->words[k]);
    size_t nw = 0;
    while (o->words[nw])
        nw++;
    const char *sg = fs_opt_suggest(value, o->words, nw);
    return fs_fail(e, FS_EINVAL, "%s must be one of: %s; got '%s'%s%s%s", what, list, value,
                   sg ? " (did you mean '" : "", sg ? sg : "", sg ? "'?)" : "");
}

static fs_status set_f64(const fs_opt *o, char *field, const char *value, const char *what,
                         fs_error *e)
{
    double v;
    if (o->flo == -DBL_MAX && o->fhi == DBL_MAX) {
        /* any number: a range of +-1.8e308 would only confuse the message,
         * but a number too close to 0 (1e-308) needs the limit named */
        if (fs_parse_f64(value, o->flo, o->fhi, what, &v, NULL))
            return fs_fail(e, FS_EINVAL,
                           "%s must be a number, 0 or of magnitude in [%.6g, %.6g], got '%s'", what,
                           DBL_MIN, DBL_MAX, value);
    } else if (!o->open_lo) {
        if (fs_parse_f64(value, o->flo, o->fhi, what, &v, e))
            return FS_EINVAL;
    } else if (fs_parse_f64(value, o->flo, o->fhi, what, &v, NULL) || v == o->flo) {
        /* parse.c states closed ranges: say the open one */
        return fs_fail(e, FS_EINVAL, "%s must be a number in (%g, %g], got '%s'", what, o->flo,
                       o->fhi, value);
    }
    memcpy(field, &v, sizeof v);
    return FS_OK;
}

fs_status fs_opt_set(const fs_opt *o, void *base, const char *value, const char *what, fs_error *e)
{
    char *field = (char *)base + o->offset;
    int64_t i64;
    uint64_t u64;
    switch (o->kind) {
    case FS_OPT_INT:
        if (fs_parse_i64(value, o->lo, o->hi, what, &i64, e))
            return FS_EINVAL;
        memcpy(field, &(int){(int)i64}, sizeof(int));
        return FS_OK;
    case FS_OPT_I64:
    case FS_OPT_BOOL:
        if (fs_parse_i64(value, o->kind == FS_OPT_BOOL ? 0 : o->lo,
                         o->kind == FS_OPT_BOOL ? 1 : o->hi, what, &i64, e))
            return FS_EINVAL;
        memcpy(field, &i64, sizeof i64);
        return FS_OK;
    case FS_OPT_U64:
        if (fs_parse_u64(value, 0, UINT64_MAX, what, &u64, e))
            return FS_EINVAL;
        memcpy(field, &u64, sizeof u64);
        return FS_OK;
    case FS_OPT_F64: return set_f64(o, field, value, what, e);
    case FS_OPT_STR:
        if (!value || !*value)
            return fs_fail(e, FS_EINVAL, "%s must not be empty", what);
        memcpy(field, &value, sizeof value);
        return FS_OK;
    case FS_OPT_TEXT: return set_text(o, field, value, what, e);
    case FS_OPT_ENUM: return set_enum(o, field, value, what, e);
    case FS_OPT_FLAG:
    case FS_OPT_FLAG_OFF: memcpy(field, &(int){o->kind == FS_OPT_FLAG}, sizeof(int)); return FS_OK;
    case FS_OPT_FUNC: return o->set(base, value, what, e);
    }
    return fs_fail(e, FS_EINVAL, "%s: option of unknown kind %d", what, (int)o->kind);
}

fs_status fs_opt_defaults(const fs_opt *opt, size_t n, void *base, fs_error *e)
{
    for (size_t i = 0; i < n; i++)
        if (opt[i].def && opt[i].kind != FS_OPT_FLAG && opt[i].kind != FS_OPT_FLAG_OFF &&
            fs_opt_set(&opt[i], base, opt[i].def, opt[i].name, e))
            return FS_EINVAL;
    return FS_OK;
}

void fs_opt_names(const fs_opt *opt, size_t n, const char *prefix, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = 0;
    for (size_t i = 0; i < n && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, "%s%s%s", i ? ", " : "", prefix,
                                 opt[i].name);
}

/* ------------------------------------------------------------ parsing */

static fs_status unknown_option(const fs_opt_args *a, const char *key, fs_error *e)
{
    char sg[128];
    suggest_option(a->tables, a->ntables, key, sg, sizeof sg);
    if (a->unknown) {
        fs_status st = a->unknown(key, e);
        /* the suggestion right after the quoted key */
        char q[80];
        snprintf(q, sizeof q, "'%s'", key);
        char *at = e && sg[0] ? strstr(e->msg, q) : NULL;
        if (at) {
            char rest[sizeof e->msg];
            at += strlen(q);
            snprintf(rest, sizeof rest, "%s", at);
            snprintf(at, sizeof e->msg - (size_t)(at - e->msg), "%s%s", sg, rest);
        }
        return st;
    }
    char list[768] = "";
    size_t used = 0;
    for (size_t k = 0; k < a->ntables && used < sizeof list; k++) {
        if (used && used < sizeof list)
            used += (size_t)snprintf(list + used, sizeof list - used, ", ");
        if (used < sizeof list)
            fs_opt_names(a->tables[k].opt, a->tables[k].n, "--", list + used, sizeof list - used);
        used += strlen(list + used);
    }
    if (sg[0])
        return fs_fail(e, FS_EINVAL, "unknown option '--%s'%s (options: %s)", key, sg, list);
    return fs_fail(e, FS_EINVAL, "unknown option '--%s' (options: %s)", key, list);
}

/* s reads as a number (as a value meant for a 0/1 switch, not a positional
 * argument): all of it is taken by strtod. */
static int looks_numeric(const char *s)
{
    char *end;
    if (!*s)
        return 0;
    (void)strtod(s, &end);
    return *end == 0;
}

/* The option argv[*i] (it starts with "--"), taking its value from the next
 * argument when it has none after '='. */
static fs_status one_option(fs_opt_args *a, int argc, char **argv, int *i, fs_error *e)
{
    const char *arg = argv[*i] + 2, *eq = strchr(arg, '=');
    size_t kl = eq ? (size_t)(eq - arg) : strlen(arg);
    char key[64];
    if (kl >= sizeof key)
        return fs_fail(e, FS_EINVAL, "unknown option '%s'", argv[*i]);
    memcpy(key, arg, kl);
    key[kl] = 0;
    fs_opt_table *t = NULL;
    const fs_opt *o = NULL;
    for (size_t k = 0; k < a->ntables && !o; k++)
        if ((o = fs_opt_find(a->tables[k].opt, a->tables[k].n, key)))
            t = &a->tables[k];
    if (!o)
        return unknown_option(a, key, e);
    const char *val = eq ? eq + 1 : NULL;
    if (o->kind == FS_OPT_FLAG || o->kind == FS_OPT_FLAG_OFF) {
        if (val)
            return fs_fail(e, FS_EINVAL, "option --%s takes no value", o->name);
    } else if (!val) {
        /* a 0/1 switch alone means 1; "--check 0" still reads its value, and
         * so does "--check 2", to be refused as out of range */
        if (o->kind == FS_OPT_BOOL && (*i + 1 >= argc || !looks_numeric(argv[*i + 1])))
            val = "1";
        else if (*i + 1 < argc)
            val = argv[++*i];
        else
            return fs_fail(e, FS_EINVAL, "option --%s needs a value", o->name);
    }
    char what[80];
    snprintf(what, sizeof what, "--%s", o->name);
    if (fs_opt_set(o, t->base, val, what, e))
        return FS_EINVAL;
    size_t idx = (size_t)(o - t->opt);
    if (idx < 64)
        t->seen |= UINT64_C(1) << idx;
    return FS_OK;
}

fs_status fs_opt_parse(fs_opt_args *a, int argc, char **argv, fs_error *e)
{
    a->npos = 0;
    a->help = 0;
    for (size_t k = 0; k < a->ntables; k++)
        a->tables[k].seen = 0;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
            a->help = 1;
            return FS_OK;
        }
        if (strncmp(arg, "--", 2) != 0) {
            if (a->npos >= a->maxpos)
                return fs_fail(e, FS_EINVAL, "unexpected argument '%s'", arg);
            a->pos[a->npos++] = arg;
            continue;
        }
        if (one_option(a, argc, argv, &i, e))
            return FS_EINVAL;
    }
    return FS_OK;
}

/* --------------------------------------------------------------- help */

static void allowed_text(const fs_opt *o, char *buf, size_t n)
{
    buf[0] = 0;
    if (o->allowed_fn) {
        o->allowed_fn(buf, n);
        return;
    }
    if (o->allowed) {
        snprintf(buf, n, "%s", o->allowed);
        return;
    }
    switch (o->kind) {
    case FS_OPT_INT:
    case FS_OPT_I64: snprintf(buf, n, "[%" PRId64 ", %" PRId64 "]", o->lo, o->hi); break;
    case FS_OPT_U64: snprintf(buf, n, "[0, 2^64-1]"); break;
    case FS_OPT_F64:
        if (o->flo == -DBL_MAX && o->fhi == DBL_MAX)
            snprintf(buf, n, "any number");
        else
            snprintf(buf, n, "%s%g, %g]", o->open_lo ? "(" : "[", o->flo, o->fhi);
        break;
    case FS_OPT_BOOL: snprintf(buf, n, "0 or 1"); break;
    case FS_OPT_ENUM: {
        size_t used = 0;
        for (int k = 0; o->words[k] && used < n; k++)
            used += (size_t)snprintf(buf + used, n - used, "%s%s", k ? ", " : "", o->words[k]);
        break;
    }
    default: break;
    }
}

/* The default: def, else the field's value in base (flags and unset text: none). */
static void default_text(const fs_opt *o, const void *base, char *buf, size_t n)
{
    buf[0] = 0;
    if (o->def || !base) {
        snprintf(buf, n, "%s", o->def ? o->def : "");
        return;
    }
    const char *field = (const char *)base + o->offset;
    int iv;
    int64_t i64;
    uint64_t u64;
    double d;
    const char *s;
    switch (o->kind) {
    case FS_OPT_INT:
        memcpy(&iv, field, sizeof iv);
        snprintf(buf, n, "%d", iv);
        break;
    case FS_OPT_I64:
    case FS_OPT_BOOL:
        memcpy(&i64, field, sizeof i64);
        snprintf(buf, n, "%" PRId64, i64);
        break;
    case FS_OPT_U64:
        memcpy(&u64, field, sizeof u64);
        snprintf(buf, n, "%" PRIu64, u64);
        break;
    case FS_OPT_F64:
        memcpy(&d, field, sizeof d);
        snprintf(buf, n, "%g", d);
        break;
    case FS_OPT_STR:
        memcpy(&s, field, sizeof s);
        snprintf(buf, n, "%s", s ? s : "");
        break;
    case FS_OPT_TEXT: snprintf(buf, n, "%s", field); break;
    case FS_OPT_ENUM: {
        memcpy(&iv, field, sizeof iv);
        int nw = 0;
        while (o->words[nw])
            nw++;
        snprintf(buf, n, "%s", iv >= 0 && iv < nw ? o->words[iv] : "");
        break;
    }
    default: break;
    }
}

void fs_opt_describe(const fs_opt *o, const void *base, char *def, size_t nd, char *allowed,
                     size_t na)
{
    default_text(o, base, def, nd);
    allowed_text(o, allowed, na);
}

static void help_one(FILE *f, const fs_opt *o, const void *base)
{
    char head[128];
    snprintf(head, sizeof head, "%s%s%s", o->name, o->metavar ? " " : "",
             o->metavar ? o->metavar : "");
    fprintf(f, "  --%-*s ", HELP_INDENT - 5, head);
    for (const char *h = o->help;;) {
        const char *nl = strchr(h, '\n');
        int len = nl ? (int)(nl - h) : (int)strlen(h);
        fprintf(f, "%.*s\n", len, h);
        if (!nl)
            break;
        h = nl + 1;
        fprintf(f, "%*s", HELP_INDENT, "");
    }
    char def[FS_PATH_MAX + 32], allowed[512];
    default_text(o, base, def, sizeof def);
    allowed_text(o, allowed, sizeof allowed);
    if (def[0] || allowed[0])
        fprintf(f, "%*s%s%s%s%s%s\n", HELP_INDENT, "", def[0] ? "default " : "", def,
                def[0] && allowed[0] ? ", " : "", allowed[0] ? "allowed " : "", allowed);
}

void fs_opt_help(FILE *f, const fs_opt_table *t)
{
    for (size_t i = 0; i < t->n; i++)
        help_one(f, &t->opt[i], t->base);
}

void fs_opt_help_all(FILE *f, const fs_opt_table *t, size_t nt)
{
    for (size_t k = 0; k < nt; k++)
        fs_opt_help(f, &t[k]);
    fprintf(f, "  --%-*s %s\n", HELP_INDENT - 5, "help", "this text");
}
