/* api.c: what a program that links libfragsed reads of a run beyond its rows
 * (include/fragsed.h): the positions of the current packing, the fragments
 * of its last cut as particle indices, the fragment-size histogram, a
 * snapshot file; sequential deposition as an object; and the sizes and
 * version that bindings (python/fragsed) check before they use the structs.
 * Everything here reads the model's state through its view (fs_model_view)
 * and never changes it, so calling any of it between cycles leaves the
 * run's bytes as they were.
 */
#include "deposit.h"
#include "fs_version.h"
#include "run_internal.h"
#include "sdd.h"
#include "xyz.h"

#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

const char *fs_version(void) { return FS_VERSION; }

size_t fs_api_sizeof(const char *type)
{
    static const struct {
        const char *name;
        size_t size;
    } t[] = {{"fs_error", sizeof(fs_error)},
             {"fs_params", sizeof(fs_params)},
             {"fs_row", sizeof(fs_row)},
             {"fs_summary", sizeof(fs_summary)},
             {"fs_model_info", sizeof(fs_model_info)},
             {"fs_resume_opts", sizeof(fs_resume_opts)},
             {"fs_deposition_stats", sizeof(fs_deposition_stats)}};
    for (size_t i = 0; type && i < sizeof t / sizeof *t; i++)
        if (!strcmp(type, t[i].name))
            return t[i].size;
    return 0;
}

fs_params *fs_params_new(void)
{
    fs_params *p = malloc(sizeof *p);
    if (p)
        fs_params_default(p);
    return p;
}

void fs_params_free(fs_params *p) { free(p); }

/* ------------------------------------------------------------- the run */

static fs_model_view view_of(const fs_run *r)
{
    fs_model_view v;
    r->model->ops->view(r->state, &v);
    return v;
}

const char *fs_run_dir(const fs_run *r) { return r->dir; }

const fs_model_info *fs_run_model(const fs_run *r) { return &r->model->info; }

int fs_run_dim(const fs_run *r) { return r->model->info.dim; }

int64_t fs_run_particles(const fs_run *r) { return r->model->ops->count(r->state); }

static int cmp_i32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

/* The heights of a lattice packing with every column sorted (a copy: the
 * run's own columns keep their order, which the next cut depends on). */
static int32_t *lat_sorted_heights(const fs_lat *pk)
{
    int32_t *z = malloc((pk->n ? pk->n : 1) * sizeof *z);
    if (!z)
        return NULL;
    memcpy(z, pk->z, pk->n * sizeof *z);
    for (uint32_t c = 0; c < pk->ncol; c++)
        if (pk->colstart[c + 1] - pk->colstart[c] > 1)
            qsort(z + pk->colstart[c], pk->colstart[c + 1] - pk->colstart[c], sizeof *z, cmp_i32);
    return z;
}

/* Centres as 3 doubles per particle (y = 0 in 2D) in the order of the run's
 * packing.xyz: lattice sites column by column (x fastest), upwards. */
static fs_status centres3(const fs_run *r, double **out, fs_error *e)
{
    fs_model_view v = view_of(r);
    size_t n = (size_t)fs_run_particles(r);
    double *q = malloc((n ? n : 1) * 3 * sizeof *q);
    if (!q)
        return fs_fail(e, FS_ENOMEM, "positions: out of memory for %zu particles", n);
    if (v.off) {
        for (size_t i = 0; i < n; i++) {
            q[3 * i] = v.off->x[i];
            q[3 * i + 1] = v.off->y[i];
            q[3 * i + 2] = v.off->z[i];
        }
        *out = q;
        return FS_OK;
    }
    const fs_lat *pk = v.lat;
    int32_t *z = lat_sorted_heights(pk);
    if (!z) {
        free(q);
        return fs_fail(e, FS_ENOMEM, "positions: out of memory for %zu particles", n);
    }
    for (uint32_t c = 0; c < pk->ncol; c++) {
        double x = (double)(c % (uint32_t)pk->L) + 0.5;
        double y = pk->dim == 3 ? (double)(c / (uint32_t)pk->L) + 0.5 : 0;
        for (uint32_t i = pk->colstart[c]; i < pk->colstart[c + 1]; i++) {
            q[3 * i] = x;
            q[3 * i + 1] = y;
            q[3 * i + 2] = (double)z[i] + 0.5;
        }
    }
    free(z);
    *out = q;
    return FS_OK;
}

