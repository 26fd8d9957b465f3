/* analysis.c: run directories: reading and checking params, cycles.csv and
 * fragments.csv (the run-directory contract), finding runs below a path, and
 * the file helpers the other modules of `fragsed analyze` write with. */
#include "an_internal.h"
#include "internal.h"
#include "parse.h"

#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

/* ------------------------------------------------------------ utilities */

/* Bounded copy (truncating), without snprintf's truncation warnings. */
void fs_an_scopy(char *d, size_t n, const char *s)
{
    size_t l = strlen(s);
    if (l >= n)
        l = n - 1;
    memcpy(d, s, l);
    d[l] = '\0';
}

/* s without leading and trailing blanks (in place). */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

fs_status fs_an_mkdirs(const char *path, fs_error *e)
{
    char buf[FS_PATH_MAX];
    if (strlen(path) >= sizeof buf)
        return fs_fail(e, FS_EINVAL, "path too long: %s", path);
    strcpy(buf, path);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(buf, 0755) != 0 && errno != EEXIST)
            return fs_fail(e, FS_EIO, "cannot create directory %s: %s", buf, strerror(errno));
        *p = '/';
    }
    if (mkdir(buf, 0755) != 0 && errno != EEXIST)
        return fs_fail(e, FS_EIO, "cannot create directory %s: %s", buf, strerror(errno));
    struct stat st;
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
        return fs_fail(e, FS_EINVAL, "%s exists and is not a directory", buf);
    return FS_OK;
}

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static fs_status join(char *out, size_t n, const char *a, const char *b, fs_error *e)
{
    if ((size_t)snprintf(out, n, "%s/%s", a, b) >= n)
        return fs_fail(e, FS_EINVAL, "path too long: %s/%s", a, b);
    return FS_OK;
}

FILE *fs_an_open_out(const char *dir, const char *name, fs_error *e, fs_status *st)
{
    char p[FS_PATH_MAX];
    *st = join(p, sizeof p, dir, name, e);
    if (*st != FS_OK)
        return NULL;
    FILE *f = fopen(p, "w");
    if (!f)
        *st = fs_fail(e, FS_EIO, "cannot write %s: %s", p, strerror(errno));
    return f;
}

fs_status fs_an_close_out(FILE *f, const char *dir, const char *name, fs_error *e)
{
    int bad = ferror(f);
    if (fclose(f) != 0 || bad)
        return fs_fail(e, FS_EIO, "error writing %s/%s", dir, name);
    return FS_OK;
}

/* ----------------------------------------------------------- run dirs */

void fs_an_run_free(fs_an_run *r)
{
    if (!r)
        return;
    free(r->t);
    free(r->h);
    free(r->fragments);
    free(r->m);
    free(r->count);
    r->t = r->h = r->fragments = r->count = NULL;
    r->m = NULL;
}

/* The keys without which a directory is not a run; the others have the
 * defaults of the params table. */
static const char *const required_keys[] = {"model", "L", "ell", "N", "cycles"};

/* Take what the analysis needs from the parameters the params reader read.
 * fs_params_validate is not applied as a whole: its model rules have been
 * tightened over time, and a run an older fragsed wrote stays readable; only
 * what the analysis itself relies on is checked here. */
static fs_status take_params(const fs_params *p, const char *path, fs_an_run *r, fs_error *e)
{
    for (size_t i = 0; i < sizeof required_keys / sizeof required_keys[0]; i++)
        if (!fs_params_was_set(p, required_keys[i]))
            return fs_fail(e, FS_EINVAL, "%s: missing key '%s'", path, required_keys[i]);
    /* fs_an_run keeps the seed signed (the report prints it so) */
    if (p->seed > (uint64_t)INT64_MAX)
        return fs_fail(e, FS_EINVAL, "%s: seed %llu is above the analysis' limit 2^63 - 1", path,
                       (unsigned long long)p->seed);
    if (p->steady_from > p->cycles)
        return fs_fail(e, FS_EINVAL,
                       "%s: steady-from must be -1 or in [0, cycles = %lld], got %lld", path,
                       (long long)p->cycles, (long long)p->steady_from);
    /* Dimension and particle volume are the model table's (never a NaN). */
    fs_model_info mi;
    fs_error sub;
    if (fs_model_info_get(p->model, &mi, &sub))
        return fs_fail(e, FS_EINVAL, "%s: %s", path, sub.msg);
    fs_an_scopy(r->model, sizeof r->model, p->model);
    fs_an_scopy(r->init, sizeof r->init, p->init);
    strcpy(r->variant, p->dust_free ? "dust-free" : "standard");
    r->L = p->L;
    r->ell = p->ell;
    r->N = p->N;
    r->cycles = p->cycles;
    r->seed = (int64_t)p->seed;
    r->steady_from = fs_params_steady_from(p);
    r->D = mi.dim;
    r->h0 = (double)r->N * mi.particle_volume / pow((double)r->L, r->D - 1);
    return FS_OK;
}

