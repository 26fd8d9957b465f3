/* model_offlattice.c: the off-lattice models (docs/model.md §2-5, §7, §8) as
 * entries of the model table: rigid fragments of spheres (3D) or disks (2D,
 * the x-z plane, y = 0) settled by steepest-descent deposition (docs/model.md §7; the
 * engine, sdd.h, serves both dimensions on (x, y, z)).  One implementation
 * serves both models.
 */
#include "internal.h"
#include "sdd.h"
#include "xyz.h"

#include <errno.h>
#include <float.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>


typedef struct off_state {
    fs_params p;
    int threads;
    fs_off pk;
    fs_frags fr;
    double shift[3]; /* knife offsets of the last cut */
    uint32_t *order;
    double *body, *out; /* one fragment */
    fs_sdd *sed;        /* the sediment being built (empty floor each cycle) */
    int sed_is_packing; /* 1: sed holds exactly the current packing */
    fs_sdd_params sp;
    fs_sdd_stats stats; /* accumulated over the run */
    fs_sdd_pstats par;  /* the parallel deposition, since this process started */
} off_state;

static void off_destroy(void *sp)
{
    off_state *s = sp;
    if (!s)
        return;
    free(s->pk.x);
    free(s->pk.y);
    free(s->pk.z);
    fs_frags_free(&s->fr);
    free(s->order);
    free(s->body);
    free(s->out);
    if (s->sed)
        fs_sdd_destroy(s->sed);
    free(s);
}

static fs_status off_new(const fs_params *p, int dim, uint32_t n, off_state **out, fs_error *e)
{
    off_state *s = calloc(1, sizeof *s);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    s->p = *p;
    s->threads = fs_threads_resolve(p->threads);
    s->pk.dim = dim;
    s->pk.L = (double)p->L;
    s->pk.n = n;
    size_t m = n ? n : 1;
    s->pk.x = malloc(m * sizeof(double));
    s->pk.y = malloc(m * sizeof(double));
    s->pk.z = malloc(m * sizeof(double));
    s->order = malloc(m * sizeof *s->order);
    size_t fmax = (size_t)p->ell * (size_t)p->ell * (size_t)p->ell * 2 + 8;
    s->body = malloc(3 * fmax * sizeof(double));
    s->out = malloc(3 * fmax * sizeof(double));
    fs_sdd_params_default(&s->sp);
    s->sp.eps_c = p->eps_c;
    s->sp.dphi = p->dphi;
    fs_sdd_stats_init(&s->stats);
    fs_status st = FS_OK;
    if (!s->pk.x || !s->pk.y || !s->pk.z || !s->order || !s->body || !s->out)
        st = fs_fail(e, FS_ENOMEM, "out of memory for %u particles", n);
    if (!st)
        st = fs_sdd_create(dim, (double)p->L, n, &s->sed, e);
    if (st) {
        off_destroy(s);
        return st;
    }
    fs_sdd_set_threads(s->sed, s->threads);
    *out = s;
    return FS_OK;
}

/* Copy the sediment (spheres in deposition order) into the packing. */
static void take_sediment(off_state *s)
{
    for (uint32_t i = 0; i < s->pk.n; i++) {
        double q[3];
        fs_sdd_position(s->sed, i, q);
        s->pk.x[i] = q[0];
        s->pk.y[i] = q[1];
        s->pk.z[i] = q[2];
    }
    s->sed_is_packing = 1;
}

static fs_status init_count(const char *path, uint32_t *n, fs_error *e);

/* The dense start's drops: single particles, each from its own streams. */
static int init_mass(void *ctx, uint64_t i)
{
    (void)ctx;
    (void)i;
    return 1;
}

static void init_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *rs)
{
    const off_state *s = ctx;
    fs_rng r = fs_rng_key(s->p.seed, 0, FS_RNG_INIT, i);
    body[0] = body[1] = body[2] = 0;
    *x = fs_rng_uniform(&r) * (double)s->p.L;
    *y = fs_rng_uniform(&r) * (double)s->p.L;
    /* its own index range: (0, SETTLE, f) serves cycle 0's fragments */
    *rs = fs_rng_key(s->p.seed, 0, FS_RNG_INIT, ((uint64_t)1 << 40) + i);
}
static fs_status read_positions(off_state *s, const char *path, fs_error *e);