fs_status fs_run_positions(const fs_run *r, double *pos, size_t n, fs_error *e)
{
    const size_t np = (size_t)fs_run_particles(r), d = (size_t)fs_run_dim(r);
    if (!pos || n < np * d)
        return fs_fail(
            e, FS_EINVAL,
            "positions: the buffer must hold N x D = %zu x %zu doubles, got room for %zu", np, d,
            pos ? n : 0);
    double *q = NULL;
    fs_status st = centres3(r, &q, e);
    if (st)
        return st;
    for (size_t i = 0; i < np; i++) {
        pos[d * i] = q[3 * i];
        if (d == 3)
            pos[d * i + 1] = q[3 * i + 1];
        pos[d * i + d - 1] = q[3 * i + 2];
    }
    free(q);
    return FS_OK;
}

fs_status fs_run_write_packing(const fs_run *r, const char *path, fs_error *e)
{
    if (!path || !*path || strlen(path) >= FS_PATH_MAX)
        return fs_fail(e, FS_EINVAL, "path must be a file name of 1 to %d characters",
                       FS_PATH_MAX - 1);
    return fs_run_packing_to(r, path, 0, e);
}

size_t fs_run_histogram(const fs_run *r, uint64_t *counts, size_t n)
{
    for (size_t m = 0; counts && m < n; m++)
        counts[m] = m < r->nhist ? r->hist[m] : 0;
    return r->nhist;
}

/* --------------------------------------------------- fragments of the cut */

/* 1 while the run's fragment list is the cut itself (the dust-free variant
 * replaces it from its warm-up on). */
static int frags_are_the_cut(const fs_run *r)
{
    return !r->p.dust_free || r->t < fs_params_dust_warmup(&r->p);
}

int64_t fs_run_fragment_count(const fs_run *r)
{
    return frags_are_the_cut(r) ? (int64_t)view_of(r).fr->nfrag : -1;
}

/* A lattice particle: its box (box column << 32 | slab), its site packed
 * relative to the box corner as the fragmentation packs it (fs_lat_pack),
 * and its index in the order of fs_run_positions. */
typedef struct lat_key {
    uint64_t box;
    uint32_t local, idx;
} lat_key;

static int cmp_key(const void *a, const void *b)
{
    const lat_key *x = a, *y = b;
    if (x->box != y->box)
        return x->box < y->box ? -1 : 1;
    return (x->local > y->local) - (x->local < y->local);
}

static int cmp_local(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = ((const lat_key *)b)->local;
    return (x > y) - (x < y);
}

/* The key of every particle, sorted: the boxes then come in the order of the
 * cut (box columns y-major, then upwards), as do their fragments. */
static lat_key *lat_keys(const fs_run *r, const fs_model_view *v)
{
    const fs_lat *pk = v->lat;
    const int32_t ell = (int32_t)r->p.ell, L = pk->L, nbx = L / ell;
    const int32_t zoff = (ell - v->lat_shift[2]) % ell;
    int32_t *z = lat_sorted_heights(pk);
    lat_key *k = malloc((pk->n ? pk->n : 1) * sizeof *k);
    if (!z || !k) {
        free(z);
        free(k);
        return NULL;
    }
    for (uint32_t c = 0; c < pk->ncol; c++) {
        const int32_t ux = ((int32_t)(c % (uint32_t)L) - v->lat_shift[0] + L) % L;
        const int32_t uy = pk->dim == 3 ? ((int32_t)(c / (uint32_t)L) - v->lat_shift[1] + L) % L
                                        : 0;
        const uint64_t bc = (uint64_t)(ux / ell + nbx * (uy / ell));
        for (uint32_t i = pk->colstart[c]; i < pk->colstart[c + 1]; i++) {
            const uint32_t zz = (uint32_t)(z[i] + zoff);
            k[i].box = bc << 32 | zz / (uint32_t)ell;
            k[i].local = fs_lat_pack((uint32_t)(ux % ell), (uint32_t)(uy % ell),
                                     zz % (uint32_t)ell);
            k[i].idx = i;
        }
    }
    free(z);
    qsort(k, pk->n, sizeof *k, cmp_key);
    return k;
}

