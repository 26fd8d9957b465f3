/* sdd.c: the one face of the steepest-descent deposition engine (sdd.h): a
 * sediment of either dimension on (x, y, z), handed to the instance of the
 * core for its dimension (sdd3.c, or sdd2.c on (x, z) pairs); and the
 * parameters and counters both instances share. */
#include "sdd.h"
#include "fs_assert.h"
#include "sdd2.h"
#include "sdd3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct fs_sdd {
    int dim;
    fs_sdd3 *s3;
    fs_sdd2 *s2;
    double *pairs; /* 2D: a cluster as (x, z) pairs, body then out (4 per particle) */
    int pcap;
};

void fs_sdd_params_default(fs_sdd_params *p)
{
    p->eps_c = 1e-8;
    p->eps_open = 1e-6;
    p->eps_g = 1e-12;
    p->dphi = 0.01;
    p->max_events = 1000000;
    p->crawl_window = 2000;
    p->crawl_descent = 0.002;
}

fs_status fs_sdd_params_check(const fs_sdd_params *p, fs_error *e)
{
    if (!(p->eps_c >= 1e-14 && p->eps_c <= 1e-3))
        return fs_fail(e, FS_EINVAL, "eps_c = %g: allowed range [1e-14, 1e-3]", p->eps_c);
    if (!(p->eps_open >= 1e-12 && p->eps_open <= 1e-2))
        return fs_fail(e, FS_EINVAL, "eps_open = %g: allowed range [1e-12, 1e-2]", p->eps_open);
    if (!(p->eps_g >= 0 && p->eps_g <= 1e-3))
        return fs_fail(e, FS_EINVAL, "eps_g = %g: allowed range [0, 1e-3]", p->eps_g);
    if (!(p->dphi >= 1e-6 && p->dphi <= 1))
        return fs_fail(e, FS_EINVAL, "dphi = %g: allowed range [1e-6, 1]", p->dphi);
    if (p->max_events < 1)
        return fs_fail(e, FS_EINVAL, "max_events = %lld: must be >= 1", (long long)p->max_events);
    if (p->crawl_window < 0)
        return fs_fail(e, FS_EINVAL, "crawl_window = %lld: must be >= 0 (0: off)",
                       (long long)p->crawl_window);
    if (!(p->crawl_descent >= 0 && p->crawl_descent <= 1))
        return fs_fail(e, FS_EINVAL, "crawl_descent = %g: allowed range [0, 1]", p->crawl_descent);
    return FS_OK;
}

void fs_sdd_stats_init(fs_sdd_stats *st)
{
    memset(st, 0, sizeof *st);
    st->min_dist = INFINITY;
}
fs_status fs_sdd_create(int dim, double L, size_t capacity, fs_sdd **out, fs_error *e)
{
    *out = NULL;
    if (dim != 2 && dim != 3)
        return fs_fail(e, FS_EINVAL, "dimension %d: must be 2 or 3", dim);
    fs_sdd *s = calloc(1, sizeof *s);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory for the sediment");
    s->dim = dim;
    fs_status rc = dim == 3 ? fs_sdd3_create(L, capacity, &s->s3, e)
                            : fs_sdd2_create(L, capacity, &s->s2, e);
    if (rc) {
        free(s);
        return rc;
    }
    *out = s;
    return FS_OK;
}

void fs_sdd_destroy(fs_sdd *s)
{
    if (!s)
        return;
    fs_sdd3_destroy(s->s3);
    fs_sdd2_destroy(s->s2);
    free(s->pairs);
    free(s);
}

int fs_sdd_dim(const fs_sdd *s) { return s->dim; }

void fs_sdd_clear(fs_sdd *s)
{
    if (s->s3)
        fs_sdd3_clear(s->s3);
    else
        fs_sdd2_clear(s->s2);
}

size_t fs_sdd_count(const fs_sdd *s) { return s->s3 ? fs_sdd3_count(s->s3) : fs_sdd2_count(s->s2); }

double fs_sdd_period(const fs_sdd *s)
{
    return s->s3 ? fs_sdd3_period(s->s3) : fs_sdd2_period(s->s2);
}

void fs_sdd_position(const fs_sdd *s, size_t i, double p[3])
{
    if (s->s3) {
        fs_sdd3_position(s->s3, i, p);
        return;
    }
    double q[2];
    fs_sdd2_position(s->s2, i, q);
    p[0] = q[0];
    p[1] = 0;
    p[2] = q[1];
}