static fs_status off_create(const fs_params *p, int dim, void **out, fs_error *e)
{
    uint32_t n = (uint32_t)p->N;
    off_state *s;
    fs_status st;
    int is_file = strcmp(p->init, "dense") && strcmp(p->init, "needle");
    if (is_file && (st = init_count(p->init, &n, e)))
        return st; /* the count is the file's: read it first */
    if ((st = off_new(p, dim, n, &s, e)))
        return st;
    if (!strcmp(p->init, "dense")) {
        /* Sequential deposition of single particles (docs/model.md §8). */
        const fs_sdd_batch b = {.count = n,
                                .mass = init_mass,
                                .prepare = init_prepare,
                                .ctx = s,
                                .threads = s->threads};
        st = fs_sdd_drop_batch(s->sed, &s->sp, &b, &s->stats, &s->par, NULL, e);
        if (!st)
            take_sediment(s);
    } else if (!strcmp(p->init, "needle")) {
        for (uint32_t i = 0; i < n; i++) {
            s->pk.x[i] = 0;
            s->pk.y[i] = 0;
            s->pk.z[i] = 0.5 + (double)i;
        }
    } else {
        st = read_positions(s, p->init, e);
    }
    if (st) {
        off_destroy(s);
        return st;
    }
    s->p.N = s->pk.n; /* from the file for --init PATH */
    *out = s;
    return FS_OK;
}

/* Load the sediment with the current packing (for contacts and checks). */
static fs_status fill_sediment(off_state *s, fs_error *e)
{
    if (s->sed_is_packing)
        return FS_OK;
    fs_sdd_clear(s->sed);
    for (uint32_t i = 0; i < s->pk.n; i++) {
        double q[3] = {s->pk.x[i], s->pk.y[i], s->pk.z[i]};
        fs_status st = fs_sdd_add_fixed(s->sed, q, e);
        if (st)
            return st;
    }
    s->sed_is_packing = 1;
    return FS_OK;
}

/* The rule for every packing read from a file (an init file or a
 * checkpoint): no two centres closer than 1 - 1e-9 (cell lists).  Messages
 * start with `what`. */
static fs_status check_overlap(off_state *s, const char *what, fs_error *e)
{
    double dmin;
    fs_error sub;
    if (fill_sediment(s, &sub) || fs_sdd_min_distance(s->sed, &dmin, &sub))
        return fs_fail(e, FS_EINVAL, "%s: %s", what, sub.msg);
    if (dmin < 1 - 1e-9)
        return fs_fail(e, FS_EINVAL, "%s: two spheres overlap (centre distance %.12g < 1)", what,
                       dmin);
    return FS_OK;
}

/* --init PATH, first pass: the number of particles, which sizes the state. */
static fs_status init_count(const char *path, uint32_t *n, fs_error *e)
{
    fs_error sub;
    FILE *f = fs_init_open(path, e);
    if (!f)
        return FS_EINVAL;
    uint64_t cnt;
    fs_status st = fs_xyz_read_count(f, path, 1, 1000000000, &cnt, &sub);
    fclose(f);
    if (st)
        return fs_fail(e, st, "init: %s", sub.msg);
    *n = (uint32_t)cnt;
    return FS_OK;
}

/* The centres of an extended XYZ file, wrapped into the cell [0, L) (y = 0 in
 * 2D); resting on or above the floor, not taller than N + 1024. */
static fs_status place_positions(off_state *s, const char *path, const fs_xyz *xf, fs_error *e)
{
    for (uint32_t i = 0; i < s->pk.n; i++) {
        double a = xf->pos[3 * i], b = xf->pos[3 * i + 1], c = xf->pos[3 * i + 2];
        if (c < 0.5 - 1e-9 || c > (double)s->pk.n + FS_HEIGHT_SLACK)
            return fs_fail(e, FS_EINVAL,
                           "init: %s:%u: a centre must be finite with 1/2 <= z "
                           "<= N + 1024, got (%g, %g, %g)",
                           path, i + 3, a, b, c);
        a = fmod(a, s->pk.L);
        b = fmod(b, s->pk.L);
        a = a < 0 ? a + s->pk.L : a;
        b = b < 0 ? b + s->pk.L : b;
        a = a >= s->pk.L ? a - s->pk.L : a; /* -1e-300 + L rounds to L */
        b = b >= s->pk.L ? b - s->pk.L : b;
        s->pk.x[i] = a;
        s->pk.y[i] = s->pk.dim == 2 ? 0 : b; /* 2D: the x-z plane */
        s->pk.z[i] = c;
    }
    return FS_OK;
}

