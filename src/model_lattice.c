/* model_lattice.c: the 2D and 3D lattice models (docs/model.md §2-6, §8) as
 * entries of the model table.  The 2D model is the 3D code with one row of
 * columns (y = 0) and the rotations of the square in the x-z plane.
 */
#include "internal.h"
#include "xyz.h"

#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

typedef struct lat_state {
    fs_params p;
    int dim, threads;
    fs_lat pk;
    fs_frags fr;
    int32_t shift[3]; /* knife offsets of the last cut */
    int32_t *top;
    uint32_t *order, *dep_col, *dep_size;
    int32_t *dep_z;
} lat_state;

static void lat_destroy(void *sp)
{
    lat_state *s = sp;
    if (!s)
        return;
    fs_lat_free(&s->pk);
    fs_frags_free(&s->fr);
    free(s->top);
    free(s->order);
    free(s->dep_col);
    free(s->dep_size);
    free(s->dep_z);
    free(s);
}

/* Everything but the packing itself. */
static fs_status lat_buffers(lat_state *s, fs_error *e)
{
    size_t n = s->pk.n ? s->pk.n : 1;
    s->top = malloc((size_t)s->pk.ncol * sizeof *s->top);
    s->order = malloc(n * sizeof *s->order);
    s->dep_col = malloc(n * sizeof *s->dep_col);
    s->dep_z = malloc(n * sizeof *s->dep_z);
    if (!s->top || !s->order || !s->dep_col || !s->dep_z)
        return fs_fail(e, FS_ENOMEM, "out of memory for %u particles", s->pk.n);
    return FS_OK;
}

static lat_state *lat_new(const fs_params *p, int dim)
{
    lat_state *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->p = *p;
    s->dim = dim;
    s->threads = fs_threads_resolve(p->threads);
    return s;
}

/* ------------------------------------------------------ extended XYZ */

/* A coordinate of a site centre: must be an integer plus one half. */
static int site_of(double v, int32_t *out)
{
    double s = v - 0.5;
    double r = (double)(int64_t)(s < 0 ? s - 0.5 : s + 0.5);
    if (s < -1e9 || s > 2e9 || (s - r) > 1e-6 || (r - s) > 1e-6)
        return -1;
    *out = (int32_t)r;
    return 0;
}

/* Sites from the rows of an extended XYZ file (site centres; in 2D y is
 * ignored), checked here: integer + 1/2, not taller than N + 1024. */
static fs_status lat_sites(const char *path, const fs_xyz *xf, int32_t *x, int32_t *y, int32_t *z,
                           int dim, fs_error *e)
{
    long long n = (long long)xf->n;
    for (long long i = 0; i < n; i++) {
        double a = xf->pos[3 * i], b = xf->pos[3 * i + 1], c = xf->pos[3 * i + 2];
        if (dim == 2)
            b = 0.5; /* the 2D plane: y is ignored */
        if (site_of(a, &x[i]) || site_of(b, &y[i]) || site_of(c, &z[i]))
            return fs_fail(e, FS_EINVAL,
                           "init: %s:%lld: a lattice site centre has coordinates integer + 0.5, "
                           "got (%g, %g, %g)",
                           path, i + 3, a, b, c);
        if (z[i] >= (int32_t)n + FS_HEIGHT_SLACK)
            return fs_fail(e, FS_EINVAL,
                           "init: %s:%lld: height %d above N + 1024 = %lld: a packing of N "
                           "particles is never that tall (the model's packings stay below N)",
                           path, i + 3, z[i], n + FS_HEIGHT_SLACK);
    }
    return FS_OK;
}

/* --init PATH: the packing of an extended XYZ file (as lat_xyz_write writes it,
 * or by hand). */
static fs_status lat_xyz_read(const char *path, int dim, int32_t L, fs_lat *pk, fs_error *e)
{
    fs_error sub;
    FILE *f = fs_init_open(path, e);
    if (!f)
        return FS_EINVAL;
    const fs_xyz_rules rules = {1, 1000000000, NULL};
    fs_xyz xf;
    fs_status st = fs_xyz_read(f, path, &rules, &xf, &sub);
    fclose(f);
    if (st)
        return fs_fail(e, st, "init: %s", sub.msg);
    if ((st = fs_xyz_check_period(&xf, path, dim, (double)L, &sub))) {
        fs_xyz_free(&xf);
        return fs_fail(e, st, "init: %s", sub.msg);
    }
    size_t n = (size_t)xf.n;
    int32_t *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *z = malloc(n * sizeof *z);
    if (!x || !y || !z)
        st = fs_fail(e, FS_ENOMEM, "init: out of memory for %zu particles", n);
    if (!st)
        st = lat_sites(path, &xf, x, y, z, dim, e);
    if (!st)
        st = fs_lat_alloc(pk, dim, L, (uint32_t)n, e);
    if (!st && (st = fs_lat_from_sites(pk, x, y, z, &sub))) {
        fs_lat_free(pk);
        st = fs_fail(e, FS_EINVAL, "init: %s: %s", path, sub.msg);
    }
    fs_xyz_free(&xf);
    free(x);
    free(y);
    free(z);
    return st;
}

