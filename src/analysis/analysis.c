/* analysis.c: run directories: reading and checking params, cycles.csv and
 * fragments.csv (the run-directory contract), finding runs below a path, and
 * the file helpers the other modules of `fragsed analyze` write with. */
#include "an_internal.h"
#include "internal.h"

#include <dirent.h>
#include <errno.h>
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

static int parse_i64(const char *s, int64_t *v)
{
    char *end;
    errno = 0;
    long long x = strtoll(s, &end, 10);
    if (errno || end == s || *trim(end) != '\0')
        return 0;
    *v = x;
    return 1;
}

static int parse_f64(const char *s, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s)
        return 0;
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')
        end++;
    if (*end != '\0')
        return 0;
    *v = x;
    return 1;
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

/* Split a CSV line in place; returns the number of fields (at most max). */
static int split_csv(char *s, char **field, int max)
{
    int n = 0;
    while (n < max) {
        field[n++] = s;
        char *c = strchr(s, ',');
        if (!c)
            break;
        *c = '\0';
        s = c + 1;
    }
    for (int i = 0; i < n; i++)
        field[i] = trim(field[i]);
    return n;
}

#define MAXCOL 64

static fs_status load_cycles(const char *dir, fs_an_run *r, fs_error *e)
{
    char path[FS_PATH_MAX];
    fs_status st = join(path, sizeof path, dir, "cycles.csv", e);
    if (st)
        return st;
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL, "%s: no readable cycles.csv (incomplete run directory)", dir);
    char *line = NULL;
    size_t cap = 0;
    char *field[MAXCOL];
    int ct = -1, ch = -1, cf = -1;
    size_t rcap = (size_t)r->cycles + 1;
    r->t = malloc(rcap * sizeof(double));
    r->h = malloc(rcap * sizeof(double));
    r->fragments = malloc(rcap * sizeof(double));
    if (!r->t || !r->h || !r->fragments) {
        fclose(f);
        return fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
    }
    int lineno = 0, ncol = 0;
    r->nrows = 0;
    while (getline(&line, &cap, f) > 0) {
        lineno++;
        char *s = trim(line);
        if (*s == '\0')
            continue;
        if (ct < 0 && lineno == 1) {
            ncol = split_csv(s, field, MAXCOL);
            for (int i = 0; i < ncol; i++) {
                if (!strcmp(field[i], "t"))
                    ct = i;
                else if (!strcmp(field[i], "h"))
                    ch = i;
                else if (!strcmp(field[i], "fragments"))
                    cf = i;
            }
            if (ct < 0 || ch < 0) {
                st = fs_fail(e, FS_EINVAL, "%s: header line lacks the column '%s'", path,
                             ct < 0 ? "t" : "h");
                break;
            }
            continue;
        }
        if (ct < 0) {
            st = fs_fail(e, FS_EINVAL, "%s: no header line", path);
            break;
        }
        int n = split_csv(s, field, MAXCOL);
        if (n != ncol) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: %d fields, the header has %d", path, lineno, n, ncol);
            break;
        }
        double t, h, fr = NAN;
        if (!parse_f64(field[ct], &t) || !parse_f64(field[ch], &h) || !isfinite(h) ||
            (cf >= 0 && !parse_f64(field[cf], &fr))) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: not a number in column t, h or fragments", path, lineno);
            break;
        }
        if (t != (double)r->nrows) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: t = %g, expected %lld (rows must be t = 0, 1, ...)",
                         path, lineno, t, (long long)r->nrows);
            break;
        }
        if ((size_t)r->nrows >= rcap) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: more rows than cycles = %lld", path, lineno,
                         (long long)r->cycles);
            break;
        }
        r->t[r->nrows] = t;
        r->h[r->nrows] = h;
        r->fragments[r->nrows] = fr;
        r->nrows++;
    }
    free(line);
    fclose(f);
    if (st)
        return st;
    if (ct < 0)
        return fs_fail(e, FS_EINVAL, "%s: empty file", path);
    if (r->nrows != r->cycles + 1)
        return fs_fail(e, FS_EINVAL,
                       "%s: incomplete run (cycles.csv has rows up to t = %lld of %lld)", dir,
                       (long long)r->nrows - 1, (long long)r->cycles);
    return FS_OK;
}

static fs_status load_fragments(const char *dir, fs_an_run *r, fs_error *e)
{
    char path[FS_PATH_MAX];
    fs_status st = join(path, sizeof path, dir, "fragments.csv", e);
    if (st)
        return st;
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL, "%s: no readable fragments.csv (the run has not finished)", dir);
    char *line = NULL;
    size_t cap = 0, mcap = 256;
    char *field[MAXCOL];
    int cm = -1, cc = -1, ncol = 0, lineno = 0;
    r->m = malloc(mcap * sizeof *r->m);
    r->count = malloc(mcap * sizeof *r->count);
    r->nm = 0;
    double total = 0;
    if (!r->m || !r->count)
        st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
    while (st == FS_OK && getline(&line, &cap, f) > 0) {
        lineno++;
        char *s = trim(line);
        if (*s == '\0')
            continue;
        if (lineno == 1) {
            ncol = split_csv(s, field, MAXCOL);
            for (int i = 0; i < ncol; i++) {
                if (!strcmp(field[i], "m"))
                    cm = i;
                else if (!strcmp(field[i], "count"))
                    cc = i;
            }
            if (cm < 0 || cc < 0)
                st = fs_fail(e, FS_EINVAL, "%s: header must name the columns m and count", path);
            continue;
        }
        int n = split_csv(s, field, MAXCOL);
        int64_t m;
        double c;
        if (n != ncol || !parse_i64(field[cm], &m) || !parse_f64(field[cc], &c) || m < 1 ||
            !(c >= 0)) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: expected `m,count` with m >= 1, count >= 0",
                         path, lineno);
            break;
        }
        if (r->nm > 0 && m <= r->m[r->nm - 1]) {
            st = fs_fail(e, FS_EINVAL, "%s line %d: masses must increase", path, lineno);
            break;
        }
        if ((size_t)r->nm == mcap) {
            mcap *= 2;
            int64_t *a = realloc(r->m, mcap * sizeof *a);
            if (a)
                r->m = a;
            double *b = realloc(r->count, mcap * sizeof *b);
            if (b)
                r->count = b;
            if (!a || !b) {
                st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
                break;
            }
        }
        r->m[r->nm] = m;
        r->count[r->nm] = c;
        r->nm++;
        total += c;
    }
    free(line);
    fclose(f);
    if (st)
        return st;
    if (cm < 0)
        return fs_fail(e, FS_EINVAL, "%s: empty file", path);
    if (!(total > 0))
        return fs_fail(e, FS_EINVAL, "%s: the histogram holds no fragments", path);
    return FS_OK;
}

/* The initial packing, if the run kept one: a file of a conventional name in
 * the run directory, else the --init PATH file itself. */
static void find_first(const char *dir, fs_an_run *r)
{
    static const char *names[] = {"packing-0.xyz", "packing_0.xyz", "packing0.xyz",
                                  "initial.xyz", "packing-initial.xyz"};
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