/* dir/params through the one params reader: its key table gives the ranges
 * (so `cycles = 10^12` is refused before anything is sized by it), unknown
 * keys are errors, `#` lines (version, host, model description) comments. */
static fs_status load_params(const char *dir, fs_an_run *r, fs_error *e)
{
    char path[FS_PATH_MAX];
    fs_status st = join(path, sizeof path, dir, "params", e);
    if (st)
        return st;
    char *text;
    size_t n;
    fs_error sub;
    /* a params file is a few hundred bytes; 1 MiB bounds what is read */
    if (fs_read_file(path, &text, &n, (size_t)1 << 20, &sub))
        return fs_fail(e, FS_EINVAL, "%s: no readable params file (not a run directory): %s", dir,
                       sub.msg);
    fs_params p;
    fs_params_default(&p);
    if (memchr(text, 0, n))
        st = fs_fail(e, FS_EINVAL, "%s: not a text file", path);
    else
        st = fs_params_parse_text(&p, text, path, 0, e);
    free(text);
    return st ? st : take_params(&p, path, r, e);
}

/* ---------------------------------------------------------- CSV files */

#define MAXCOL 64

/* A CSV file of a run directory read row by row: lines of any length
 * (getline), a header on line 1, every row with the header's field count. */
typedef struct csv {
    FILE *f;
    char path[FS_PATH_MAX];
    char *line;
    size_t cap;
    long lineno;
    int ncol;
    char *field[MAXCOL];
} csv;

static void csv_close(csv *c)
{
    if (c->f)
        fclose(c->f);
    free(c->line);
    c->f = NULL;
    c->line = NULL;
}

/* Split the current line in place at commas; returns the number of fields,
 * or MAXCOL + 1 when there are more than MAXCOL. */
static int csv_split(csv *c)
{
    char *s = c->line;
    int n = 0;
    for (;;) {
        if (n == MAXCOL)
            return MAXCOL + 1;
        char *comma = strchr(s, ',');
        if (comma)
            *comma = '\0';
        c->field[n++] = trim(s);
        if (!comma)
            return n;
        s = comma + 1;
    }
}

/* Read the next line that is not blank; 0 at the end of the file. */
static int csv_getline(csv *c)
{
    while (getline(&c->line, &c->cap, c->f) > 0) {
        c->lineno++;
        if (*trim(c->line))
            return 1;
    }
    return 0;
}

/* Open dir/name (a regular file only) and read its header line.  missing:
 * what the absence of the file means, for the message. */
static fs_status csv_open(csv *c, const char *dir, const char *name, const char *missing,
                          fs_error *e)
{
    memset(c, 0, sizeof *c);
    fs_status st = join(c->path, sizeof c->path, dir, name, e);
    if (st)
        return st;
    fs_error sub;
    c->f = fs_open_regular(c->path, &sub);
    if (!c->f)
        return fs_fail(e, FS_EINVAL, "%s: no readable %s (%s): %s", dir, name, missing, sub.msg);
    if (!csv_getline(c))
        return fs_fail(e, FS_EINVAL, "%s: empty file", c->path);
    if (c->lineno != 1)
        return fs_fail(e, FS_EINVAL, "%s: no header line", c->path);
    c->ncol = csv_split(c);
    if (c->ncol > MAXCOL)
        return fs_fail(e, FS_EINVAL, "%s: more than %d columns", c->path, MAXCOL);
    return FS_OK;
}