/* The members of the lattice fragments (box-local sites) as particle
 * indices: the fragments of a box are consecutive and together hold exactly
 * its particles, so the list is walked box by box. */
static fs_status lat_members(const fs_run *r, const fs_model_view *v, int64_t *member, fs_error *e)
{
    const fs_frags *fr = v->fr;
    const size_t n = v->lat->n;
    lat_key *k = lat_keys(r, v);
    if (!k)
        return fs_fail(e, FS_ENOMEM, "fragments: out of memory for %zu particles", n);
    size_t g0 = 0, g1 = 0, used = 0;
    int bad = 0;
    for (uint32_t f = 0; f < fr->nfrag && !bad; f++) {
        if (used == g1 - g0) { /* the next box */
            for (g0 = g1, used = 0; g1 < n && k[g1].box == k[g0].box;)
                g1++;
        }
        const uint32_t a = fr->start[f], m = fr->start[f + 1] - a;
        used += m;
        bad = g0 >= n || used > g1 - g0;
        for (uint32_t q = 0; q < m && !bad; q++) {
            const lat_key *hit = bsearch(&fr->member[a + q], k + g0, g1 - g0, sizeof *k, cmp_local);
            bad = !hit;
            if (hit)
                member[a + q] = hit->idx;
        }
    }
    free(k);
    if (bad || g1 != n || used != g1 - g0)
        return fs_fail(e, FS_EINVAL, "fragments: the fragment list does not match the packing");
    return FS_OK;
}

fs_status fs_run_fragments(const fs_run *r, int64_t *start, size_t nstart, int64_t *member,
                           size_t nmember, fs_error *e)
{
    if (!frags_are_the_cut(r))
        return fs_fail(e, FS_EINVAL,
                       "fragments: not available in a dust-free run from its warm-up on (cycle "
                       "%" PRId64 "): the variant replaces the cut's fragments",
                       fs_params_dust_warmup(&r->p));
    const fs_model_view v = view_of(r);
    const size_t nf = v.fr->nfrag, n = (size_t)fs_run_particles(r);
    if (!start || nstart < nf + 1)
        return fs_fail(e, FS_EINVAL, "fragments: start must hold nfrag + 1 = %zu values, got %zu",
                       nf + 1, start ? nstart : 0);
    if (!member || nmember < n)
        return fs_fail(e, FS_EINVAL, "fragments: member must hold N = %zu values, got %zu", n,
                       member ? nmember : 0);
    for (size_t f = 0; f <= nf; f++)
        start[f] = v.fr->start[f];
    if (v.lat)
        return lat_members(r, &v, member, e);
    for (size_t i = 0; i < n; i++)
        member[i] = v.fr->member[i];
    return FS_OK;
}

/* -------------------------------------------------- sequential deposition */

struct fs_deposition {
    int dim, m; /* m: particles per cluster */
    double L;
    fs_deposit_result res;
};

static fs_status deposition_check(int dim, int64_t count, double L, double dphi, fs_error *e)
{
    if (dim != 2 && dim != 3)
        return fs_fail(e, FS_EINVAL, "dim must be 2 or 3, got %d", dim);
    if (count < 1 || count > 100000000)
        return fs_fail(e, FS_EINVAL, "count must be in [1, 100000000], got %" PRId64, count);
    if (!(L >= 2 && L <= 100000))
        return fs_fail(e, FS_EINVAL, "L must be in [2, 100000], got %g", L);
    if (!(dphi >= 1e-6 && dphi <= 1))
        return fs_fail(e, FS_EINVAL, "dphi must be in [1e-06, 1] radians, got %g", dphi);
    return FS_OK;
}