/* Site centres (x + 1/2, y + 1/2, z + 1/2), y = 0 in 2D, column by column. */
static void lat_each(const void *ctx, fs_xyz_emit *emit, void *arg)
{
    const fs_lat *pk = ctx;
    for (uint32_t c = 0; c < pk->ncol; c++) {
        double x = (double)(c % (uint32_t)pk->L) + 0.5;
        double y = pk->dim == 3 ? (double)(c / (uint32_t)pk->L) + 0.5 : 0;
        for (uint32_t i = pk->colstart[c]; i < pk->colstart[c + 1]; i++)
            emit(arg, x, y, (double)pk->z[i] + 0.5);
    }
}

/* The packing files of a packing with sorted columns; the cell is as tall
 * as the highest column. */
static fs_status lat_files(const fs_lat *pk, const int32_t *ids, int64_t t, FILE *f, FILE *vtk,
                           const char *comment)
{
    int32_t hmax = 0;
    for (uint32_t c = 0; c < pk->ncol; c++)
        if (pk->colstart[c + 1] > pk->colstart[c] && pk->z[pk->colstart[c + 1] - 1] + 1 > hmax)
            hmax = pk->z[pk->colstart[c + 1] - 1] + 1;
    fs_packing_out o = {.h = {pk->n,
                              pk->dim,
                              {pk->L, pk->ny, hmax > 0 ? hmax : 1},
                              0,
                              comment ? comment : "",
                              0,
                              NULL},
                        .each = lat_each,
                        .ctx = pk};
    return fs_packing_write_run(&o, ids, t, f, vtk);
}

/* The knife offsets of the cut of cycle t. */
static void lat_knife(const lat_state *s, int64_t t, int32_t shift[3])
{
    shift[0] = shift[1] = shift[2] = 0;
    if (s->p.knife_shift) {
        fs_rng r = fs_rng_key(s->p.seed, (uint64_t)t, FS_RNG_KNIFE, 0);
        for (int a = 0; a < 3; a++)
            shift[a] = (int32_t)fs_rng_below(&r, (uint64_t)s->p.ell);
        if (s->dim == 2)
            shift[1] = 0;
    }
}

static fs_status lat_create(const fs_params *p, int dim, void **out, fs_error *e)
{
    lat_state *s = lat_new(p, dim);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    fs_status st;
    if (strcmp(p->init, "dense") == 0 || strcmp(p->init, "needle") == 0) {
        st = fs_lat_alloc(&s->pk, dim, (int32_t)p->L, (uint32_t)p->N, e);
        if (!st) {
            if (p->init[0] == 'd')
                fs_lat_dense(&s->pk);
            else
                fs_lat_needle(&s->pk);
        }
    } else {
        st = lat_xyz_read(p->init, dim, (int32_t)p->L, &s->pk, e);
    }
    if (!st)
        st = lat_buffers(s, e);
    if (st) {
        lat_destroy(s);
        return st;
    }
    s->p.N = s->pk.n; /* from the file for --init PATH */
    *out = s;
    return FS_OK;
}

static fs_status lat_fragment(void *sp, int64_t t, fs_cut *cut, fs_error *e)
{
    lat_state *s = sp;
    int32_t shift[3];
    lat_knife(s, t, shift);
    memcpy(s->shift, shift, sizeof shift);
    int64_t bonds;
    fs_status st = fs_lat_fragment(&s->pk, (int32_t)s->p.ell, shift, s->threads, &s->fr, &bonds, e);
    if (st)
        return st;
    int64_t sumz = fs_lat_sum_heights(&s->pk);
    cut->nfrag = s->fr.nfrag;
    cut->start = s->fr.start;
    cut->h = 2.0 * (double)sumz / (double)s->pk.n + 1.0;
    cut->coordination = 2.0 * (double)bonds / (double)s->pk.n;
    cut->remedies = cut->redrops = cut->freezes = 0;
    cut->par_rounds = cut->par_computed = cut->par_recomputed = 0;
    cut->par_cpu = cut->par_critical = 0;
    return FS_OK;
}

