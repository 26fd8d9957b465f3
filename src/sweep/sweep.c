/* sweep.c: the library part of sweeps (sweep.h): sweep files, their
 * expansion into jobs, the sweep directory, job states on disk, starting a
 * job as a child process, progress.  Never prints, never exits (a forked
 * child that cannot exec writes one line to its log and _exits: it is not the
 * caller's process any more). */
#define _GNU_SOURCE /* flock, prctl, sched_getaffinity: Linux facilities */
#include "sweep.h"
#include "internal.h"
#include "options.h"
#include "parse.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <inttypes.h>
#include <limits.h>
#include <dirent.h>
#include <sched.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#define SWEEP_SUB "sweep"
#define VALUE_NAME_MAX 64 /* characters of one value in a job name */

/* ------------------------------------------------------------- parsing */

/* One `key = value` line of a sweep file: a fixed value or an axis. */
struct entry {
    char key[64]; /* canonical: '-' for '_', seeds -> seed */
    int line;
    size_t nval;
    char **val;   /* values as given to fs_params_set (init made absolute) */
    char **shown; /* values as written, for job names */
    int axis;
};

static char *dupstr(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

static void free_entries(struct entry *en, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        for (size_t k = 0; k < en[i].nval; k++) {
            free(en[i].val[k]);
            free(en[i].shown[k]);
        }
        free(en[i].val);
        free(en[i].shown);
    }
    free(en);
}