/* The header's column called name, or -1. */
static int csv_column(const csv *c, const char *name)
{
    for (int i = 0; i < c->ncol; i++)
        if (!strcmp(c->field[i], name))
            return i;
    return -1;
}

/* The next row: 1 (fields in c->field), 0 at the end, -1 on a bad row (e says). */
static int csv_row(csv *c, fs_error *e)
{
    if (!csv_getline(c))
        return 0;
    int n = csv_split(c);
    if (n != c->ncol) {
        fs_fail(e, FS_EINVAL, "%s:%ld: %d fields, the header has %d", c->path, c->lineno, n,
                c->ncol);
        return -1;
    }
    return 1;
}

/* Integers a double holds exactly: counts above this would be rounded. */
#define EXACT_MAX ((INT64_C(1) << 53) - 1)

/* Field col of the current row as an integer in [lo, hi]. */
static fs_status csv_int(const csv *c, int col, const char *what, int64_t lo, int64_t hi,
                         int64_t *v, fs_error *e)
{
    fs_error sub;
    if (fs_parse_i64(c->field[col], lo, hi, what, v, &sub))
        return fs_fail(e, FS_EINVAL, "%s:%ld: %s", c->path, c->lineno, sub.msg);
    return FS_OK;
}

/* Field col of the current row as a finite number in (0, hi]. */
static fs_status csv_positive(const csv *c, int col, const char *what, double hi, double *v,
                              fs_error *e)
{
    fs_error sub;
    if (!fs_parse_f64(c->field[col], 0, hi, what, v, &sub) && *v > 0)
        return FS_OK;
    char range[64] = "> 0";
    if (hi < DBL_MAX)
        snprintf(range, sizeof range, "in (0, %g]", hi);
    return fs_fail(e, FS_EINVAL, "%s:%ld: %s must be a finite number %s, got '%s'", c->path,
                   c->lineno, what, range, c->field[col]);
}

/* realloc p to n elements of size bytes; on failure p stays and *fail is set. */
static void *grown(void *p, size_t n, size_t size, int *fail)
{
    void *q = realloc(p, n * size);
    if (!q) {
        *fail = 1;
        return p;
    }
    return q;
}

/* ------------------------------------------------------ cycles.csv */

/* Room for row r->nrows of cycles.csv.  The arrays grow as rows arrive, so
 * their size is bounded by the file's own length, never by what params
 * declares. */
static fs_status cycles_room(fs_an_run *r, size_t *cap, const char *path, fs_error *e)
{
    if ((size_t)r->nrows < *cap)
        return FS_OK;
    size_t n = *cap ? 2 * *cap : 256;
    int fail = 0;
    r->t = grown(r->t, n, sizeof *r->t, &fail);
    r->h = grown(r->h, n, sizeof *r->h, &fail);
    r->fragments = grown(r->fragments, n, sizeof *r->fragments, &fail);
    if (fail)
        return fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
    *cap = n;
    return FS_OK;
}

/* The columns of cycles.csv the analysis reads (-1: absent). */
typedef struct cycles_cols {
    int t, h, phi, fragments;
} cycles_cols;

/* One row of cycles.csv: t the next of 0, 1, ..., h finite and > 0, phi
 * finite in (0, 1], fragments an integer >= 0. */
static fs_status cycles_take(const csv *c, const cycles_cols *k, fs_an_run *r, fs_error *e)
{
    int64_t t, fr = 0;
    double h, phi;
    fs_status st = csv_int(c, k->t, "t", 0, INT64_MAX, &t, e);
    if (!st && t != r->nrows)
        st = fs_fail(e, FS_EINVAL, "%s:%ld: t = %lld, expected %lld (rows must be t = 0, 1, ...)",
                     c->path, c->lineno, (long long)t, (long long)r->nrows);
    if (!st && t > r->cycles)
        st = fs_fail(e, FS_EINVAL, "%s:%ld: more rows than cycles = %lld", c->path, c->lineno,
                     (long long)r->cycles);
    if (!st)
        st = csv_positive(c, k->h, "h", DBL_MAX, &h, e);
    if (!st && k->phi >= 0)
        st = csv_positive(c, k->phi, "phi", 1, &phi, e);
    if (!st && k->fragments >= 0)
        st = csv_int(c, k->fragments, "fragments", 0, EXACT_MAX, &fr, e);
    if (st)
        return st;
    r->t[r->nrows] = (double)t;
    r->h[r->nrows] = h;
    r->fragments[r->nrows] = k->fragments >= 0 ? (double)fr : NAN;
    r->nrows++;
    return FS_OK;
}