static fs_status read_positions(off_state *s, const char *path, fs_error *e)
{
    fs_error rd;
    FILE *f = fs_open_regular(path, &rd);
    if (!f)
        return fs_fail(e, FS_EINVAL, "init: %s", rd.msg);
    /* the count of the first pass: the state holds that many particles */
    const fs_xyz_rules rules = {s->pk.n, s->pk.n, NULL};
    fs_xyz xf;
    fs_status st = fs_xyz_read(f, path, &rules, &xf, &rd);
    fclose(f);
    if (st)
        return fs_fail(e, st, "init: %s", rd.msg);
    if ((st = fs_xyz_check_period(&xf, path, s->pk.dim, s->pk.L, &rd))) {
        fs_xyz_free(&xf);
        return fs_fail(e, st, "init: %s", rd.msg);
    }
    st = place_positions(s, path, &xf, e);
    fs_xyz_free(&xf);
    if (st)
        return st;
    char what[FS_PATH_MAX + 16];
    snprintf(what, sizeof what, "init: %s", path);
    return check_overlap(s, what, e);
}

/* The knife offsets of the cut of cycle t. */
static void off_knife(const off_state *s, int64_t t, double shift[3])
{
    shift[0] = shift[1] = shift[2] = 0;
    if (s->p.knife_shift) {
        fs_rng r = fs_rng_key(s->p.seed, (uint64_t)t, FS_RNG_KNIFE, 0);
        for (int a = 0; a < 3; a++)
            shift[a] = fs_rng_uniform(&r) * (double)s->p.ell;
    }
}

static fs_status off_fragment(void *sp, int64_t t, fs_cut *cut, fs_error *e)
{
    off_state *s = sp;
    off_knife(s, t, s->shift);
    fs_status st = fs_off_fragment(&s->pk, (double)s->p.ell, s->shift, s->p.eps_c, s->threads,
                                   &s->fr, e);
    if (st || (st = fill_sediment(s, e)))
        return st;
    int *cnt = malloc((size_t)(s->pk.n ? s->pk.n : 1) * sizeof *cnt);
    if (!cnt)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    if ((st = fs_sdd_contacts(s->sed, s->p.eps_c, cnt, e))) {
        free(cnt);
        return st;
    }
    int64_t contacts = 0;
    double sumz = 0;
    for (uint32_t i = 0; i < s->pk.n; i++) {
        contacts += cnt[i];
        sumz += s->pk.z[i];
    }
    free(cnt);
    cut->nfrag = s->fr.nfrag;
    cut->start = s->fr.start;
    cut->h = 2.0 * sumz / (double)s->pk.n;
    cut->coordination = (double)contacts / (double)s->pk.n; /* each contact counted twice */
    cut->remedies = s->stats.frustrated_steps + s->stats.tilts + s->stats.stalls +
                    s->stats.redrops + s->stats.freezes;
    cut->redrops = s->stats.redrops;
    cut->freezes = s->stats.freezes;
    cut->par_rounds = s->par.rounds;
    cut->par_computed = s->par.computed;
    cut->par_recomputed = s->par.recomputed;
    cut->par_cpu = s->par.cpu_seconds;
    cut->par_critical = s->par.critical_seconds;
    return FS_OK;
}

/* One cycle's drops, for the batch of sdd.h: cluster i is fragment order[i]. */
typedef struct off_drops {
    const off_state *s;
    int64_t t;
} off_drops;

static int off_mass(void *ctx, uint64_t i)
{
    const off_state *s = ((const off_drops *)ctx)->s;
    const uint32_t f = s->order[i];
    return (int)(s->fr.start[f + 1] - s->fr.start[f]);
}

void fs_off_drop_body(const fs_off *pk, double ell, const double shift[3], const fs_frags *fr,
                      uint32_t f, uint64_t seed, int64_t cycle, double *body, double *x, double *y,
                      fs_rng *settle)
{
    const uint32_t a = fr->start[f];
    const int m = (int)(fr->start[f + 1] - a);
    double c[3] = {0, 0, 0};
    for (int q = 0; q < m; q++) {
        fs_off_local(pk, ell, shift, fr->member[a + (uint32_t)q], body + 3 * q);
        for (int k = 0; k < 3; k++)
            c[k] += body[3 * q + k];
    }
    for (int k = 0; k < 3; k++)
        c[k] /= m;
    for (int q = 0; q < m; q++)
        for (int k = 0; k < 3; k++)
            body[3 * q + k] -= c[k];
    fs_rng rp = fs_rng_key(seed, (uint64_t)cycle, FS_RNG_PLACE, f);
    fs_sdd_random_rotation(pk->dim, &rp, body, m);
    *x = fs_rng_uniform(&rp) * pk->L;
    *y = pk->dim == 3 ? fs_rng_uniform(&rp) * pk->L : 0;
    *settle = fs_rng_key(seed, (uint64_t)cycle, FS_RNG_SETTLE, f);
}

