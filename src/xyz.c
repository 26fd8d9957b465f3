/* xyz.c: extended XYZ, the format of every packing and cluster file: one
 * reader (count, comment line, rows laid out by Properties) with one set of
 * messages, and one buffered writer whose numbers are the shortest text that
 * reads back to the same double (src/dtoa.h).
 */
#include "xyz.h"
#include "dtoa.h"
#include "parse.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ------------------------------------------------------------- reading */

/* Line ln, of any length, without its line break; *got = 0 at the end of
 * the file.  A read error is not taken for the end, and a NUL byte is
 * refused: the parsers would stop there and take "X 1 2 3\0junk" for a clean
 * row. */
static fs_status get_line(FILE *f, const char *name, uint64_t ln, char **line, size_t *cap,
                          int *got, fs_error *e)
{
    errno = 0;
    ssize_t len = getline(line, cap, f);
    *got = len >= 0;
    if (len < 0 && (ferror(f) || errno == ENOMEM))
        return fs_fail(e, errno == ENOMEM ? FS_ENOMEM : FS_EIO, "cannot read %s at line %llu: %s",
                       name, (unsigned long long)ln, strerror(errno ? errno : EIO));
    if (len > 0 && memchr(*line, '\0', (size_t)len))
        return fs_fail(e, FS_EINVAL, "%s:%llu: line %llu holds a NUL byte (not a text file)", name,
                       (unsigned long long)ln, (unsigned long long)ln);
    while (len > 0 && ((*line)[len - 1] == '\n' || (*line)[len - 1] == '\r'))
        (*line)[--len] = '\0';
    return FS_OK;
}

/* The count n against the bytes after the count line, so that a short file
 * never sizes an allocation: the comment line takes at least its break and
 * each row at least "S 0 0 0" and a break (the last may lack it), so n rows
 * need 8n bytes.  A stream without a length (a pipe) bounds nothing and is
 * refused. */
static fs_status room(FILE *f, const char *name, uint64_t n, fs_error *e)
{
    struct stat sb;
    int fd = fileno(f);
    long at = ftell(f);
    if (fd < 0 || at < 0 || fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode))
        return fs_fail(e, FS_EINVAL,
                       "%s: not a regular file (its length bounds the number of "
                       "particles it may announce)",
                       name);
    uint64_t left = sb.st_size > (off_t)at ? (uint64_t)(sb.st_size - (off_t)at) : 0;
    if (n > left / 8)
        return fs_fail(e, FS_EINVAL,
                       "%s:1: the header says %llu particles but the file has room "
                       "for at most %llu (a particle line takes at least 8 bytes, 'S 0 0 0')",
                       name, (unsigned long long)n, (unsigned long long)(left / 8));
    return FS_OK;
}

static fs_status count_line(FILE *f, const char *name, uint64_t nmin, uint64_t nmax, uint64_t *n,
                            char **line, size_t *cap, fs_error *e)
{
    int got;
    fs_status st = get_line(f, name, 1, line, cap, &got, e);
    if (st)
        return st;
    if (!got)
        return fs_fail(e, FS_EINVAL, "%s:1: empty file: line 1 must be the number of particles",
                       name);
    fs_error sub;
    if (fs_parse_u64(*line, nmin, nmax, "line 1 (the number of particles)", n, &sub))
        return fs_fail(e, FS_EINVAL, "%s:1: %s", name, sub.msg);
    return room(f, name, *n, e);
}

fs_status fs_xyz_read_count(FILE *f, const char *name, uint64_t nmin, uint64_t nmax, uint64_t *n,
                            fs_error *e)
{
    char *line = NULL;
    size_t cap = 0;
    fs_status st = count_line(f, name, nmin, nmax, n, &line, &cap, e);
    free(line);
    return st;
}

/* Where key=value's value starts in the comment line, and its length. */
static const char *find_value(const char *comment, const char *key, size_t *len)
{
    size_t kl = strlen(key);
    for (const char *p = comment; (p = strstr(p, key)) != NULL; p += kl) {
        if ((p != comment && p[-1] != ' ' && p[-1] != '\t') || p[kl] != '=')
            continue;
        const char *v = p + kl + 1;
        if (*v == '"') {
            v++;
            const char *q = strchr(v, '"');
            if (!q)
                return NULL;
            *len = (size_t)(q - v);
        } else {
            *len = strcspn(v, " \t\r\n");
        }
        return v;
    }
    return NULL;
}