static fs_status lat_sediment(void *sp, int64_t t, fs_error *e)
{
    lat_state *s = sp;
    (void)e;
    fs_lat_sediment(&s->fr, s->dim, (int32_t)s->p.L, s->p.seed, t, s->top, s->order, s->dep_col,
                    s->dep_z);
    fs_lat_from_columns(&s->pk, s->dep_col, s->dep_z, s->threads);
    return FS_OK;
}

/* Mass and occupancy of a packing whose columns need not be sorted: checked
 * on a sorted copy. */
static fs_status lat_verify(const fs_lat *pk, uint32_t n, int threads, fs_error *e)
{
    fs_lat sorted;
    fs_status st = fs_lat_alloc(&sorted, pk->dim, pk->L, pk->n, e);
    if (st)
        return st;
    memcpy(sorted.colstart, pk->colstart, ((size_t)pk->ncol + 1) * sizeof *sorted.colstart);
    memcpy(sorted.z, pk->z, (size_t)pk->n * sizeof *sorted.z);
    fs_lat_sort_columns(&sorted, threads);
    st = fs_lat_check_packing(&sorted, n, e);
    fs_lat_free(&sorted);
    return st;
}

static fs_status lat_dustfree(void *sp, uint32_t mstar, fs_rng *rng, fs_dust_out *o, fs_error *e)
{
    lat_state *s = sp;
    return fs_dustfree_in_place(&s->fr, mstar, rng, o, e);
}

static fs_status lat_check(void *sp, fs_error *e)
{
    lat_state *s = sp;
    fs_status st = lat_verify(&s->pk, (uint32_t)s->p.N, s->threads, e);
    if (st)
        return st;
    if (!s->dep_size) {
        s->dep_size = malloc((size_t)(s->pk.n ? s->pk.n : 1) * sizeof *s->dep_size);
        if (!s->dep_size)
            return fs_fail(e, FS_ENOMEM, "out of memory for the check");
    }
    for (uint32_t r = 0; r < s->fr.nfrag; r++) {
        uint32_t f = s->order[r];
        s->dep_size[r] = s->fr.start[f + 1] - s->fr.start[f];
    }
    return fs_lat_check_support(s->dim, (int32_t)s->p.L, s->pk.n, s->dep_col, s->dep_z, s->dep_size,
                                s->fr.nfrag, e);
}

static fs_status lat_save(void *sp, fs_buf *b)
{
    lat_state *s = sp;
    int32_t head[3] = {s->dim, s->pk.L, (int32_t)s->pk.n};
    /* Exact size up front: a doubling buffer would hold up to twice the packing. */
    fs_status st = fs_buf_reserve(b, b->len + sizeof head + 4 * ((size_t)s->pk.ncol + s->pk.n) + 8);
    if (!st)
        st = fs_buf_put(b, head, sizeof head);
    for (uint32_t c = 0; c < s->pk.ncol && !st; c++) {
        uint32_t m = s->pk.colstart[c + 1] - s->pk.colstart[c];
        st = fs_buf_put(b, &m, sizeof m);
    }
    if (!st)
        st = fs_buf_put(b, s->pk.z, (size_t)s->pk.n * sizeof *s->pk.z);
    return st;
}

/* Column counts and heights of a checkpoint's packing, held to the init
 * reader's rules (lat_sites): 0 <= z < N + 1024, no site occupied twice. */
static fs_status lat_load_sites(lat_state *s, fs_cursor *c, fs_error *e)
{
    uint32_t k = 0;
    s->pk.colstart[0] = 0;
    for (uint32_t col = 0; col < s->pk.ncol; col++) {
        uint32_t m;
        fs_cursor_get(c, &m, sizeof m); /* lat_load bounded the block by the bytes left */
        if (m > s->pk.n - k)
            return fs_fail(e, FS_EINVAL, "column %u holds %u particles, more than N = %u in all",
                           col, m, s->pk.n);
        s->pk.colstart[col + 1] = (k += m);
    }
    if (k != s->pk.n)
        return fs_fail(e, FS_EINVAL, "the columns hold %u particles, N = %u", k, s->pk.n);
    fs_cursor_get(c, s->pk.z, (size_t)k * sizeof *s->pk.z);
    const int64_t zmax = (int64_t)s->pk.n + FS_HEIGHT_SLACK;
    for (uint32_t i = 0; i < k; i++)
        if (s->pk.z[i] < 0 || s->pk.z[i] >= zmax)
            return fs_fail(e, FS_EINVAL,
                           "site %u: height %d outside [0, N + 1024 = %" PRId64
                           "): a packing of N particles is never that tall",
                           i + 1, s->pk.z[i], zmax);
    fs_error sub;
    if (lat_verify(&s->pk, s->pk.n, s->threads, &sub))
        return fs_fail(e, FS_EINVAL, "invalid packing: %s", sub.msg);
    return FS_OK;
}