/* Fragment order[i], as fs_off_drop_body gives it (keyed by its canonical
 * number: independent of the order in which the drops are computed). */
static void off_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *rs)
{
    const off_drops *od = ctx;
    const off_state *s = od->s;
    fs_off_drop_body(&s->pk, (double)s->p.ell, s->shift, &s->fr, s->order[i], s->p.seed, od->t,
                     body, x, y, rs);
}

static fs_status off_sediment(void *sp, int64_t t, fs_error *e)
{
    off_state *s = sp;
    const uint32_t nf = s->fr.nfrag;
    fs_frag_drop_order(s->p.seed, t, nf, s->order);
    fs_sdd_clear(s->sed);
    s->sed_is_packing = 0;
    off_drops od = {s, t};
    const fs_sdd_batch b = {
        .count = nf, .mass = off_mass, .prepare = off_prepare, .ctx = &od, .threads = s->threads};
    fs_status st = fs_sdd_drop_batch(s->sed, &s->sp, &b, &s->stats, &s->par, NULL, e);
    if (st)
        return st;
    take_sediment(s);
    return FS_OK;
}

static fs_status off_dustfree(void *sp, uint32_t mstar, fs_rng *rng, fs_dust_out *o, fs_error *e)
{
    off_state *s = sp;
    return fs_dustfree_in_place(&s->fr, mstar, rng, o, e);
}

static fs_status off_check(void *sp, fs_error *e)
{
    off_state *s = sp;
    if (fs_sdd_count(s->sed) != s->pk.n || s->pk.n != (uint32_t)s->p.N)
        return fs_fail(e, FS_ECHECK, "mass not conserved: %zu particles, expected %lld",
                       fs_sdd_count(s->sed), (long long)s->p.N);
    double dmin;
    fs_status st = fs_sdd_min_distance(s->sed, &dmin, e);
    if (st)
        return st;
    if (dmin < 1 - 1e-9)
        return fs_fail(e, FS_ECHECK, "overlap: two particles at centre distance %.12g < 1 - 1e-9",
                       dmin);
    /* Every fragment at rest (docs/model.md §7.4) on the spheres dropped before it. */
    uint32_t at = 0;
    for (uint32_t r = 0; r < s->fr.nfrag; r++) {
        const uint32_t f = s->order[r];
        const int m = (int)(s->fr.start[f + 1] - s->fr.start[f]);
        for (int q = 0; q < m; q++) {
            s->body[3 * q] = s->pk.x[at + (uint32_t)q];
            s->body[3 * q + 1] = s->pk.y[at + (uint32_t)q];
            s->body[3 * q + 2] = s->pk.z[at + (uint32_t)q];
        }
        int stable = 0;
        if ((st = fs_sdd_check_rest(s->sed, &s->sp, s->body, m, at, &stable, e)))
            return st;
        if (!stable)
            return fs_fail(e, FS_ECHECK,
                           "fragment dropped %u-th (mass %d) is not at rest: a descending "
                           "motion is admissible",
                           r + 1, m);
        at += (uint32_t)m;
    }
    return FS_OK;
}

static fs_status off_save(void *sp, fs_buf *b)
{
    off_state *s = sp;
    uint32_t head[2] = {(uint32_t)s->pk.dim, s->pk.n};
    size_t n = s->pk.n;
    fs_status st = fs_buf_reserve(b, b->len + sizeof head + 3 * n * sizeof(double) +
                                         sizeof s->stats + 8);
    if (!st)
        st = fs_buf_put(b, head, sizeof head);
    if (!st)
        st = fs_buf_put(b, s->pk.x, n * sizeof(double));
    if (!st)
        st = fs_buf_put(b, s->pk.y, n * sizeof(double));
    if (!st)
        st = fs_buf_put(b, s->pk.z, n * sizeof(double));
    if (!st)
        st = fs_buf_put(b, &s->stats, sizeof s->stats);
    return st;
}