static fs_status load_cycles(const char *dir, fs_an_run *r, fs_error *e)
{
    csv c;
    fs_status st = csv_open(&c, dir, "cycles.csv", "incomplete run directory", e);
    cycles_cols k = {-1, -1, -1, -1};
    if (!st) {
        k = (cycles_cols){csv_column(&c, "t"), csv_column(&c, "h"), csv_column(&c, "phi"),
                          csv_column(&c, "fragments")};
        if (k.t < 0 || k.h < 0)
            st = fs_fail(e, FS_EINVAL, "%s: header line lacks the column '%s'", c.path,
                         k.t < 0 ? "t" : "h");
    }
    size_t cap = 0;
    r->nrows = 0;
    int got;
    while (!st && (got = csv_row(&c, e)) != 0) {
        st = got < 0 ? FS_EINVAL : cycles_room(r, &cap, c.path, e);
        if (!st)
            st = cycles_take(&c, &k, r, e);
    }
    csv_close(&c);
    if (!st && r->nrows != r->cycles + 1)
        st = fs_fail(e, FS_EINVAL,
                     "%s: incomplete run (cycles.csv has rows up to t = %lld of %lld)", dir,
                     (long long)r->nrows - 1, (long long)r->cycles);
    return st;
}

/* --------------------------------------------------- fragments.csv */

/* One row of fragments.csv: m >= 1 above the previous, count an integer >= 0. */
static fs_status fragments_take(const csv *c, int cm, int cc, fs_an_run *r, size_t *cap,
                                fs_error *e)
{
    int64_t m, n;
    fs_status st = csv_int(c, cm, "m", 1, EXACT_MAX, &m, e);
    if (!st)
        st = csv_int(c, cc, "count", 0, EXACT_MAX, &n, e);
    if (!st && r->nm > 0 && m <= r->m[r->nm - 1])
        st = fs_fail(e, FS_EINVAL, "%s:%ld: masses must increase", c->path, c->lineno);
    if (st)
        return st;
    if ((size_t)r->nm == *cap) {
        size_t k = *cap ? 2 * *cap : 256;
        int fail = 0;
        r->m = grown(r->m, k, sizeof *r->m, &fail);
        r->count = grown(r->count, k, sizeof *r->count, &fail);
        if (fail)
            return fs_fail(e, FS_ENOMEM, "out of memory reading %s", c->path);
        *cap = k;
    }
    r->m[r->nm] = m;
    r->count[r->nm] = (double)n;
    r->nm++;
    return FS_OK;
}

static fs_status load_fragments(const char *dir, fs_an_run *r, fs_error *e)
{
    csv c;
    fs_status st = csv_open(&c, dir, "fragments.csv", "the run has not finished", e);
    int cm = st ? -1 : csv_column(&c, "m"), cc = st ? -1 : csv_column(&c, "count");
    if (!st && (cm < 0 || cc < 0))
        st = fs_fail(e, FS_EINVAL, "%s: header must name the columns m and count", c.path);
    size_t cap = 0;
    r->nm = 0;
    double total = 0;
    int got;
    while (!st && (got = csv_row(&c, e)) != 0) {
        st = got < 0 ? FS_EINVAL : fragments_take(&c, cm, cc, r, &cap, e);
        if (!st)
            total += r->count[r->nm - 1];
    }
    csv_close(&c);
    if (!st && !(total > 0))
        st = fs_fail(e, FS_EINVAL, "%s: the histogram holds no fragments", c.path);
    return st;
}