int fs_xyz_comment_value(const char *comment, const char *key, char *out, size_t n)
{
    size_t len;
    const char *v = find_value(comment, key, &len);
    if (!v || len >= n)
        return 0;
    memcpy(out, v, len);
    out[len] = '\0';
    return 1;
}

/* The column layout from Properties=name:type:count:...: the first column of
 * pos:?:3, the column of the rules' integer property, the number of columns. */
static fs_status layout(const char *name, char *val, const fs_xyz_rules *r, int *cpos, int *cprop,
                        int *ncols, fs_error *e)
{
    int col = 0;
    *cpos = *cprop = -1;
    char *save = NULL;
    for (char *tok = strtok_r(val, ":", &save); tok; tok = strtok_r(NULL, ":", &save)) {
        char *type = strtok_r(NULL, ":", &save), *cnt = strtok_r(NULL, ":", &save);
        int64_t k;
        if (!type || !cnt || fs_parse_i64(cnt, 1, 1000, "count", &k, NULL) || col + k > 10000)
            return fs_fail(e, FS_EINVAL,
                           "%s:2: Properties must be name:type:count triples "
                           "with counts in [1, 1000], at %s",
                           name, tok);
        if (!strcmp(tok, "pos") && k == 3 && *cpos < 0)
            *cpos = col;
        for (const char *const *nm = r->int_names; nm && *nm && *cprop < 0; nm++)
            if (!strcmp(tok, *nm) && k == 1 && (type[0] == 'I' || type[0] == 'i'))
                *cprop = col;
        col += (int)k;
    }
    *ncols = col;
    if (*cpos < 0)
        return fs_fail(e, FS_EINVAL, "%s:2: Properties has no pos:R:3 column", name);
    return FS_OK;
}

/* Lattice=, pbc= and Properties= of the comment line. */
static fs_status header(const char *name, const fs_xyz_rules *r, fs_xyz *x, int *cpos, int *cprop,
                        fs_error *e)
{
    char val[1024];
    if (fs_xyz_comment_value(x->comment, "Lattice", val, sizeof val)) {
        double *m = x->cell;
        x->has_cell = sscanf(val, "%lf %lf %lf %lf %lf %lf %lf %lf %lf", &m[0], &m[1], &m[2], &m[3],
                             &m[4], &m[5], &m[6], &m[7], &m[8]) == 9;
    }
    if (fs_xyz_comment_value(x->comment, "pbc", val, sizeof val)) {
        char fl[3];
        x->has_pbc = sscanf(val, " %c %c %c", &fl[0], &fl[1], &fl[2]) == 3;
        for (int a = 0; a < 3 && x->has_pbc; a++) {
            x->pbc[a] = fl[a] == 'T' || fl[a] == 't';
            x->has_pbc = x->pbc[a] || fl[a] == 'F' || fl[a] == 'f';
        }
    }
    *cpos = 1;
    *cprop = -1;
    x->ncols = 4;
    size_t len;
    const char *v = find_value(x->comment, "Properties", &len);
    if (!v)
        return FS_OK;
    char *props = malloc(len + 1);
    if (!props)
        return fs_fail(e, FS_ENOMEM, "out of memory reading %s", name);
    memcpy(props, v, len);
    props[len] = '\0';
    fs_status st = layout(name, props, r, cpos, cprop, &x->ncols, e);
    free(props);
    return st;
}

/* A coordinate: a finite number as fs_parse_f64 reads it, and also one below
 * DBL_MIN in magnitude, which strtod reports as an underflow: the writer's
 * %.17g of a subnormal double is such a number and must read back. */
static int coordinate(const char *tok, double *out)
{
    if (fs_parse_f64(tok, -DBL_MAX, DBL_MAX, "", out, NULL) == FS_OK)
        return 0;
    char *end;
    errno = 0;
    double v = strtod(tok, &end);
    if (errno != ERANGE || end == tok || *end != '\0' || !(fabs(v) < DBL_MIN))
        return -1;
    *out = v;
    return 0;
}