fs_status fs_deposition_run(const char *shape, int dim, int64_t count, double L, uint64_t seed,
                            double dphi, fs_deposition **out, fs_error *e)
{
    *out = NULL;
    if (dphi == 0)
        dphi = 0.01;
    if (!shape)
        shape = dim == 2 ? "disk" : "sphere";
    fs_status st = deposition_check(dim, count, L, dphi, e);
    if (st)
        return st;
    fs_sdd_cluster cl;
    st = dim == 2 ? fs_sdd2_cluster_parse(shape, &cl, e) : fs_sdd_cluster_parse(shape, &cl, e);
    if (st)
        return st;
    const fs_deposit_params p = {.dim = dim,
                                 .cluster = &cl,
                                 .shape = shape,
                                 .count = count,
                                 .L = L,
                                 .seed = seed,
                                 .dphi = dphi};
    fs_deposition *d = calloc(1, sizeof *d);
    if (!d)
        st = fs_fail(e, FS_ENOMEM, "out of memory");
    if (!st && !(st = fs_deposit_check(&p, e)))
        st = fs_deposit_run(&p, &d->res, e);
    int m = cl.m;
    fs_sdd_cluster_free(&cl);
    if (st) {
        free(d);
        return st;
    }
    d->dim = dim;
    d->m = m;
    d->L = L;
    *out = d;
    return FS_OK;
}

int64_t fs_deposition_particles(const fs_deposition *d) { return (int64_t)d->res.n; }

int fs_deposition_dim(const fs_deposition *d) { return d->dim; }

fs_status fs_deposition_positions(const fs_deposition *d, double *pos, size_t n, fs_error *e)
{
    const size_t np = d->res.n, dd = (size_t)d->dim;
    if (!pos || n < np * dd)
        return fs_fail(
            e, FS_EINVAL,
            "positions: the buffer must hold N x D = %zu x %zu doubles, got room for %zu", np, dd,
            pos ? n : 0);
    for (size_t i = 0; i < np; i++) {
        pos[dd * i] = d->res.pos[3 * i];
        if (dd == 3)
            pos[dd * i + 1] = d->res.pos[3 * i + 1];
        pos[dd * i + dd - 1] = d->res.pos[3 * i + 2];
    }
    return FS_OK;
}

void fs_deposition_stats_get(const fs_deposition *d, fs_deposition_stats *s)
{
    memset(s, 0, sizeof *s);
    s->n = (int64_t)d->res.n;
    s->h = d->res.h;
    s->h0 = d->res.h0;
    s->phi = d->res.phi;
    s->coordination = d->res.coordination;
    s->min_distance = d->res.min_distance;
    s->events = d->res.stats.events;
    s->redrops = d->res.stats.redrops;
    s->freezes = d->res.stats.freezes;
    s->seconds = d->res.seconds;
}

fs_status fs_deposition_write(const fs_deposition *d, const char *path, fs_error *e)
{
    if (!path || !*path || strlen(path) >= FS_PATH_MAX)
        return fs_fail(e, FS_EINVAL, "path must be a file name of 1 to %d characters",
                       FS_PATH_MAX - 1);
    fs_atomic a;
    fs_status st = fs_atomic_open(&a, path, e);
    if (st)
        return st;
    if ((st = fs_deposit_write(a.f, 0, d->dim, d->L, d->m, &d->res))) {
        int err = st == FS_ENOMEM ? ENOMEM : fs_stream_error(a.f);
        fs_atomic_abort(&a);
        return fs_fail(e, FS_EIO, "cannot write %s: %s", path, strerror(err ? err : EIO));
    }
    return fs_atomic_commit(&a, e);
}

void fs_deposition_destroy(fs_deposition *d)
{
    if (!d)
        return;
    fs_deposit_result_free(&d->res);
    free(d);
}