static fs_status add_value(struct entry *en, const char *val, const char *shown, fs_error *e)
{
    char **v = realloc(en->val, (en->nval + 1) * sizeof *v);
    if (!v)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    en->val = v;
    char **s = realloc(en->shown, (en->nval + 1) * sizeof *s);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    en->shown = s;
    en->val[en->nval] = dupstr(val);
    en->shown[en->nval] = dupstr(shown);
    if (!en->val[en->nval] || !en->shown[en->nval]) {
        free(en->val[en->nval]);
        free(en->shown[en->nval]);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    en->nval++;
    return FS_OK;
}

/* "a..b" with integers a, b: 1 and the bounds; 0 when s is not a range. */
static int parse_range(const char *s, long long *a, long long *b)
{
    const char *dots = strstr(s, "..");
    char first[32];
    if (!dots || (size_t)(dots - s) >= sizeof first)
        return 0;
    memcpy(first, s, (size_t)(dots - s));
    first[dots - s] = 0;
    int64_t x, y;
    if (fs_parse_i64(first, INT64_MIN, INT64_MAX, "range", &x, NULL) ||
        fs_parse_i64(dots + 2, INT64_MIN, INT64_MAX, "range", &y, NULL))
        return 0;
    *a = x;
    *b = y;
    return 1;
}

/* Check one value of key against its range, with the file position in the message. */
static fs_status check_value(const char *origin, int line, const char *key, const char *val,
                             fs_error *e)
{
    fs_params p;
    fs_params_default(&p);
    fs_error sub;
    if (fs_params_set(&p, key, val, &sub))
        return fs_fail(e, FS_EINVAL, "%s:%d: %s", origin, line, sub.msg);
    return FS_OK;
}

static int is_builtin_init(const char *v) { return !strcmp(v, "dense") || !strcmp(v, "needle"); }

/* Add one item of a value list (a single value or a range) to en. */
static fs_status add_item(struct entry *en, const char *origin, const char *item, fs_error *e)
{
    long long a, b;
    if (parse_range(item, &a, &b)) {
        if (a > b)
            return fs_fail(e, FS_EINVAL,
                           "%s:%d: %s: the range %s is empty (write FIRST..LAST with FIRST <= "
                           "LAST)",
                           origin, en->line, en->key, item);
        if ((unsigned long long)(b - a) >= FS_SWEEP_MAX_JOBS)
            return fs_fail(e, FS_EINVAL, "%s:%d: %s: the range %s has more than %d values", origin,
                           en->line, en->key, item, FS_SWEEP_MAX_JOBS);
        for (long long v = a;; v++) {
            char txt[32];
            snprintf(txt, sizeof txt, "%lld", v);
            fs_status st = check_value(origin, en->line, en->key, txt, e);
            if (!st)
                st = add_value(en, txt, txt, e);
            if (st)
                return st;
            if (v == b)
                break;
        }
        return FS_OK;
    }
    if (strstr(item, "..") && strcmp(en->key, "init") != 0)
        return fs_fail(e, FS_EINVAL,
                       "%s:%d: %s: '%s' is not a range (write FIRST..LAST with "
                       "integers, e.g. 1..5)",
                       origin, en->line, en->key, item);
    fs_status st = check_value(origin, en->line, en->key, item, e);
    if (st)
        return st;
    if (!strcmp(en->key, "init") && !is_builtin_init(item)) {
        /* The jobs may run from another directory (a resume, a batch job):
         * a relative path is made absolute now. */
        char abs[PATH_MAX];
        if (!realpath(item, abs) || access(abs, R_OK) != 0)
            return fs_fail(e, FS_EINVAL,
                           "%s:%d: init: cannot read '%s': %s (allowed: dense, "
                           "needle or a readable extended XYZ file)",
                           origin, en->line, item, strerror(errno));
        return add_value(en, abs, item, e);
    }
    return add_value(en, item, item, e);
}

static fs_status parse_line(char *l, const char *origin, int lineno, struct entry *en, fs_error *e)
{
    memset(en, 0, sizeof *en);
    char *eq = strchr(l, '=');
    if (!eq)
        return fs_fail(e, FS_EINVAL,
                       "%s:%d: expected 'key = value' or 'key = v1,v2,...' or "
                       "'key = FIRST..LAST', got '%s'",
                       origin, lineno, l);
    *eq = 0;
    char *key = fs_trim(l), *val = fs_trim(eq + 1);
    en->line = lineno;
    if (strlen(key) >= sizeof en->key)
        return fs_fail(e, FS_EINVAL, "%s:%d: unknown parameter '%s'", origin, lineno, key);
    for (size_t i = 0; key[i]; i++)
        en->key[i] = key[i] == '_' ? '-' : key[i];
    if (!strcmp(en->key, "seeds"))
        snprintf(en->key, sizeof en->key, "seed");
    if (!strcmp(en->key, "out"))
        return fs_fail(e, FS_EINVAL,
                       "%s:%d: out: a sweep sets each job's run directory "
                       "itself (DIR/NAME, DIR from --out); remove this line",
                       origin, lineno);
    /* Unknown keys first, so that the message names the key, not a value. */
    size_t nkeys;
    const fs_opt *keys = fs_params_options(&nkeys);
    fs_error sub;
    if (!fs_opt_find(keys, nkeys, en->key)) {
        fs_params_unknown(en->key, &sub);
        return fs_fail(e, FS_EINVAL, "%s:%d: %s", origin, lineno, sub.msg);
    }
    if (!*val)
        return fs_fail(e, FS_EINVAL, "%s:%d: %s: missing value", origin, lineno, en->key);
    long long a, b;
    en->axis = strchr(val, ',') != NULL || parse_range(val, &a, &b);
    if (en->axis && !strcmp(en->key, "threads"))
        return fs_fail(e, FS_EINVAL,
                       "%s:%d: threads cannot be an axis (results do not depend "
                       "on it); give one value, or --threads-per-job",
                       origin, lineno);
    char *copy = dupstr(val);
    if (!copy)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    fs_status st = FS_OK;
    char *save = NULL;
    if (en->axis && (val[0] == ',' || val[strlen(val) - 1] == ',' || strstr(val, ",,")))
        st = fs_fail(e, FS_EINVAL, "%s:%d: %s: empty value in the list '%s'", origin, lineno,
                     en->key, val);
    for (char *it = strtok_r(copy, ",", &save); it && !st; it = strtok_r(NULL, ",", &save)) {
        char *item = fs_trim(it);
        if (!*item)
            st = fs_fail(e, FS_EINVAL, "%s:%d: %s: empty value in the list '%s'", origin, lineno,
                         en->key, val);
        else
            st = add_item(en, origin, item, e);
    }
    free(copy);
    for (size_t i = 0; i < en->nval && !st; i++)
        for (size_t k = 0; k < i && !st; k++)
            if (!strcmp(en->val[i], en->val[k]))
                st = fs_fail(e, FS_EINVAL, "%s:%d: %s: the value '%s' is listed twice", origin,
                             lineno, en->key, en->shown[i]);
    return st;
}

/* A value as it appears in a job name: file-name characters only. */
static void name_value(char *out, size_t n, const char *v)
{
    size_t k = 0;
    for (size_t i = 0; v[i] && k + 1 < n && k < VALUE_NAME_MAX; i++) {
        unsigned char c = (unsigned char)v[i];
        out[k++] = (isalnum(c) || c == '.' || c == '+' || c == '-') ? (char)c : '-';
    }
    out[k] = 0;
}

static int cmp_names(const void *a, const void *b)
{
    const fs_sweep_job *x = *(const fs_sweep_job *const *)a, *y = *(const fs_sweep_job *const *)b;
    return strcmp(x->name, y->name);
}

static fs_status check_unique_names(fs_sweep *sw, fs_error *e)
{
    if (sw->njobs < 2)
        return FS_OK;
    fs_sweep_job **v = malloc(sw->njobs * sizeof *v);
    if (!v)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    for (size_t i = 0; i < sw->njobs; i++)
        v[i] = &sw->jobs[i];
    qsort(v, sw->njobs, sizeof *v, cmp_names);
    fs_status st = FS_OK;
    for (size_t i = 1; i < sw->njobs && !st; i++)
        if (!strcmp(v[i]->name, v[i - 1]->name))
            st = fs_fail(e, FS_EINVAL,
                         "two jobs would get the same directory name '%s' (values "
                         "that differ only in characters other than letters, digits, '.', "
                         "'+', '-', or beyond %d characters); rename the files or values",
                         v[i]->name, VALUE_NAME_MAX);
    free(v);
    return st;
}

static double job_work(const fs_params *p)
{
    return (double)p->N * (double)(p->cycles > 0 ? p->cycles : 1);
}

/* Build job k (mixed radix over the axes, the last axis fastest). */
static fs_status make_job(fs_sweep *sw, const struct entry *en, size_t nen, size_t k,
                          const char *origin, fs_error *e)
{
    fs_sweep_job *j = &sw->jobs[k];
    memset(j, 0, sizeof *j);
    j->recorded = -1;
    size_t pick[256];
    size_t rest = k;
    for (size_t i = nen; i-- > 0;) {
        pick[i] = 0;
        if (en[i].axis) {
            pick[i] = rest % en[i].nval;
            rest /= en[i].nval;
        }
    }
    fs_params_default(&j->p);
    fs_buf conf = {0}, axes = {0};
    char line[FS_PATH_MAX + 128];
    int w = snprintf(line, sizeof line, "# fragsed sweep job %zu\n", k);
    fs_status st = fs_buf_put(&conf, line, (size_t)w);
    for (size_t i = 0; i < nen && !st; i++) {
        const char *v = en[i].val[pick[i]];
        if (!strcmp(en[i].key, "threads"))
            continue; /* per job: the sweep passes --threads */
        fs_error sub;
        if (fs_params_set(&j->p, en[i].key, v, &sub))
            st = fs_fail(e, FS_EINVAL, "%s:%d: %s", origin, en[i].line, sub.msg);
        w = snprintf(line, sizeof line, "%s = %s\n", en[i].key, v);
        if (!st)
            st = fs_buf_put(&conf, line, (size_t)w);
        if (en[i].axis && !st) {
            w = snprintf(line, sizeof line, "\t%s", v);
            st = fs_buf_put(&axes, line, (size_t)w);
        }
    }
    /* Name: model first, then the axes in the order of the file. */
    char val[VALUE_NAME_MAX + 1];
    name_value(val, sizeof val, j->p.model);
    size_t used = (size_t)snprintf(j->name, sizeof j->name, "model=%s", val);
    for (size_t i = 0; i < nen && !st; i++) {
        if (!en[i].axis || !strcmp(en[i].key, "model"))
            continue;
        name_value(val, sizeof val, en[i].shown[pick[i]]);
        used += (size_t)snprintf(j->name + used, used < sizeof j->name ? sizeof j->name - used : 0,
                                 "_%s=%s", en[i].key, val);
        if (used >= sizeof j->name)
            st = fs_fail(e, FS_EINVAL,
                         "%s: job %zu: its directory name would be longer than %d "
                         "characters; use fewer axes or shorter values",
                         origin, k, FS_SWEEP_NAME_MAX);
    }
    if (!st)
        st = fs_buf_put(&conf, "", 1);
    if (!st)
        st = fs_buf_put(&axes, "", 1);
    if (st) {
        fs_buf_free(&conf);
        fs_buf_free(&axes);
        return st == FS_EINVAL ? st : fs_fail(e, st, "out of memory");
    }
    j->conf = (char *)conf.data;
    j->axes = (char *)axes.data;
    fs_error sub;
    if (fs_params_validate(&j->p, &sub))
        return fs_fail(e, FS_EINVAL, "%s: job %s: %s", origin, j->name, sub.msg);
    j->work = job_work(&j->p);
    return FS_OK;
}

fs_status fs_sweep_parse(const char *text, const char *origin, fs_sweep *sw, fs_error *e)
{
    memset(sw, 0, sizeof *sw);
    struct entry *en = NULL;
    size_t nen = 0;
    fs_status st = FS_OK;
    int lineno = 0;
    const char *s = text;
    char line[FS_PATH_MAX + 256];
    char *l;
    int got = 0;
    while (!st && (got = fs_kv_line(&s, line, sizeof line, &lineno, &l)) > 0) {
        if (nen >= 256) {
            st = fs_fail(e, FS_EINVAL, "%s:%d: too many lines (at most 256 keys)", origin, lineno);
            break;
        }
        struct entry *ne = realloc(en, (nen + 1) * sizeof *ne);
        if (!ne) {
            st = fs_fail(e, FS_ENOMEM, "out of memory");
            break;
        }
        en = ne;
        st = parse_line(l, origin, lineno, &en[nen], e);
        nen++;
        if (st)
            break;
        for (size_t i = 0; i + 1 < nen && !st; i++)
            if (!strcmp(en[i].key, en[nen - 1].key))
                st = fs_fail(e, FS_EINVAL,
                             "%s:%d: %s is given twice (first on line %d); give "
                             "all its values on one line: %s = v1,v2,...",
                             origin, lineno, en[i].key, en[i].line, en[i].key);
    }
    if (got < 0)
        st = fs_fail(e, FS_EINVAL,
                     "%s:%d: line too long (over %zu characters; no key or value is that long)",
                     origin, lineno, sizeof line - 1);
    size_t njobs = 1;
    for (size_t i = 0; i < nen && !st; i++) {
        if (!strcmp(en[i].key, "threads")) {
            fs_params tp; /* the value was checked (check_value): read it the same way */
            fs_params_default(&tp);
            if (fs_params_set(&tp, "threads", en[i].val[0], NULL) == FS_OK)
                sw->threads = tp.threads;
        }
        if (!en[i].axis)
            continue;
        if (sw->naxes >= FS_SWEEP_MAX_AXES) {
            st = fs_fail(e, FS_EINVAL, "%s: more than %d axes", origin, FS_SWEEP_MAX_AXES);
            break;
        }
        if (!(sw->axis_keys[sw->naxes++] = dupstr(en[i].key)))
            st = fs_fail(e, FS_ENOMEM, "out of memory");
        njobs *= en[i].nval;
        if (njobs > FS_SWEEP_MAX_JOBS)
            st = fs_fail(e, FS_EINVAL,
                         "%s: the sweep has more than %d jobs (the product of "
                         "the axes up to line %d)",
                         origin, FS_SWEEP_MAX_JOBS, en[i].line);
    }
    if (!st && !(sw->jobs = calloc(njobs, sizeof *sw->jobs)))
        st = fs_fail(e, FS_ENOMEM, "out of memory");
    if (!st) {
        sw->njobs = njobs;
        for (size_t k = 0; k < njobs && !st; k++)
            st = make_job(sw, en, nen, k, origin, e);
    }
    if (!st)
        st = check_unique_names(sw, e);
    if (!st && !(sw->source = dupstr(text)))
        st = fs_fail(e, FS_ENOMEM, "out of memory");
    free_entries(en, nen);
    if (st)
        fs_sweep_free(sw);
    return st;
}

fs_status fs_sweep_load(const char *path, fs_sweep *sw, fs_error *e)
{
    memset(sw, 0, sizeof *sw);
    char *text;
    fs_status st = fs_read_text(path, "sweep file", &text, e);
    if (st)
        return st;
    st = fs_sweep_parse(text, path, sw, e);
    free(text);
    return st;
}

void fs_sweep_free(fs_sweep *sw)
{
    for (size_t i = 0; i < sw->njobs; i++) {
        free(sw->jobs[i].conf);
        free(sw->jobs[i].axes);
    }
    free(sw->jobs);
    for (size_t i = 0; i < sw->naxes; i++)
        free(sw->axis_keys[i]);
    free(sw->source);
    memset(sw, 0, sizeof *sw);
}

/* -------------------------------------------------------- the directory */

static int sub_path(char *out, size_t n, const char *dir, const char *a, const char *b,
                    const char *c)
{
    int w = snprintf(out, n, "%s/%s%s%s%s", dir, a, b ? "/" : "", b ? b : "", c ? c : "");
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

static fs_status dir_usable(const char *dir, fs_error *e)
{
    int exists, empty;
    fs_status st = fs_out_dir_exists(dir, &exists, e);
    if (st || !exists)
        return st;
    if ((st = fs_dir_empty(dir, &empty, e)))
        return st;
    if (!empty)
        return fs_fail(e, FS_EINVAL,
                       "out: %s exists and is not empty; continue the sweep in "
                       "it with 'fragsed sweep --resume %s', or choose another --out",
                       dir, dir);
    return FS_OK;
}

static fs_status make_dir(const char *path, fs_error *e)
{
    if (mkdir(path, 0777) != 0 && errno != EEXIST)
        return fs_fail(e, FS_EIO, "cannot create %s: %s", path, strerror(errno));
    return FS_OK;
}

/* Write the table `name` of the sweep directory from b, which st says was built whole
 * (else: out of memory); b is freed either way. */
static fs_status write_table(const char *dir, const char *name, fs_buf *b, fs_status st,
                             fs_error *e)
{
    if (st) {
        fs_buf_free(b);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    char path[FS_PATH_MAX + 64];
    sub_path(path, sizeof path, dir, SWEEP_SUB, name, NULL);
    st = fs_write_atomic(path, b->data, b->len, e);
    fs_buf_free(b);
    return st;
}

static fs_status write_jobs_tsv(const fs_sweep *sw, const char *dir, fs_error *e)
{
    fs_buf b = {0};
    char line[512];
    (void)dir; /* not named in the file: a sweep directory may be moved */
    int w = snprintf(line, sizeof line,
                     "# fragsed sweep: %zu jobs; run directories NAME beside "
                     "sweep/, parameters sweep/conf/NAME.conf\njob\tname",
                     sw->njobs);
    fs_status st = fs_buf_put(&b, line, (size_t)w);
    for (size_t a = 0; a < sw->naxes && !st; a++) {
        w = snprintf(line, sizeof line, "\t%s", sw->axis_keys[a]);
        st = fs_buf_put(&b, line, (size_t)w);
    }
    st |= fs_buf_put(&b, "\n", 1);
    for (size_t i = 0; i < sw->njobs && !st; i++) {
        w = snprintf(line, sizeof line, "%zu\t%s", i, sw->jobs[i].name);
        st = fs_buf_put(&b, line, (size_t)w);
        st |= fs_buf_put(&b, sw->jobs[i].axes, strlen(sw->jobs[i].axes));
        st |= fs_buf_put(&b, "\n", 1);
    }
    return write_table(dir, "jobs.tsv", &b, st, e);
}

fs_status fs_sweep_create_dir(const fs_sweep *sw, const char *dir, fs_error *e)
{
    fs_status st = dir_usable(dir, e);
    if (st)
        return st;
    char path[FS_PATH_MAX + 512];
    if (strlen(dir) + FS_SWEEP_NAME_MAX + 32 >= FS_PATH_MAX)
        return fs_fail(e, FS_EINVAL, "out: %s: path too long", dir);
    char top[FS_PATH_MAX];
    if ((st = fs_mkdirs(dir, top, sizeof top, e)))
        return st;
    const char *subs[] = {NULL, "conf", "log"};
    for (size_t i = 0; i < 3; i++) {
        sub_path(path, sizeof path, dir, SWEEP_SUB, subs[i], NULL);
        if ((st = make_dir(path, e)))
            return st;
    }
    sub_path(path, sizeof path, dir, SWEEP_SUB, "input.sweep", NULL);
    if ((st = fs_write_atomic(path, sw->source, strlen(sw->source), e)))
        return st;
    for (size_t i = 0; i < sw->njobs; i++) {
        sub_path(path, sizeof path, dir, SWEEP_SUB "/conf", sw->jobs[i].name, ".conf");
        if ((st = fs_write_atomic(path, sw->jobs[i].conf, strlen(sw->jobs[i].conf), e)))
            return st;
    }
    if ((st = fs_sweep_write_status(dir, sw, e)))
        return st;
    /* jobs.tsv last: its presence says the sweep directory is complete. */
    return write_jobs_tsv(sw, dir, e);
}

fs_status fs_sweep_open_dir(const char *dir, fs_sweep *sw, fs_error *e)
{
    memset(sw, 0, sizeof *sw);
    char path[FS_PATH_MAX + 512];
    sub_path(path, sizeof path, dir, SWEEP_SUB, "jobs.tsv", NULL);
    char *text;
    size_t n;
    if (access(path, F_OK) != 0)
        return fs_fail(e, FS_EINVAL, "resume: %s is not a sweep directory (no %s)", dir, path);
    fs_status st = fs_read_file(path, &text, &n, 64u << 20, e);
    if (st)
        return fs_fail(e, FS_EINVAL, "resume: %s", e->msg);
    size_t cap = 0;
    int header = 0, lineno = 0;
    for (char *save = NULL, *l = strtok_r(text, "\n", &save); l && !st;
         l = strtok_r(NULL, "\n", &save)) {
        lineno++;
        if (*l == '#')
            continue;
        if (!header) {
            header = 1;
            if (strncmp(l, "job\tname", 8)) {
                st = fs_fail(e, FS_EINVAL, "resume: %s:%d: expected the header 'job<TAB>name'",
                             path, lineno);
                break;
            }
            char *save2 = NULL;
            strtok_r(l, "\t", &save2);
            strtok_r(NULL, "\t", &save2);
            for (char *k = strtok_r(NULL, "\t", &save2); k && !st; k = strtok_r(NULL, "\t", &save2))
                if (sw->naxes >= FS_SWEEP_MAX_AXES || !(sw->axis_keys[sw->naxes++] = dupstr(k)))
                    st = fs_fail(e, FS_EINVAL, "resume: %s: bad header", path);
            continue;
        }
        char *tab = strchr(l, '\t');
        char *name = tab ? tab + 1 : NULL;
        char *axes = name ? strchr(name, '\t') : NULL;
        if (axes)
            *axes = 0;
        if (tab)
            *tab = 0; /* l: the job index alone */
        uint64_t index;
        if (!name || fs_parse_u64(l, sw->njobs, sw->njobs, "job", &index, NULL) || !*name ||
            strlen(name) > FS_SWEEP_NAME_MAX || strchr(name, '/')) {
            st = fs_fail(e, FS_EINVAL, "resume: %s:%d: malformed job line", path, lineno);
            break;
        }
        if (sw->njobs == cap) {
            cap = cap ? 2 * cap : 64;
            fs_sweep_job *nj = realloc(sw->jobs, cap * sizeof *nj);
            if (!nj) {
                st = fs_fail(e, FS_ENOMEM, "out of memory");
                break;
            }
            sw->jobs = nj;
        }
        fs_sweep_job *j = &sw->jobs[sw->njobs++];
        memset(j, 0, sizeof *j);
        j->recorded = -1;
        snprintf(j->name, sizeof j->name, "%s", name);
        if (axes)
            *axes = '\t';
        j->axes = dupstr(axes ? axes : "");
        char cpath[FS_PATH_MAX + 512];
        sub_path(cpath, sizeof cpath, dir, SWEEP_SUB "/conf", j->name, ".conf");
        size_t cl;
        if (!j->axes) {
            st = fs_fail(e, FS_ENOMEM, "out of memory");
        } else if ((st = fs_read_file(cpath, &j->conf, &cl, 1 << 20, e))) {
            st = fs_fail(e, FS_EINVAL, "resume: %s", e->msg);
        } else {
            fs_params_default(&j->p);
            fs_error sub;
            if (fs_params_parse_text(&j->p, j->conf, cpath, 0, &sub) ||
                fs_params_validate(&j->p, &sub))
                st = fs_fail(e, FS_EINVAL, "resume: %s", sub.msg);
            j->work = job_work(&j->p);
        }
    }
    free(text);
    if (!st && sw->njobs == 0)
        st = fs_fail(e, FS_EINVAL, "resume: %s lists no jobs", path);
    if (!st) {
        sub_path(path, sizeof path, dir, SWEEP_SUB, "input.sweep", NULL);
        if (fs_read_file(path, &sw->source, &n, 1 << 20, e))
            sw->source = dupstr("");
        if (!sw->source)
            st = fs_fail(e, FS_ENOMEM, "out of memory");
    }
    if (st)
        fs_sweep_free(sw);
    return st;
}

fs_status fs_sweep_same(const fs_sweep *a, const fs_sweep *b, fs_error *e)
{
    if (a->njobs != b->njobs)
        return fs_fail(e, FS_EINVAL, "it has %zu jobs, the sweep directory %zu", a->njobs,
                       b->njobs);
    char ta[8192], tb[8192];
    for (size_t i = 0; i < a->njobs; i++) {
        if (strcmp(a->jobs[i].name, b->jobs[i].name))
            return fs_fail(e, FS_EINVAL, "its job %zu is %s, the sweep directory's %s", i,
                           a->jobs[i].name, b->jobs[i].name);
        fs_params_format(&a->jobs[i].p, ta, sizeof ta);
        fs_params_format(&b->jobs[i].p, tb, sizeof tb);
        if (strcmp(ta, tb))
            return fs_fail(e, FS_EINVAL, "job %s has other parameters", a->jobs[i].name);
    }
    return FS_OK;
}

fs_status fs_sweep_lock(const char *dir, double wait_s, int *fd, fs_error *e)
{
    char path[FS_PATH_MAX + 64];
    sub_path(path, sizeof path, dir, SWEEP_SUB, "lock", NULL);
    /* Not close-on-exec: the jobs inherit it, so the lock lasts until the
     * last job of a killed sweep has stopped (they get SIGTERM and write a
     * checkpoint), and a resume cannot race with them. */
    int f = open(path, O_RDWR | O_CREAT, 0666);
    if (f < 0)
        return fs_fail(e, FS_EIO, "cannot open %s: %s", path, strerror(errno));
    double t0 = fs_now();
    while (flock(f, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK && errno != EINTR) {
            close(f);
            return fs_fail(e, FS_EIO, "cannot lock %s: %s", path, strerror(errno));
        }
        if (fs_now() - t0 >= wait_s) {
            close(f);
            return fs_fail(e, FS_EINVAL,
                           "%s is in use by another sweep (or the jobs of a "
                           "stopped one are still writing their checkpoints); try again later",
                           dir);
        }
        struct timespec ts = {0, 50 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    *fd = f;
    return FS_OK;
}

/* ------------------------------------------------------ jobs on disk */

static int file_exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* 1 when the checkpoint's header says done at t == cycles, 0 when it says
 * otherwise, -1 when it cannot be read. */
static int checkpoint_done(const char *jobdir, int64_t cycles)
{
    int64_t t;
    int done;
    if (fs_checkpoint_peek(jobdir, &t, &done))
        return -1;
    return done == 1 && t == cycles;
}

/* The t of the last complete row of cycles.csv (-1 if none). */
static int64_t last_row_t(const char *jobdir)
{
    char path[FS_PATH_MAX + 400];
    snprintf(path, sizeof path, "%s/cycles.csv", jobdir);
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    char buf[4096];
    long size = (fseek(f, 0, SEEK_END) == 0) ? ftell(f) : -1;
    long from = size > (long)sizeof buf - 1 ? size - (long)sizeof buf + 1 : 0;
    size_t n = 0;
    if (size > 0 && fseek(f, from, SEEK_SET) == 0)
        n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    if (n < 2 || buf[n - 1] != '\n')
        return -1;
    buf[n - 1] = 0;
    char *l = strrchr(buf, '\n');
    l = l ? l + 1 : buf;
    char *comma = strchr(l, ',');
    int64_t t;
    if (!comma)
        return -1;
    *comma = 0;
    return fs_parse_i64(l, INT64_MIN, INT64_MAX, "t", &t, NULL) ? -1 : t;
}

fs_sweep_disk fs_sweep_job_disk(const char *dir, const fs_sweep_job *j)
{
    char jobdir[FS_PATH_MAX + 64], path[FS_PATH_MAX + 96];
    snprintf(jobdir, sizeof jobdir, "%s/%s", dir, j->name);
    snprintf(path, sizeof path, "%s/%s", jobdir, FS_CHECKPOINT_NAME);
    if (!file_exists(path))
        return FS_SWEEP_DISK_NONE;
    snprintf(path, sizeof path, "%s/packing.xyz", jobdir);
    if (file_exists(path)) {
        int d = checkpoint_done(jobdir, j->p.cycles);
        /* A checkpoint of another format version: trust a complete cycles.csv. */
        if (d == 1 || (d < 0 && last_row_t(jobdir) == j->p.cycles))
            return FS_SWEEP_DISK_FINISHED;
    }
    return FS_SWEEP_DISK_RESUMABLE;
}

fs_status fs_sweep_job_clean(const char *dir, const fs_sweep_job *j, fs_error *e)
{
    char jobdir[FS_PATH_MAX + 64], path[FS_PATH_MAX + 400];
    snprintf(jobdir, sizeof jobdir, "%s/%s", dir, j->name);
    DIR *d = opendir(jobdir);
    if (!d)
        return errno == ENOENT ? FS_OK
                               : fs_fail(e, FS_EIO, "cannot read %s: %s", jobdir, strerror(errno));
    struct dirent *de;
    fs_status st = FS_OK;
    while ((de = readdir(d)) && !st) {
        if (!strcmp(de->d_name, ".") || !strcmp(de->d_name, ".."))
            continue;
        snprintf(path, sizeof path, "%s/%s", jobdir, de->d_name);
        struct stat sb;
        /* Only what fragsed run writes (regular files): anything else means
         * the directory is not a half-made run, and is left alone. */
        if (lstat(path, &sb) != 0 || !S_ISREG(sb.st_mode))
            st = fs_fail(e, FS_EIO,
                         "%s: not removed (it holds %s, which fragsed run does not "
                         "write); move it away and resume again",
                         jobdir, de->d_name);
        else if (unlink(path) != 0)
            st = fs_fail(e, FS_EIO, "cannot remove %s: %s", path, strerror(errno));
    }
    closedir(d);
    if (!st && rmdir(jobdir) != 0)
        st = fs_fail(e, FS_EIO, "cannot remove %s: %s", jobdir, strerror(errno));
    return st;
}

static const char *const state_names[] = {"pending", "running", "done", "failed", "interrupted"};

const char *fs_sweep_state_name(fs_sweep_state s)
{
    return (unsigned)s < 5 ? state_names[s] : "unknown";
}

static void read_status(const char *dir, fs_sweep *sw)
{
    char path[FS_PATH_MAX + 64];
    sub_path(path, sizeof path, dir, SWEEP_SUB, "status.tsv", NULL);
    char *text;
    size_t n;
    fs_error e;
    if (fs_read_file(path, &text, &n, 64u << 20, &e))
        return;
    for (char *save = NULL, *l = strtok_r(text, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
        if (!isdigit((unsigned char)*l))
            continue;
        char *f[6] = {0};
        char *save2 = NULL;
        size_t nf = 0;
        for (char *t = strtok_r(l, "\t", &save2); t && nf < 6; t = strtok_r(NULL, "\t", &save2))
            f[nf++] = t;
        if (nf < 3)
            continue;
        uint64_t k;
        if (!sw->njobs || fs_parse_u64(f[0], 0, sw->njobs - 1, "job", &k, NULL) ||
            strcmp(f[1], sw->jobs[k].name))
            continue;
        for (int s = 0; s < 5; s++)
            if (!strcmp(f[2], state_names[s]))
                sw->jobs[k].recorded = s;
        /* Kept for the jobs that are not run again (their time, their place). */
        int64_t code;
        if (nf >= 6) {
            if (!fs_parse_i64(f[3], INT_MIN, INT_MAX, "exit", &code, NULL))
                sw->jobs[k].exit_code = (int)code;
            if (fs_parse_f64(f[4], 0, DBL_MAX, "seconds", &sw->jobs[k].seconds, NULL))
                sw->jobs[k].seconds = 0;
            if (strcmp(f[5], "-"))
                snprintf(sw->jobs[k].where, sizeof sw->jobs[k].where, "%s", f[5]);
        }
    }
    free(text);
}

fs_status fs_sweep_scan(const char *dir, fs_sweep *sw, fs_error *e)
{
    (void)e;
    read_status(dir, sw);
    for (size_t i = 0; i < sw->njobs; i++) {
        fs_sweep_job *j = &sw->jobs[i];
        j->state = fs_sweep_job_disk(dir, j) == FS_SWEEP_DISK_FINISHED ? FS_SWEEP_DONE
                                                                       : FS_SWEEP_PENDING;
        if (j->state == FS_SWEEP_PENDING && j->recorded == FS_SWEEP_INTERRUPTED)
            j->state = FS_SWEEP_INTERRUPTED;
    }
    return FS_OK;
}

fs_status fs_sweep_write_status(const char *dir, const fs_sweep *sw, fs_error *e)
{
    fs_buf b = {0};
    const char *head = "# fragsed sweep status (rewritten as jobs start and end)\n"
                       "job\tname\tstate\texit\tseconds\twhere\n";
    fs_status st = fs_buf_put(&b, head, strlen(head));
    char line[FS_SWEEP_NAME_MAX + 256];
    for (size_t i = 0; i < sw->njobs && !st; i++) {
        const fs_sweep_job *j = &sw->jobs[i];
        int w = snprintf(line, sizeof line, "%zu\t%s\t%s\t%d\t%.3f\t%s\n", i, j->name,
                         fs_sweep_state_name(j->state), j->exit_code, j->seconds,
                         j->where[0] ? j->where : "-");
        st = fs_buf_put(&b, line, (size_t)w);
    }
    return write_table(dir, "status.tsv", &b, st, e);
}

struct qitem {
    double work;
    size_t job;
};

static int cmp_work(const void *a, const void *b)
{
    const struct qitem *x = a, *y = b;
    if (x->work != y->work)
        return x->work > y->work ? -1 : 1;
    return x->job < y->job ? -1 : x->job > y->job;
}

size_t fs_sweep_queue(const fs_sweep *sw, size_t *queue)
{
    struct qitem *q = malloc((sw->njobs ? sw->njobs : 1) * sizeof *q);
    size_t n = 0;
    for (size_t i = 0; i < sw->njobs; i++)
        if (sw->jobs[i].state != FS_SWEEP_DONE) {
            if (q)
                q[n] = (struct qitem){sw->jobs[i].work, i};
            queue[n++] = i;
        }
    /* Without memory for the sort, job order is a fine order too. */
    if (q) {
        qsort(q, n, sizeof *q, cmp_work);
        for (size_t i = 0; i < n; i++)
            queue[i] = q[i].job;
        free(q);
    }
    return n;
}

/* ---------------------------------------------------------- processes */

fs_status fs_sweep_spawn(const char *bin, const char *dir, const fs_sweep_job *j, int64_t threads,
                         pid_t *pid, int *resumed, fs_error *e)
{
    char jobdir[FS_PATH_MAX + 64], conf[FS_PATH_MAX + 400], logp[FS_PATH_MAX + 400];
    snprintf(jobdir, sizeof jobdir, "%s/%s", dir, j->name);
    sub_path(conf, sizeof conf, dir, SWEEP_SUB "/conf", j->name, ".conf");
    sub_path(logp, sizeof logp, dir, SWEEP_SUB "/log", j->name, ".log");
    int fd = open(logp, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
    if (fd < 0)
        return fs_fail(e, FS_EIO, "cannot open %s: %s", logp, strerror(errno));
    /* The job's process keeps its log locked (the lock belongs to the open
     * file, which becomes its stdout and stderr).  A process of an earlier,
     * killed sweep may still be writing its checkpoint -- under MPI its rank
     * died, and it holds no other lock -- so wait for it before reading the
     * job's state. */
    double t0 = fs_now();
    while (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK && errno != EINTR)
            break; /* no locks on this file system: go on without */
        if (fs_now() - t0 > 60) {
            close(fd);
            return fs_fail(e, FS_EIO,
                           "job %s: a process of an earlier sweep still runs it "
                           "(it holds %s); not started",
                           j->name, logp);
        }
        struct timespec ts = {0, 50 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    fs_sweep_disk disk = fs_sweep_job_disk(dir, j);
    *resumed = disk != FS_SWEEP_DISK_NONE;
    fs_status st;
    if (disk == FS_SWEEP_DISK_NONE && (st = fs_sweep_job_clean(dir, j, e))) {
        close(fd);
        return st;
    }
    char tbuf[32];
    snprintf(tbuf, sizeof tbuf, "%" PRId64, threads > 0 ? threads : 1);
    char *argv_run[] = {(char *)"fragsed", (char *)"run", (char *)"--config",  conf,
                        (char *)"--out",   jobdir,        (char *)"--threads", tbuf,
                        (char *)"--quiet", NULL};
    char *argv_res[] = {(char *)"fragsed",   (char *)"run", (char *)"--resume", jobdir,
                        (char *)"--threads", tbuf,          (char *)"--quiet",  NULL};
    char **argv = *resumed ? argv_res : argv_run;
    char head[FS_PATH_MAX + 128];
    time_t now = time(NULL);
    struct tm tmv;
    char when[64];
    strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", gmtime_r(&now, &tmv));
    int hl = snprintf(head, sizeof head, "== fragsed sweep %s: %s %s ==\n", when,
                      *resumed ? "resume" : "start", j->name);
    if (write(fd, head, (size_t)(hl < (int)sizeof head ? hl : (int)sizeof head - 1)) < 0) {
        /* the log is only informative */
    }
    pid_t parent = getpid();
    pid_t p = fork();
    if (p < 0) {
        close(fd);
        return fs_fail(e, FS_EIO, "cannot start job %s: fork: %s", j->name, strerror(errno));
    }
    if (p == 0) {
#ifdef __linux__
        /* If the sweep dies (kill -9), its jobs stop cleanly with a checkpoint. */
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent)
            _exit(130);
#else
        (void)parent;
#endif
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, NULL);
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        signal(SIGHUP, SIG_DFL);
        signal(SIGCHLD, SIG_DFL);
        int nul = open("/dev/null", O_RDONLY);
        if (nul >= 0) {
            dup2(nul, 0);
            close(nul);
        }
        dup2(fd, 1);
        dup2(fd, 2);
        execv(bin, argv);
        const char *msg = "fragsed sweep: cannot execute the fragsed binary\n";
        if (write(2, msg, strlen(msg)) < 0) {
            /* nothing more can be done */
        }
        _exit(127);
    }
    close(fd);
    *pid = p;
    return FS_OK;
}

fs_status fs_sweep_self_bin(const char *sibling, char *out, size_t n, fs_error *e)
{
    char self[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
    if (len <= 0)
        return fs_fail(e, FS_EIO, "cannot find this executable (/proc/self/exe): %s",
                       strerror(errno));
    self[len] = 0;
    if (sibling) {
        char *slash = strrchr(self, '/');
        size_t dl = slash ? (size_t)(slash - self) : 0;
        if (dl + 1 + strlen(sibling) + 1 > sizeof self)
            return fs_fail(e, FS_EINVAL, "path too long");
        snprintf(slash ? slash + 1 : self, sizeof self - dl - 1, "%s", sibling);
    }
    if (access(self, X_OK) != 0)
        return fs_fail(e, FS_EINVAL,
                       "cannot execute %s (%s); the fragsed binary must be next "
                       "to this one",
                       self, strerror(errno));
    if (strlen(self) >= n)
        return fs_fail(e, FS_EINVAL, "path too long: %s", self);
    snprintf(out, n, "%s", self);
    return FS_OK;
}

void fs_sweep_log_tail(const char *dir, const fs_sweep_job *j, char *out, size_t n)
{
    char logp[FS_PATH_MAX + 400];
    sub_path(logp, sizeof logp, dir, SWEEP_SUB "/log", j->name, ".log");
    out[0] = 0;
    FILE *f = fopen(logp, "rb");
    if (!f)
        return;
    char buf[2048];
    long size = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : 0;
    long from = size > (long)sizeof buf - 1 ? size - (long)sizeof buf + 1 : 0;
    size_t got = 0;
    if (fseek(f, from, SEEK_SET) == 0)
        got = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[got] = 0;
    while (got > 0 && isspace((unsigned char)buf[got - 1]))
        buf[--got] = 0;
    char *l = strrchr(buf, '\n');
    snprintf(out, n, "%s", l ? l + 1 : buf);
}

double fs_sweep_job_fraction(const char *dir, const fs_sweep_job *j, fs_sweep_rows *rc)
{
    char path[FS_PATH_MAX + 96];
    snprintf(path, sizeof path, "%s/%s/cycles.csv", dir, j->name);
    struct stat sb;
    if (stat(path, &sb) != 0)
        return 0;
    /* A resume replaces cycles.csv (a new file): count again from its start. */
    if (sb.st_dev != rc->dev || sb.st_ino != rc->ino || sb.st_size < rc->off) {
        rc->dev = sb.st_dev;
        rc->ino = sb.st_ino;
        rc->off = 0;
        rc->lines = 0;
    }
    if (sb.st_size > rc->off) {
        FILE *f = fopen(path, "rb");
        if (f && fseek(f, (long)rc->off, SEEK_SET) == 0) {
            char buf[65536];
            size_t got;
            while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
                for (size_t i = 0; i < got; i++)
                    rc->lines += buf[i] == '\n';
                rc->off += (off_t)got;
            }
        }
        if (f)
            fclose(f);
    }
    /* lines: the header, row 0 (the initial packing), then one per cycle. */
    int64_t cycles_done = rc->lines - 2;
    if (j->p.cycles <= 0)
        return rc->lines >= 2 ? 1.0 : 0.0;
    if (cycles_done <= 0)
        return 0;
    double f = (double)cycles_done / (double)j->p.cycles;
    return f > 1 ? 1 : f;
}

void fs_sweep_progress_text(const fs_sweep_tally *t, char *buf, size_t n)
{
    char el[32], eta[32] = "--:--";
    fs_hms(el, sizeof el, t->elapsed);
    double gained = t->work_done - t->work_done0;
    if (t->done == t->total)
        snprintf(eta, sizeof eta, "0:00");
    else if (gained > 0 && t->elapsed > 0) {
        double rate = gained / t->elapsed;
        fs_hms(eta, sizeof eta, (t->work_total - t->work_done) / rate);
    }
    double pct = t->work_total > 0 ? 100.0 * t->work_done / t->work_total : 0;
    int w = snprintf(buf, n, "sweep: %zu/%zu done, %zu running, %zu failed", t->done, t->total,
                     t->running, t->failed);
    if (t->interrupted && w > 0 && (size_t)w < n)
        w += snprintf(buf + w, n - (size_t)w, ", %zu interrupted", t->interrupted);
    if (w > 0 && (size_t)w < n)
        snprintf(buf + w, n - (size_t)w, "  %5.1f%% of the work  elapsed %s  ETA %s", pct, el, eta);
}

/* ------------------------------------------------------------- options */

#define SO(f) offsetof(fs_sweep_opts, f)
static const fs_opt sweep_table[] = {
    {.name = "out",
     .kind = FS_OPT_STR,
     .offset = SO(out),
     .metavar = "DIR",
     .help = "the sweep directory (must not exist, or be empty)"},
    {.name = "jobs",
     .kind = FS_OPT_I64,
     .offset = SO(jobs),
     .lo = 1,
     .hi = 4096,
     .metavar = "J",
     .def = "the cores / threads per job",
     .help = "jobs run at the same time"},
    {.name = "threads-per-job",
     .kind = FS_OPT_I64,
     .offset = SO(threads),
     .lo = 1,
     .hi = 1024,
     .metavar = "T",
     .def = "the file's `threads` or 1",
     .help = "--threads of each job"},
    {.name = "resume",
     .kind = FS_OPT_FLAG,
     .offset = SO(resume),
     .help = "continue: rerun nothing finished, resume the rest from\n"
             "their checkpoints (same files as an uninterrupted sweep)"},
    {.name = "quiet",
     .kind = FS_OPT_FLAG,
     .offset = SO(quiet),
     .help = "no progress display (failures are still reported)"},
};
#define SWEEP_NOPTS (sizeof sweep_table / sizeof sweep_table[0])

const fs_opt *fs_sweep_options(size_t *n)
{
    *n = SWEEP_NOPTS;
    return sweep_table;
}

void fs_sweep_help(FILE *f, const char *prog)
{
    fprintf(f,
            "usage: %s sweep SWEEPFILE --out DIR [--jobs J] [--threads-per-job T] [--quiet]\n"
            "       %s sweep --resume DIR [--jobs J] [--threads-per-job T] [--quiet]\n"
            "       %s sweep SWEEPFILE --out DIR --resume   (resume, or start if DIR holds no "
            "sweep)\n\n"
            "Runs the product of the axes of SWEEPFILE as jobs, each `fragsed run` in its own\n"
            "run directory DIR/NAME (docs/sweep.md).  SWEEPFILE holds `key = value` lines of\n"
            "run keys (fragsed run --help); a value with commas (ell = 4,8,16) or a range\n"
            "(seeds = 1..5, i.e. seed) is an axis.  Job names: model=..._KEY=VALUE... .\n\n"
            "options:\n",
            prog, prog, prog);
    /* Under MPI --jobs counts per rank, and its default differs. */
    fs_opt opt[SWEEP_NOPTS];
    memcpy(opt, sweep_table, sizeof opt);
    if (strstr(prog, "mpi")) {
        fs_opt *jobs = (fs_opt *)fs_opt_find(opt, SWEEP_NOPTS, "jobs");
        jobs->help = "jobs run at the same time per rank";
        jobs->def = "1";
    }
    fs_opt_table t = {.opt = opt, .n = SWEEP_NOPTS};
    fs_opt_help_all(f, &t, 1);
    fprintf(f, "\n"
               "Exit status: 0 all jobs done, 1 some jobs failed (see DIR/sweep/status.tsv and\n"
               "DIR/sweep/log/), 2 bad input (nothing written), 3 I/O error, 130 interrupted\n"
               "(the jobs wrote checkpoints; continue with --resume DIR).\n");
}

fs_status fs_sweep_opts_parse(int argc, char **argv, fs_sweep_opts *o, fs_error *e)
{
    memset(o, 0, sizeof *o);
    const char *pos[2] = {NULL, NULL};
    fs_opt_table t = {.opt = sweep_table, .n = SWEEP_NOPTS, .base = o};
    fs_opt_args a = {.tables = &t, .ntables = 1, .pos = pos, .maxpos = 2};
    if (fs_opt_parse(&a, argc, argv, e))
        return FS_EINVAL;
    if (a.help) {
        o->help = 1;
        return FS_OK;
    }
    if (o->resume && !o->out) {
        if (a.npos != 1)
            return fs_fail(e, FS_EINVAL,
                           "--resume needs the sweep directory: fragsed sweep "
                           "--resume DIR");
        o->out = pos[0];
        return FS_OK;
    }
    if (a.npos > 1)
        return fs_fail(e, FS_EINVAL, "unexpected argument '%s' (one SWEEPFILE)", pos[1]);
    o->file = a.npos ? pos[0] : NULL;
    if (!o->file && !o->resume)
        return fs_fail(e, FS_EINVAL, "missing SWEEPFILE: fragsed sweep SWEEPFILE --out DIR");
    if (!o->out)
        return fs_fail(e, FS_EINVAL, "missing --out DIR (the sweep directory)");
    return FS_OK;
}

fs_status fs_sweep_prepare(const fs_sweep_opts *o, fs_sweep *sw, int *lock_fd, fs_error *e)
{
    memset(sw, 0, sizeof *sw);
    *lock_fd = -1;
    /* Every path below is DIR/sweep/.../NAME.ext: bounded once here. */
    if (strlen(o->out) + FS_SWEEP_NAME_MAX + 32 >= FS_PATH_MAX)
        return fs_fail(e, FS_EINVAL, "out: the path of the sweep directory is too long");
    char jobs[FS_PATH_MAX + 64];
    sub_path(jobs, sizeof jobs, o->out, SWEEP_SUB, "jobs.tsv", NULL);
    int fresh = !o->resume || (o->file && access(jobs, F_OK) != 0);
    fs_status st;
    if (fresh) {
        if ((st = fs_sweep_load(o->file, sw, e)))
            return st;
        if ((st = fs_sweep_create_dir(sw, o->out, e))) {
            fs_sweep_free(sw);
            return st;
        }
    } else {
        if ((st = fs_sweep_open_dir(o->out, sw, e)))
            return st;
        if (o->file) {
            fs_sweep other;
            fs_error sub;
            if ((st = fs_sweep_load(o->file, &other, e))) {
                fs_sweep_free(sw);
                return st;
            }
            st = fs_sweep_same(&other, sw, &sub);
            fs_sweep_free(&other);
            if (st) {
                fs_sweep_free(sw);
                return fs_fail(e, FS_EINVAL,
                               "resume: %s does not match the sweep in %s (%s); "
                               "resume with 'fragsed sweep --resume %s' alone",
                               o->file, o->out, sub.msg, o->out);
            }
        }
    }
    if ((st = fs_sweep_lock(o->out, 60.0, lock_fd, e)) || (st = fs_sweep_scan(o->out, sw, e))) {
        if (*lock_fd >= 0)
            close(*lock_fd);
        *lock_fd = -1;
        fs_sweep_free(sw);
    }
    return st;
}

int fs_sweep_cores(void)
{
#ifdef __linux__
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0)
        return CPU_COUNT(&set);
#endif
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)n : 1;
}