/* The next column of a row at *p, ended by a NUL in the line, and *p past
 * it; NULL when none is left.  strtok_r with the blanks " \t" does the same,
 * with a search for each column that costs more than the numbers' reading. */
static char *next_column(char **p)
{
    char *t = *p;
    while (*t == ' ' || *t == '\t')
        t++;
    if (*t == '\0') {
        *p = t;
        return NULL;
    }
    char *u = t;
    while (*u != ' ' && *u != '\t' && *u != '\0')
        u++;
    if (*u != '\0')
        *u++ = '\0';
    *p = u;
    return t;
}

/* Particle i from its line: the ncols blank-separated columns. */
static fs_status row(const char *name, char *line, uint64_t i, int cpos, int cprop, fs_xyz *x,
                     fs_error *e)
{
    static const char *axis[3] = {"x", "y", "z"};
    unsigned long long ln = (unsigned long long)i + 3;
    char *rest = line, *tok = next_column(&rest);
    int c = 0;
    for (; tok && c < x->ncols; tok = next_column(&rest), c++) {
        if (c >= cpos && c < cpos + 3) {
            if (coordinate(tok, &x->pos[3 * i + (c - cpos)]))
                return fs_fail(e, FS_EINVAL,
                               "%s:%llu: line %llu, particle %llu of %llu: %s "
                               "must be a finite number, got '%.40s'",
                               name, ln, ln, (unsigned long long)i + 1, (unsigned long long)x->n,
                               axis[c - cpos], tok);
        } else if (c == cprop) {
            if (fs_parse_i64(tok, INT64_MIN, INT64_MAX, "", &x->prop[i], NULL))
                return fs_fail(e, FS_EINVAL,
                               "%s:%llu: line %llu, particle %llu of %llu: "
                               "column %d must be an integer, got '%.40s'",
                               name, ln, ln, (unsigned long long)i + 1, (unsigned long long)x->n,
                               c + 1, tok);
        }
    }
    if (c < x->ncols)
        return fs_fail(e, FS_EINVAL,
                       "%s:%llu: line %llu, particle %llu of %llu: expected %d "
                       "columns (species x y z%s), found %d",
                       name, ln, ln, (unsigned long long)i + 1, (unsigned long long)x->n, x->ncols,
                       x->ncols > 4 ? " ..." : "", c);
    return FS_OK;
}

/* After the n-th row only blank lines may follow: anything else means a
 * count that is wrong or a file of several frames, and reading a part of it
 * without a word would load other particles than the file holds. */
static fs_status trailing(FILE *f, const char *name, uint64_t n, char **line, size_t *cap,
                          fs_error *e)
{
    int got;
    for (uint64_t ln = n + 3;; ln++) {
        fs_status st = get_line(f, name, ln, line, cap, &got, e);
        if (st || !got)
            return st;
        if ((*line)[strspn(*line, " \t\r")] != '\0')
            return fs_fail(e, FS_EINVAL,
                           "%s:%llu: line %llu: more lines than the %llu particles "
                           "the header announces (only blank lines may follow them; a file of "
                           "several frames is not read: give one frame)",
                           name, (unsigned long long)ln, (unsigned long long)ln,
                           (unsigned long long)n);
    }
}

static fs_status body(FILE *f, const char *name, const fs_xyz_rules *r, fs_xyz *x, char **line,
                      size_t *cap, fs_error *e)
{
    int cpos, cprop;
    fs_status st = header(name, r, x, &cpos, &cprop, e);
    if (st)
        return st;
    if (x->n > SIZE_MAX / (3 * sizeof(double)) - 1)
        return fs_fail(e, FS_ENOMEM, "out of memory for %llu particles reading %s",
                       (unsigned long long)x->n, name);
    x->pos = malloc((size_t)(x->n + 1) * 3 * sizeof(double));
    if (cprop >= 0)
        x->prop = malloc((size_t)(x->n + 1) * sizeof(int64_t));
    if (!x->pos || (cprop >= 0 && !x->prop))
        return fs_fail(e, FS_ENOMEM, "out of memory for %llu particles reading %s",
                       (unsigned long long)x->n, name);
    for (uint64_t i = 0; i < x->n; i++) {
        int got;
        if ((st = get_line(f, name, i + 3, line, cap, &got, e)))
            return st;
        if (!got)
            return fs_fail(e, FS_EINVAL,
                           "%s:%llu: the file ends after %llu particle lines, "
                           "the header says %llu",
                           name, (unsigned long long)i + 3, (unsigned long long)i,
                           (unsigned long long)x->n);
        if ((st = row(name, *line, i, cpos, cprop, x, e)))
            return st;
    }
    return trailing(f, name, x->n, line, cap, e);
}

