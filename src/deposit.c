/* deposit.c: sequential deposition of K copies of one rigid cluster (deposit.h)
 * on the engine face of sdd.h, the same code for spheres and disks: the keyed
 * streams of every drop, the drop loop, contacts and the packing's statistics. */
#include "deposit.h"
#include "xyz.h"

#include "internal.h"
#include "rng.h"

#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double dp_cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *dp_word(int dim) { return dim == 2 ? "disks" : "spheres"; }

fs_status fs_deposit_check(const fs_deposit_params *p, fs_error *e)
{
    if (p->dim != 2 && p->dim != 3)
        return fs_fail(e, FS_EINVAL, "dimension %d: must be 2 or 3", p->dim);
    if (!p->cluster || p->cluster->m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one particle");
    if (p->count < 1)
        return fs_fail(e, FS_EINVAL, "--count %" PRId64 ": must be >= 1", p->count);
    double rad = fs_sdd_cluster_radius(p->cluster);
    if (!(p->L >= 2 * rad + 1))
        return fs_fail(e, FS_EINVAL,
                       "--L %.17g: a cluster of radius %.6g (--shape %s) needs L >= %.6g so "
                       "that it never touches its own periodic image",
                       p->L, rad, p->shape ? p->shape : "the cluster", 2 * rad + 1);
    if ((double)p->count * p->cluster->m > 2147483647.0)
        return fs_fail(e, FS_EINVAL, "--count %" PRId64 ": K times %d %s exceeds 2^31 - 1",
                       p->count, p->cluster->m, dp_word(p->dim));
    return FS_OK;
}

/* The copies for the batch of sdd.h: copy i draws its rotation and position
 * from its own keyed streams (deposit.h), a function of i alone. */
typedef struct dp_ctx {
    const fs_deposit_params *p;
    fs_deposit_result *r;
} dp_ctx;

static int dp_mass(void *ctx, uint64_t i)
{
    (void)i;
    return ((const dp_ctx *)ctx)->p->cluster->m;
}

static void dp_prepare(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *sr)
{
    const fs_deposit_params *p = ((const dp_ctx *)ctx)->p;
    const int m = p->cluster->m;
    fs_rng pr = fs_rng_key(p->seed, 0, FS_RNG_PLACE, i);
    memcpy(body, p->cluster->xyz, sizeof(double) * 3 * (size_t)m);
    fs_sdd_random_rotation(p->dim, &pr, body, m);
    *x = p->L * fs_rng_uniform(&pr);
    *y = p->dim == 3 ? p->L * fs_rng_uniform(&pr) : 0;
    *sr = fs_rng_key(p->seed, 0, FS_RNG_SETTLE, i);
}

static double *dp_output(void *ctx, uint64_t i)
{
    const dp_ctx *c = ctx;
    return c->r->pos + 3 * (size_t)i * (size_t)c->p->cluster->m;
}

/* Drop the K copies into s, their final centres into pos; the clocks run
 * around this loop alone. */
static fs_status dp_drops(const fs_deposit_params *p, const fs_sdd_params *par, fs_sdd *s,
                          fs_deposit_result *r, fs_error *e)
{
    fs_sdd_stats_init(&r->stats);
    dp_ctx c = {p, r};
    const fs_sdd_batch b = {.count = (uint64_t)p->count,
                            .mass = dp_mass,
                            .prepare = dp_prepare,
                            .output = dp_output,
                            .ctx = &c,
                            .threads = p->threads};
    double t0 = fs_now(), c0 = dp_cpu_now();
    uint64_t failed = 0;
    fs_status st = fs_sdd_drop_batch(s, par, &b, &r->stats, &r->par, &failed, e);
    if (st && e) {
        fs_error inner = *e;
        fs_fail(e, st, "cluster %" PRIu64 ": %s", failed, inner.msg);
    }
    r->seconds = fs_now() - t0;
    r->cpu_seconds = dp_cpu_now() - c0;
    return st;
}

/* h, h0, phi, coordination and the smallest distance of the finished packing. */
static fs_status dp_statistics(const fs_deposit_params *p, double eps_c, fs_sdd *s,
                               fs_deposit_result *r, fs_error *e)
{
    fs_model_info mi;
    fs_status st = fs_model_info_get(p->dim == 3 ? "offlattice3d" : "offlattice2d", &mi, e);
    if (st)
        return st;
    size_t N = r->n;
    int *cnt = malloc(sizeof(int) * N);
    if (!cnt)
        return fs_fail(e, FS_ENOMEM, "out of memory for the contacts of %zu %s", N,
                       dp_word(p->dim));
    st = fs_sdd_contacts(s, eps_c, cnt, e);
    if (!st) {
        double zs = 0, cs = 0;
        for (size_t i = 0; i < N; i++) {
            zs += r->pos[3 * i + 2];
            cs += cnt[i];
        }
        r->h = 2 * zs / (double)N;
        r->h0 = fs_model_h0(&mi, (double)N, p->L);
        r->phi = r->h0 / r->h;
        r->coordination = cs / (double)N;
        r->min_distance = 0;
        st = fs_sdd_min_distance(s, &r->min_distance, e);
    }
    free(cnt);
    return st;
}

fs_status fs_deposit_run(const fs_deposit_params *p, fs_deposit_result *r, fs_error *e)
{
    memset(r, 0, sizeof *r);
    fs_sdd_params par;
    fs_sdd_params_default(&par);
    par.dphi = p->dphi;
    fs_status st = fs_deposit_check(p, e);
    if (!st)
        st = fs_sdd_params_check(&par, e);
    if (st)
        return st;
    int m = p->cluster->m;
    size_t N = (size_t)p->count * (size_t)m;
    fs_sdd *s = NULL;
    r->pos = fs_alloc_filled(sizeof(double) * 3 * N);
    r->n = N;
    if (!r->pos)
        st = fs_fail(e, FS_ENOMEM, "out of memory for %zu %s", N, dp_word(p->dim));
    else /* touch the output before the clock starts: its page faults are not
          * deposition work */
        memset(r->pos, 0, sizeof(double) * 3 * N);
    if (!st) {
        st = fs_sdd_create(p->dim, p->L, N, &s, e);
        if (!st)
            fs_sdd_set_threads(s, fs_threads_resolve(p->threads));
    }
    if (!st)
        st = dp_drops(p, &par, s, r, e);
    if (!st)
        st = dp_statistics(p, par.eps_c, s, r, e);
    fs_sdd_destroy(s);
    if (st)
        fs_deposit_result_free(r);
    return st;
}

void fs_deposit_result_free(fs_deposit_result *r)
{
    if (r) {
        free(r->pos);
        memset(r, 0, sizeof *r);
    }
}

fs_status fs_deposit_write(FILE *f, int vtk, int dim, double L, int m, const fs_deposit_result *r)
{
    double H = 1;
    for (size_t i = 0; i < r->n; i++)
        if (r->pos[3 * i + 2] + 0.5 > H)
            H = r->pos[3 * i + 2] + 0.5;
    static const char *const names[] = {"cluster"};
    fs_packing_out po = {.h = {r->n, dim, {L, dim == 3 ? L : 1, H}, 1, NULL, 1, names}};
    fs_packing_from_pos(&po, r->pos);
    int32_t *cl = malloc((r->n ? r->n : 1) * sizeof *cl);
    if (!cl)
        return FS_ENOMEM;
    for (size_t i = 0; i < r->n; i++)
        cl[i] = (int32_t)(i / (size_t)(m > 0 ? m : 1));
    po.ints[0] = cl;
    fs_status st = vtk ? fs_vtk_write_packing(f, &po) : fs_xyz_write_packing(f, &po);
    free(cl);
    return st;
}