fs_status fs_sdd_add_fixed(fs_sdd *s, const double p[3], fs_error *e)
{
    if (s->s3)
        return fs_sdd3_add_fixed(s->s3, p, e);
    const double q[2] = {p[0], p[2]};
    return fs_sdd2_add_fixed(s->s2, q, e);
}

/* 2D: room for the (x, z) pairs of a cluster of m disks, body and out. */
static fs_status pairs_for(fs_sdd *s, int m, fs_error *e)
{
    if (m <= s->pcap)
        return FS_OK;
    double *p = realloc(s->pairs, 4 * sizeof(double) * (size_t)m);
    if (!p)
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d disks", m);
    s->pairs = p;
    s->pcap = m;
    return FS_OK;
}

static void to_pairs(const double *v, int m, double *pr)
{
    for (int k = 0; k < m; k++) {
        pr[2 * k] = v[3 * k];
        pr[2 * k + 1] = v[3 * k + 2];
    }
}

fs_status fs_sdd_drop(fs_sdd *s, const fs_sdd_params *p, const double *body, int m, double x,
                      double y, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e)
{
    if (s->s3)
        return fs_sdd3_drop(s->s3, p, body, m, x, y, rng, out, st, e);
    fs_status rc = pairs_for(s, m, e);
    if (rc)
        return rc;
    /* (no arithmetic on the pointer before the scratch exists: m < 1 is
     * refused by the instance) */
    double *pb = s->pairs, *po = pb ? pb + 2 * m : NULL;
    to_pairs(body, m, pb);
    rc = fs_sdd2_drop(s->s2, p, pb, m, x, rng, po, st, e);
    if (rc)
        return rc;
    for (int k = 0; k < m; k++) {
        out[3 * k] = po[2 * k];
        out[3 * k + 1] = 0;
        out[3 * k + 2] = po[2 * k + 1];
    }
    return FS_OK;
}

struct fs_sdd_worker {
    fs_sdd3 *v3;
    fs_sdd2 *v2;
    double *pairs; /* 2D: body then out, (x, z) pairs */
    int pcap;
};

fs_status fs_sdd_worker_create(const fs_sdd *s, fs_sdd_worker **out, fs_error *e)
{
    *out = NULL;
    fs_sdd_worker *w = calloc(1, sizeof *w);
    if (!w)
        return fs_fail(e, FS_ENOMEM, "out of memory for a deposition worker");
    fs_status rc = s->s3 ? fs_sdd3_view_create(s->s3, &w->v3, e)
                         : fs_sdd2_view_create(s->s2, &w->v2, e);
    if (rc) {
        free(w);
        return rc;
    }
    *out = w;
    return FS_OK;
}

void fs_sdd_worker_destroy(fs_sdd_worker *w)
{
    if (!w)
        return;
    fs_sdd3_view_destroy(w->v3);
    fs_sdd2_view_destroy(w->v2);
    free(w->pairs);
    free(w);
}

fs_status fs_sdd_worker_settle(fs_sdd_worker *w, const fs_sdd *s, const fs_sdd_params *p,
                               const double *body, int m, double x, double y, fs_rng *rng,
                               double *out, fs_sdd_stats *st, fs_sdd_reads *rd, fs_error *e)
{
    if (s->s3) {
        const double h[2] = {x, y};
        return fs_sdd3_view_settle(w->v3, s->s3, p, body, m, h, rng, out, st, rd, e);
    }
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one disk (got %d)", m);
    if (m > w->pcap) {
        double *pr = realloc(w->pairs, 4 * sizeof(double) * (size_t)m);
        if (!pr)
            return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d disks", m);
        w->pairs = pr;
        w->pcap = m;
    }
    double *pb = w->pairs, *po = pb + 2 * m;
    to_pairs(body, m, pb);
    const double h[1] = {x};
    fs_status rc = fs_sdd2_view_settle(w->v2, s->s2, p, pb, m, h, rng, po, st, rd, e);
    if (rc)
        return rc;
    for (int k = 0; k < m; k++) {
        out[3 * k] = po[2 * k];
        out[3 * k + 1] = 0;
        out[3 * k + 2] = po[2 * k + 1];
    }
    return FS_OK;
}