/* The initial packing, if the run kept one: a file of a conventional name in
 * the run directory, else the --init PATH file itself. */
static void find_first(const char *dir, fs_an_run *r)
{
    static const char *names[] = {"packing-0.xyz", "packing_0.xyz", "packing0.xyz", "initial.xyz",
                                  "packing-initial.xyz"};
    char p[FS_PATH_MAX];
    r->first_xyz[0] = '\0';
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        if ((size_t)snprintf(p, sizeof p, "%s/%s", dir, names[i]) < sizeof p && is_file(p)) {
            strcpy(r->first_xyz, p);
            return;
        }
    }
    if (strcmp(r->init, "dense") && strcmp(r->init, "needle")) {
        if (r->init[0] == '/' && is_file(r->init))
            fs_an_scopy(r->first_xyz, sizeof r->first_xyz, r->init);
        else if ((size_t)snprintf(p, sizeof p, "%s/%s", dir, r->init) < sizeof p && is_file(p))
            strcpy(r->first_xyz, p);
    }
}

fs_status fs_an_run_load(const char *dir, fs_an_run *r, fs_error *e)
{
    memset(r, 0, sizeof *r);
    if (strlen(dir) >= sizeof r->dir)
        return fs_fail(e, FS_EINVAL, "path too long: %s", dir);
    strcpy(r->dir, dir);
    if (!is_dir(dir))
        return fs_fail(e, FS_EINVAL, "%s: not a directory", dir);
    fs_status st = load_params(dir, r, e);
    if (!st)
        st = load_cycles(dir, r, e);
    if (!st)
        st = load_fragments(dir, r, e);
    if (st) {
        fs_an_run_free(r);
        return st;
    }
    char p[FS_PATH_MAX];
    if ((size_t)snprintf(p, sizeof p, "%s/packing.xyz", dir) < sizeof p && is_file(p))
        strcpy(r->last_xyz, p);
    find_first(dir, r);
    return FS_OK;
}

void fs_an_paths_free(fs_an_paths *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->path[i]);
    free(l->path);
    memset(l, 0, sizeof *l);
}

static fs_status paths_add(fs_an_paths *l, const char *p, fs_error *e)
{
    if (l->n == l->cap) {
        size_t c = l->cap ? 2 * l->cap : 16;
        char **a = realloc(l->path, c * sizeof *a);
        if (!a)
            return fs_fail(e, FS_ENOMEM, "out of memory");
        l->path = a;
        l->cap = c;
    }
    l->path[l->n] = strdup(p);
    if (!l->path[l->n])
        return fs_fail(e, FS_ENOMEM, "out of memory");
    l->n++;
    return FS_OK;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static fs_status find_rec(const char *root, fs_an_paths *out, int depth, fs_error *e)
{
    char p[FS_PATH_MAX];
    fs_status st = join(p, sizeof p, root, "params", e);
    if (st)
        return st;
    if (is_file(p))
        return paths_add(out, root, e);
    if (depth > 32)
        return FS_OK;
    DIR *d = opendir(root);
    if (!d)
        return FS_OK;
    fs_an_paths sub = {0};
    struct dirent *de;
    while ((de = readdir(d)) && st == FS_OK) {
        if (de->d_name[0] == '.')
            continue;
        st = join(p, sizeof p, root, de->d_name, e);
        if (!st && is_dir(p))
            st = paths_add(&sub, p, e);
    }
    closedir(d);
    if (sub.n)
        qsort(sub.path, sub.n, sizeof *sub.path, cmp_str);
    for (size_t i = 0; i < sub.n && st == FS_OK; i++)
        st = find_rec(sub.path[i], out, depth + 1, e);
    fs_an_paths_free(&sub);
    return st;
}

fs_status fs_an_find_runs(const char *root, fs_an_paths *out, fs_error *e)
{
    if (!is_dir(root))
        return fs_fail(e, FS_EINVAL, "%s: not a directory", root);
    size_t before = out->n;
    fs_status st = find_rec(root, out, 0, e);
    if (st == FS_OK && out->n == before)
        return fs_fail(e, FS_EINVAL, "%s: no run directory (a directory with a params file) found",
                       root);
    return st;
}