fs_status fs_xyz_check_period(const fs_xyz *x, const char *name, int dim, double L, fs_error *e)
{
    for (int a = 0; x->has_cell && a < (dim == 3 ? 2 : 1); a++) {
        double c = x->cell[4 * a]; /* the diagonal: cell[0], cell[4] */
        if ((x->has_pbc && !x->pbc[a]) || !(fabs(c - L) > 1e-9 * L))
            continue;
        return fs_fail(e, FS_EINVAL,
                       "%s:2: Lattice= gives the horizontal period %.17g along %c, but L = %.17g: "
                       "a packing is periodic in its own period (run it with L = %.17g)",
                       name, c, "xy"[a], L, c);
    }
    return FS_OK;
}

fs_status fs_xyz_read(FILE *f, const char *name, const fs_xyz_rules *r, fs_xyz *x, fs_error *e)
{
    memset(x, 0, sizeof *x);
    char *line = NULL;
    size_t cap = 0;
    fs_status st = count_line(f, name, r->nmin, r->nmax, &x->n, &line, &cap, e);
    int got = 0;
    if (!st && !(st = get_line(f, name, 2, &line, &cap, &got, e)) && !got)
        st = fs_fail(e, FS_EINVAL, "%s:2: missing comment line", name);
    if (!st && !(x->comment = strdup(line)))
        st = fs_fail(e, FS_ENOMEM, "out of memory reading %s", name);
    if (!st)
        st = body(f, name, r, x, &line, &cap, e);
    free(line);
    if (st)
        fs_xyz_free(x);
    return st;
}

void fs_xyz_free(fs_xyz *x)
{
    free(x->pos);
    free(x->prop);
    free(x->comment);
    x->pos = NULL;
    x->prop = NULL;
    x->comment = NULL;
}

/* ------------------------------------------------------------- writing */

static char *put_u64(char *p, uint64_t u)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    while (n)
        *p++ = tmp[--n];
    return p;
}

/* v as its shortest round-trip text (fs_fmt_double).  An integer or an integer
 * plus one half below 1e15 in magnitude is exact in a double and its text is
 * its digits, so it takes a shorter path; -0 and everything else go through
 * fs_fmt_double. */
static char *put_num(char *p, double v)
{
    double a = fabs(v);
    if (a < 1e15 && !(v == 0 && signbit(v))) {
        double t = 2 * a;
        uint64_t k2 = (uint64_t)t;
        if ((double)k2 == t) {
            if (v < 0)
                *p++ = '-';
            p = put_u64(p, k2 >> 1);
            if (k2 & 1) {
                *p++ = '.';
                *p++ = '5';
            }
            return p;
        }
    }
    return p + fs_fmt_double(v, p);
}

fs_status fs_xyz_write_begin(fs_xyz_writer *w, FILE *f, const fs_xyz_header *h)
{
    w->f = f;
    w->radius = h->radius;
    w->nint = h->nint > 0 && h->nint <= FS_XYZ_MAX_INT ? h->nint : 0;
    w->used = 0;
    /* The integer columns' declarations, NAME:I:1 each (ASE and OVITO read them). */
    char ints[FS_XYZ_MAX_INT * 72] = "";
    for (int k = 0, u = 0; k < w->nint; k++)
        u += snprintf(ints + u, sizeof ints - (size_t)u, ":%.64s:I:1", h->int_names[k]);
    fprintf(f, "%llu\n", (unsigned long long)h->n);
    fprintf(f,
            "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 %.17g\" Properties=species:S:1:pos:R:3%s%s "
            "pbc=\"%s\"%s%s\n",
            h->cell[0], h->cell[1], h->cell[2], h->radius ? ":radius:R:1" : "", ints,
            h->dim == 3 ? "T T F" : "T F F", h->comment ? " " : "", h->comment ? h->comment : "");
    return ferror(f) ? FS_EIO : FS_OK;
}