static fs_status lat_load(const fs_params *p, int dim, fs_cursor *c, void **out, fs_error *e)
{
    int32_t head[3];
    if (fs_cursor_get(c, head, sizeof head) || head[0] != dim || head[1] != p->L)
        return fs_fail(e, FS_EINVAL,
                       "the packing does not match its parameters (%dD, L = %" PRId64 ")", dim,
                       p->L);
    if (head[2] < 1 || head[2] != p->N)
        return fs_fail(e, FS_EINVAL, "the packing holds %d particles, its parameters N = %" PRId64,
                       head[2], p->N);
    /* Sizes from the file: bounded by the bytes that hold them before any allocation. */
    const uint64_t ncol = dim == 3 ? (uint64_t)p->L * (uint64_t)p->L : (uint64_t)p->L;
    const uint64_t need = 4 * (ncol + (uint64_t)head[2]);
    if (c->left < need)
        return fs_fail(e, FS_EINVAL,
                       "the packing block holds %zu bytes, %" PRIu64 " for %" PRIu64
                       " columns and N = %d heights",
                       c->left, need, ncol, head[2]);
    lat_state *s = lat_new(p, dim);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    fs_status st = fs_lat_alloc(&s->pk, dim, head[1], (uint32_t)head[2], e);
    if (!st)
        st = lat_load_sites(s, c, e);
    if (!st)
        st = lat_buffers(s, e);
    if (st) {
        lat_destroy(s);
        return st;
    }
    *out = s;
    return FS_OK;
}

static fs_status lat_write_packing(void *sp, int64_t t, FILE *f, FILE *vtk, const char *comment)
{
    lat_state *s = sp;
    /* Output in canonical (sorted) form; the cycles are over, and sorting
     * twice changes nothing, so a resumed run writes the same bytes. */
    fs_lat_sort_columns(&s->pk, s->threads);
    int32_t *ids = malloc((size_t)(s->pk.n ? s->pk.n : 1) * sizeof *ids);
    if (!ids) {
        errno = ENOMEM;
        return FS_ENOMEM;
    }
    int32_t shift[3];
    lat_knife(s, t, shift);
    fs_lat_fragment_ids(&s->pk, (int32_t)s->p.ell, shift, ids);
    fs_status st = lat_files(&s->pk, ids, t, f, vtk, comment);
    free(ids);
    return st;
}

static void lat_set_threads(void *sp, int threads) { ((lat_state *)sp)->threads = threads; }

static int64_t lat_count(void *sp) { return ((lat_state *)sp)->pk.n; }

static void lat_view(void *sp, fs_model_view *v)
{
    const lat_state *s = sp;
    memset(v, 0, sizeof *v);
    v->lat = &s->pk;
    v->fr = &s->fr;
    for (int a = 0; a < 3; a++)
        v->lat_shift[a] = s->shift[a] % (int32_t)s->p.ell;
}

/* One family for both dimensions: run.c hands create and load the
 * dimension of the entry (info.dim). */
static const fs_model_ops lat_ops = {
    .validate = NULL,
    .create = lat_create,
    .load = lat_load,
    .save = lat_save,
    .fragment = lat_fragment,
    .sediment = lat_sediment,
    .dustfree = lat_dustfree,
    .check = lat_check,
    .write_packing = lat_write_packing,
    .set_threads = lat_set_threads,
    .count = lat_count,
    .view = lat_view,
    .destroy = lat_destroy,
};

const fs_model fs_model_lattice3d = {
    .info =
        {
            .name = "lattice3d",
            .dim = 3,
            .lattice = 1,
            .particle_volume = 1.0,
            .rotation = "one of the 24 proper rotations of the cube, equally likely",
            .settle =
                "falls by whole lattice steps until its first vertical contact (or the ground)",
            .contact = "nearest-neighbour sites (6 in 3D), periodic in x and y",
        },
    .ops = &lat_ops,
};

const fs_model fs_model_lattice2d = {
    .info =
        {
            .name = "lattice2d",
            .dim = 2,
            .lattice = 1,
            .particle_volume = 1.0,
            .rotation = "one of the 4 rotations of the square in the x-z plane, equally likely",
            .settle =
                "falls by whole lattice steps until its first vertical contact (or the ground)",
            .contact = "nearest-neighbour sites (4 in 2D), periodic in x",
        },
    .ops = &lat_ops,
};