fs_status fs_sdd_add_cluster(fs_sdd *s, const double *pos, int m, fs_error *e)
{
    if (s->s3)
        return fs_sdd3_add_cluster(s->s3, pos, m, e);
    fs_status rc = pairs_for(s, m, e);
    if (rc)
        return rc;
    to_pairs(pos, m, s->pairs);
    return fs_sdd2_add_cluster(s->s2, s->pairs, m, e);
}

size_t fs_sdd_column(const fs_sdd *s, const double p[3])
{
    if (s->s3)
        return fs_sdd3_column(s->s3, p);
    const double q[2] = {p[0], p[2]};
    return fs_sdd2_column(s->s2, q);
}

size_t fs_sdd_columns(const fs_sdd *s)
{
    return s->s3 ? fs_sdd3_columns(s->s3) : fs_sdd2_columns(s->s2);
}

double fs_sdd_top(const fs_sdd *s) { return s->s3 ? fs_sdd3_top(s->s3) : fs_sdd2_top(s->s2); }

void fs_sdd_share(fs_sdd *s, int on)
{
    if (s->s3)
        fs_sdd3_share(s->s3, on);
    else
        fs_sdd2_share(s->s2, on);
}

void fs_sdd_versions(fs_sdd *s, uint64_t *ver)
{
    if (s->s3)
        fs_sdd3_versions(s->s3, ver);
    else
        fs_sdd2_versions(s->s2, ver);
}

void fs_sdd_retire_tag(fs_sdd *s, uint64_t tag)
{
    if (s->s3)
        fs_sdd3_retire_tag(s->s3, tag);
    else
        fs_sdd2_retire_tag(s->s2, tag);
}

void fs_sdd_worker_limit(fs_sdd_worker *w, size_t n)
{
    if (w->v3)
        fs_sdd3_view_limit(w->v3, n);
    else
        fs_sdd2_view_limit(w->v2, n);
}

void fs_sdd_reclaim(fs_sdd *s, uint64_t safe)
{
    if (s->s3)
        fs_sdd3_reclaim(s->s3, safe);
    else
        fs_sdd2_reclaim(s->s2, safe);
}

fs_status fs_sdd_check_rest(fs_sdd *s, const fs_sdd_params *p, const double *pos, int m,
                            size_t n_below, int *stable, fs_error *e)
{
    if (s->s3)
        return fs_sdd3_check_rest(s->s3, p, pos, m, n_below, stable, e);
    *stable = 0;
    fs_status rc = pairs_for(s, m, e);
    if (rc)
        return rc;
    to_pairs(pos, m, s->pairs);
    return fs_sdd2_check_rest(s->s2, p, s->pairs, m, n_below, stable, e);
}

fs_status fs_sdd_contacts(fs_sdd *s, double eps_c, int *count, fs_error *e)
{
    return s->s3 ? fs_sdd3_contacts(s->s3, eps_c, count, e)
                 : fs_sdd2_contacts(s->s2, eps_c, count, e);
}

fs_status fs_sdd_min_distance(fs_sdd *s, double *dmin, fs_error *e)
{
    return s->s3 ? fs_sdd3_min_distance(s->s3, dmin, e) : fs_sdd2_min_distance(s->s2, dmin, e);
}

void fs_sdd_set_threads(fs_sdd *s, int threads)
{
    if (s->s3)
        fs_sdd3_set_threads(s->s3, threads);
    else
        fs_sdd2_set_threads(s->s2, threads);
}

void fs_sdd_random_rotation(int dim, fs_rng *r, double *body, int m)
{
    if (m == 1) {
        /* a single particle at its centre (a body is centred on its centre
         * of mass) stays there in every rotation: the rotation's numbers are
         * drawn (3 in 3D, 1 in 2D), so that what the generator gives next is
         * unchanged, and nothing is computed */
        FS_ASSERT(body[0] == 0 && body[1] == 0 && body[2] == 0);
        for (int k = 0; k < (dim == 3 ? 3 : 1); k++)
            (void)fs_rng_uniform(r);
        return;
    }
    if (dim == 3) {
        double R[9];
        fs_sdd_haar_rotation(r, R);
        fs_sdd_rotate(R, body, m, body);
        return;
    }
    double R[4];
    fs_sdd2_rotation(r, R);
    for (int k = 0; k < m; k++) {
        double x = body[3 * k], z = body[3 * k + 2];
        body[3 * k] = R[0] * x + R[1] * z;
        body[3 * k + 2] = R[2] * x + R[3] * z;
    }
}