/* The settling counters of a checkpoint: whole counts below 2^53 (so that
 * the sums of a cut's remedies and of the cycles to come cannot overflow),
 * distances that are numbers.  NULL: all fine; else the field at fault. */
static const char *stats_fault(const fs_sdd_stats *t)
{
    _Static_assert(sizeof(fs_sdd_stats) == 14 * 8, "a new field of fs_sdd_stats: check it here");
    const struct {
        const char *name;
        int64_t v;
    } k[] = {
        {"drops", t->drops},     {"events", t->events}, {"falls", t->falls},
        {"rolls1", t->rolls1},   {"rolls2", t->rolls2}, {"frustrated_steps", t->frustrated_steps},
        {"tilts", t->tilts},     {"stalls", t->stalls}, {"redrops", t->redrops},
        {"freezes", t->freezes}, {"crawls", t->crawls}, {"ground", t->ground}};
    for (size_t i = 0; i < sizeof k / sizeof *k; i++)
        if (k[i].v < 0 || k[i].v >= (int64_t)1 << 53)
            return k[i].name;
    if (!(t->max_rise >= 0 && t->max_rise <= DBL_MAX))
        return "max_rise";
    if (!(t->min_dist >= 0)) /* +inf before the first event */
        return "min_dist";
    return NULL;
}

/* Positions and counters of a checkpoint's packing, held to the init
 * reader's rules (place_positions, read_positions): in the cell, on or above
 * the floor, not taller than N + 1024, no overlap. */
static fs_status off_load_positions(off_state *s, fs_cursor *c, fs_error *e)
{
    const size_t n = s->pk.n;
    fs_cursor_get(c, s->pk.x, n * sizeof(double)); /* off_load bounded the bytes */
    fs_cursor_get(c, s->pk.y, n * sizeof(double));
    fs_cursor_get(c, s->pk.z, n * sizeof(double));
    fs_cursor_get(c, &s->stats, sizeof s->stats);
    const char *bad = stats_fault(&s->stats);
    if (bad)
        return fs_fail(e, FS_EINVAL, "settling counter %s out of range", bad);
    for (size_t i = 0; i < n; i++)
        if (!(s->pk.x[i] >= 0 && s->pk.x[i] < s->pk.L && s->pk.y[i] >= 0 &&
              (s->pk.dim == 2 ? s->pk.y[i] == 0 : s->pk.y[i] < s->pk.L) &&
              s->pk.z[i] >= 0.5 - 1e-9 && s->pk.z[i] <= (double)n + FS_HEIGHT_SLACK))
            return fs_fail(e, FS_EINVAL, "particle %zu at (%g, %g, %g) is outside the cell", i + 1,
                           s->pk.x[i], s->pk.y[i], s->pk.z[i]);
    return check_overlap(s, "the packing", e);
}

static fs_status off_load(const fs_params *p, int dim, fs_cursor *c, void **out, fs_error *e)
{
    uint32_t head[2];
    if (fs_cursor_get(c, head, sizeof head) || head[0] != (uint32_t)dim)
        return fs_fail(e, FS_EINVAL, "the packing does not match its parameters (%dD)", dim);
    if (head[1] < 1 || head[1] != (uint64_t)p->N)
        return fs_fail(e, FS_EINVAL, "the packing holds %u particles, its parameters N = %" PRId64,
                       head[1], p->N);
    /* A size from the file: bounded by the bytes that hold the data before
     * anything of that size is allocated. */
    const uint64_t need = 24 * (uint64_t)head[1] + sizeof(fs_sdd_stats);
    if (c->left < need)
        return fs_fail(e, FS_EINVAL,
                       "the packing block holds %zu bytes, %" PRIu64 " for N = %u particles",
                       c->left, need, head[1]);
    off_state *s;
    fs_status st = off_new(p, dim, head[1], &s, e);
    if (!st && (st = off_load_positions(s, c, e)))
        off_destroy(s); /* the message is written: it may read the packing */
    if (st)
        return st;
    *out = s;
    return FS_OK;
}

static void off_each(const void *ctx, fs_xyz_emit *emit, void *arg)
{
    const fs_off *pk = ctx;
    for (uint32_t i = 0; i < pk->n; i++)
        emit(arg, pk->x[i], pk->y[i], pk->z[i]);
}