fs_status fs_xyz_write_row(fs_xyz_writer *w, double x, double y, double z)
{
    return fs_xyz_write_rowi(w, x, y, z, NULL);
}

fs_status fs_xyz_write_rowi(fs_xyz_writer *w, double x, double y, double z, const int64_t *iv)
{
    /* a row is at most 2 + 3 * 25 + 4 + FS_XYZ_MAX_INT * 21 + 1 bytes */
    if (w->used > sizeof w->buf - 256) {
        if (fwrite(w->buf, 1, w->used, w->f) != w->used)
            return FS_EIO;
        w->used = 0;
    }
    char *p = w->buf + w->used;
    *p++ = 'X';
    *p++ = ' ';
    p = put_num(p, x);
    *p++ = ' ';
    p = put_num(p, y);
    *p++ = ' ';
    p = put_num(p, z);
    if (w->radius) {
        memcpy(p, " 0.5", 4);
        p += 4;
    }
    for (int k = 0; k < w->nint; k++) {
        *p++ = ' ';
        if (!iv) { /* a row without its values: not known */
            *p++ = '-';
            *p++ = '1';
            continue;
        }
        if (iv[k] < 0)
            *p++ = '-';
        p = put_u64(p, iv[k] < 0 ? 0 - (uint64_t)iv[k] : (uint64_t)iv[k]);
    }
    *p++ = '\n';
    w->used = (size_t)(p - w->buf);
    return FS_OK;
}

fs_status fs_xyz_write_end(fs_xyz_writer *w)
{
    if (w->used && fwrite(w->buf, 1, w->used, w->f) != w->used)
        return FS_EIO;
    w->used = 0;
    return ferror(w->f) ? FS_EIO : FS_OK;
}

fs_status fs_xyz_write(FILE *f, const fs_xyz_header *h, const double *pos)
{
    fs_xyz_writer w;
    fs_status st = fs_xyz_write_begin(&w, f, h);
    for (uint64_t i = 0; i < h->n && !st; i++)
        st = fs_xyz_write_row(&w, pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    return st ? st : fs_xyz_write_end(&w);
}

/* The packing's rows through its emitter: what the emit callback needs. */
struct pk_emit {
    fs_xyz_writer w;
    const fs_packing_out *o;
    uint64_t i;
    fs_status st;
};

/* The integer columns of particle i. */
void fs_packing_ints(const fs_packing_out *o, uint64_t i, int64_t *iv)
{
    for (int k = 0; k < o->h.nint; k++)
        iv[k] = o->ints[k] ? (int64_t)o->ints[k][i] : o->fill[k];
}

static void xyz_emit(void *arg, double x, double y, double z)
{
    struct pk_emit *a = arg;
    int64_t iv[FS_XYZ_MAX_INT];
    fs_packing_ints(a->o, a->i++, iv);
    if (!a->st)
        a->st = fs_xyz_write_rowi(&a->w, x, y, z, iv);
}

fs_status fs_xyz_write_packing(FILE *f, const fs_packing_out *o)
{
    struct pk_emit a = {.o = o};
    fs_status st = fs_xyz_write_begin(&a.w, f, &o->h);
    if (st)
        return st;
    o->each(o->ctx, xyz_emit, &a);
    if (!a.st && a.i != o->h.n)
        a.st = FS_EINVAL;
    return a.st ? a.st : fs_xyz_write_end(&a.w);
}

static void pos_each(const void *ctx, fs_xyz_emit *emit, void *arg)
{
    const fs_packing_out *o = ctx;
    const double *pos = o->pos;
    for (uint64_t i = 0; i < o->h.n; i++)
        emit(arg, pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
}

void fs_packing_from_pos(fs_packing_out *o, const double *pos)
{
    o->pos = pos;
    o->each = pos_each;
    o->ctx = o;
}