/* The fragment ids of the cut of cycle t, cut afresh (the last cut's list may
 * have been replaced by its dust-free set). */
static fs_status off_ids(off_state *s, int64_t t, int32_t *ids)
{
    double shift[3];
    off_knife(s, t, shift);
    fs_frags fr = {0};
    fs_error e;
    fs_status st = fs_off_fragment(&s->pk, (double)s->p.ell, shift, s->p.eps_c, s->threads, &fr,
                                   &e);
    if (!st)
        st = fs_frags_ids(&fr, s->pk.n, ids, &e);
    fs_frags_free(&fr);
    return st;
}

static fs_status off_write_packing(void *sp, int64_t t, FILE *f, FILE *vtk, const char *comment)
{
    off_state *s = sp;
    double hmax = 1;
    for (uint32_t i = 0; i < s->pk.n; i++)
        if (s->pk.z[i] + 0.5 > hmax)
            hmax = s->pk.z[i] + 0.5;
    fs_packing_out o = {.h = {s->pk.n,
                              s->pk.dim,
                              {s->pk.L, s->pk.dim == 3 ? s->pk.L : 1.0, ceil(hmax)},
                              1,
                              comment ? comment : "",
                              0,
                              NULL},
                        .each = off_each,
                        .ctx = &s->pk};
    int32_t *ids = malloc((size_t)(s->pk.n ? s->pk.n : 1) * sizeof *ids);
    fs_status st = ids ? off_ids(s, t, ids) : FS_ENOMEM;
    if (!st)
        st = fs_packing_write_run(&o, ids, t, f, vtk);
    if (st == FS_ENOMEM)
        errno = ENOMEM;
    free(ids);
    return st;
}

static void off_set_threads(void *sp, int threads)
{
    off_state *s = sp;
    s->threads = threads;
    fs_sdd_set_threads(s->sed, threads);
}

static int64_t off_count(void *sp) { return ((off_state *)sp)->pk.n; }

static void off_view(void *sp, fs_model_view *v)
{
    const off_state *s = sp;
    memset(v, 0, sizeof *v);
    v->off = &s->pk;
    v->fr = &s->fr;
}

static fs_status off_validate(const fs_params *p, fs_error *e)
{
    if (p->L < 2 * p->ell)
        return fs_fail(e, FS_EINVAL,
                       "L must be at least 2 ell for an off-lattice model (a fragment as wide "
                       "as the cell would meet its own periodic image), got L = %lld, ell = %lld",
                       (long long)p->L, (long long)p->ell);
    if (p->ell > 64)
        return fs_fail(e, FS_EINVAL, "ell must be in [1, 64] for an off-lattice model, got %lld",
                       (long long)p->ell);
    return FS_OK;
}

/* One family for both dimensions: run.c hands create and load the
 * dimension of the entry (info.dim). */
static const fs_model_ops off_ops = {
    .validate = off_validate,
    .create = off_create,
    .load = off_load,
    .save = off_save,
    .fragment = off_fragment,
    .sediment = off_sediment,
    .dustfree = off_dustfree,
    .check = off_check,
    .write_packing = off_write_packing,
    .set_threads = off_set_threads,
    .count = off_count,
    .view = off_view,
    .destroy = off_destroy,
};

const fs_model fs_model_offlattice3d = {
    .info =
        {
            .name = "offlattice3d",
            .dim = 3,
            .lattice = 0,
            .particle_volume = 0.52359877559829887, /* pi/6 */
            .rotation = "Haar-random rotation about the centre of mass",
            .settle = "steepest-descent deposition (docs/model.md §7): falls, rolls on one or two "
                      "supports, "
                      "rests on three or on the ground",
            .contact = "centre distance <= 1 + {eps-c}, periodic in x and y",
        },
    .ops = &off_ops,
};


const fs_model fs_model_offlattice2d = {
    .info =
        {
            .name = "offlattice2d",
            .dim = 2,
            .lattice = 0,
            .particle_volume = 0.78539816339744831, /* pi/4 */
            .rotation = "uniform angle in [0, 2 pi) about the centre of mass (x-z plane)",
            .settle = "steepest-descent deposition of disks (docs/model.md §7, in the x-z plane): "
                      "falls, rolls "
                      "on one disk, rests on two or on the ground",
            .contact = "centre distance <= 1 + {eps-c}, periodic in x",
        },
    .ops = &off_ops,
};
