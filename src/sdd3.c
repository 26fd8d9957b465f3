/* sdd3.c: the 3D steepest-descent deposition engine of sdd.md.
 *
 * Owns the sediment (fixed spheres and their neighbour columns) and the
 * settling of one rigid cluster: fall M0, roll on one support M1, roll on two
 * supports M2; events E1 (new contact), E2 (ground), E3 (lowest point), E4
 * (level, disconnect); the choice of the steepest admissible motion; and the
 * remedies of section 4 (frustrated steps, tilts, stalls, re-drops, freezes).
 *
 * Why it is exact: the cluster's pose is one unit quaternion and one
 * translation t (its centre of mass); sphere k sits at t + R(q) b_k.  Every
 * geometric quantity is formed from differences (t - q_j) + R b_k, so heights
 * of order 1e6 cost no more than the representation of the stored centres.
 * Contacts are recomputed by proximity (distance <= 1 + eps_c) at every event,
 * so a pair that closes within tolerance is never missed; a new contact is
 * snapped to distance 1 by moving the whole cluster.
 *
 * Admissibility (section 2) uses the cosine test with eps_open; a contact whose
 * cosine lies inside the band |cos| <= eps_open is decided by the second order
 * of the distance along the motion (it opens if the distance has a minimum there
 * that stays above 1 - 5e-11).  This is what makes a support that reached the
 * level of its pivot (E4 level) release the fall, as sdd.md prescribes.
 *
 * Remedies, as implemented:
 *  - frustrated step: the chosen motion B is admissible, and a steeper motion
 *    on a subset of B's supports is blocked only by contacts that B opens or by
 *    contacts of B's supports that are tangential to it: one rotation of dphi on
 *    B (cut short by any event), then choose again;
 *  - tilt: no descending admissible motion, but the centre of mass balances
 *    exactly above a pivot or an M2 axis: a seeded rotation of 1e-7 rad in a
 *    random direction (sense);
 *  - stall: an event moving the centre of mass by < 1e-10 (contacts are always
 *    recomputed by proximity); 20 in a row re-drop the cluster (new random
 *    rotation and position), at most 10 times, then it is frozen;
 *  - freeze: no descent by a diameter in max_events events; a crawl (descent
 *    < crawl_descent over crawl_window events: a chatter of tiny E1 segments
 *    between supports, seen for rods and dimers wedged between four spheres);
 *    or more than SDD_MAXC contacts at once.
 * Neighbour search (section 6): falls scan each column from the top down and
 * stop below the best fall found so far; rolls sweep each sphere's arc in steps
 * of arc length 1, lowest spheres first, and stop at the best event so far.
 */
#include "sdd.h"
#include "sdd_common.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SDD_MAXC 64          /* contacts considered at one event */
#define SDD_MAXG 16          /* support groups used for M2 pairs */
#define SDD_PI 3.14159265358979323846264338327950
#define SDD_TWO_PI 6.283185307179586476925286766559
#define SDD_TILT 1e-7        /* angle of one tilt, radians */
#define SDD_STALL 1e-10      /* an event moving the COM less than this is a stall */
#define SDD_STALL_REDROP 20  /* consecutive stalls that trigger a re-drop */
#define SDD_MAX_REDROPS 10   /* re-drops of one cluster before it is frozen */
#define SDD_ROOT_MIN 1e-9    /* E4 roots closer than this to 0 count as passed */
#define SDD_RISE_SLACK 1e-10 /* uphill slack of the centre of mass (section 5) */

/* ------------------------------------------------------------ sediment */

/* One column of the neighbour grid: its spheres sorted by height, with their
 * horizontal centres beside the heights so that a query touches one place. */
typedef struct sdd_col {
    double *z;
    double *xy;    /* 2 per sphere */
    uint32_t *id;
    uint32_t n, cap;
} sdd_col;

/* A fixed sphere image found by a query. */
typedef struct sdd_nb {
    uint32_t j;
    int sx, sy;
    double q[3];
} sdd_nb;

typedef struct sdd_contact {
    int k;          /* fragment sphere */
    uint32_t j;     /* fixed sphere */
    int sx, sy;     /* its periodic image */
    int grp;        /* support group (fixed image) */
    double q[3];    /* image centre */
} sdd_contact;

typedef struct sdd_group {
    uint32_t j;
    int sx, sy;
    double q[3];
    uint64_t mask;  /* contacts of this group */
} sdd_group;

enum { MO_FALL = 0, MO_ROLL1 = 1, MO_ROLL2 = 2 };

typedef struct sdd_motion {
    int type;
    int ga, gb;       /* support groups (-1 when absent) */
    double u[3];      /* rotation axis (unit) */
    double a[3];      /* a point of the axis (a fixed centre) */
    double g;         /* steepness of the centre of mass */
    int tilt;
} sdd_motion;

struct fs_sdd {
    double L, cs, inv_cs;
    int nc;
    size_t n, cap;
    double *x, *y, *z;
    sdd_col *col;
    double zmax;
    /* scratch */
    sdd_nb *nb;
    size_t nbn, nbcap;
    double *rel, *bw;
    int *ord;
    int mcap;
    uint32_t *pend;   /* per column, arrivals of the drop being fixed */
};

/* The state of the moving cluster during one drop. */
typedef struct sdd_state {
    fs_sdd *s;
    const fs_sdd_params *par;
    int m;
    const double *body;   /* body frame, 3*m */
    double *rel;          /* R b_k, 3*m */
    double qt[4];         /* orientation (w, x, y, z) */
    double t[3];          /* centre of mass */
    size_t nlimit;        /* only fixed spheres with index < nlimit */
    sdd_contact c[SDD_MAXC];
    int ncon;
    int overflow;
    sdd_group g[SDD_MAXC];
    int ng;
    int ground;
    int cls[SDD_MAXC];    /* classification of each contact under the chosen motion */
    fs_rng *rng;
    fs_sdd_stats *st;
    /* the last ball the roll search of a single sphere gathered (s->nb still
     * holds it): the next contact search reuses it when it covers the query */
    double lastc[3], lastr;
    int lastok;
} sdd_state;

void fs_sdd_params_default(fs_sdd_params *p)
{
    p->eps_c = 1e-8;
    p->eps_open = 1e-6;
    p->eps_g = 1e-12;
    p->dphi = 0.01;
    p->max_events = 1000000;
    p->crawl_window = 10000;
    p->crawl_descent = 0.01;
}

fs_status fs_sdd_params_check(const fs_sdd_params *p, fs_error *e)
{
    if (!(p->eps_c >= 1e-14 && p->eps_c <= 1e-3))
        return fs_fail(e, FS_EINVAL, "eps_c = %g: allowed range [1e-14, 1e-3]", p->eps_c);
    if (!(p->eps_open >= 1e-12 && p->eps_open <= 1e-2))
        return fs_fail(e, FS_EINVAL, "eps_open = %g: allowed range [1e-12, 1e-2]",
                       p->eps_open);
    if (!(p->eps_g >= 0 && p->eps_g <= 1e-3))
        return fs_fail(e, FS_EINVAL, "eps_g = %g: allowed range [0, 1e-3]", p->eps_g);
    if (!(p->dphi >= 1e-6 && p->dphi <= 1))
        return fs_fail(e, FS_EINVAL, "dphi = %g: allowed range [1e-6, 1]", p->dphi);
    if (p->max_events < 1)
        return fs_fail(e, FS_EINVAL, "max_events = %lld: must be >= 1",
                       (long long)p->max_events);
    if (p->crawl_window < 0)
        return fs_fail(e, FS_EINVAL, "crawl_window = %lld: must be >= 0 (0: off)",
                       (long long)p->crawl_window);
    if (!(p->crawl_descent >= 0 && p->crawl_descent <= 1))
        return fs_fail(e, FS_EINVAL, "crawl_descent = %g: allowed range [0, 1]",
                       p->crawl_descent);
    return FS_OK;
}

void fs_sdd_stats_init(fs_sdd_stats *st)
{
    memset(st, 0, sizeof *st);
    st->min_dist = INFINITY;
}

fs_status fs_sdd_create(double L, size_t capacity, fs_sdd **out, fs_error *e)
{
    *out = NULL;
    if (!(L >= 2 && L <= 1e6))
        return fs_fail(e, FS_EINVAL, "L = %g: the period must lie in [2, 1e6]", L);
    fs_sdd *s = calloc(1, sizeof *s);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory for the sediment");
    s->L = L;
    s->nc = (int)floor(L);
    if (s->nc > 4096)
        s->nc = 4096;
    s->cs = L / s->nc;
    s->inv_cs = s->nc / L;
    s->col = calloc((size_t)s->nc * (size_t)s->nc, sizeof *s->col);
    if (capacity < 16)
        capacity = 16;
    s->x = malloc(capacity * sizeof(double));
    s->y = malloc(capacity * sizeof(double));
    s->z = malloc(capacity * sizeof(double));
    s->cap = capacity;
    s->nbcap = 256;
    s->nb = malloc(s->nbcap * sizeof *s->nb);
    if (!s->col || !s->x || !s->y || !s->z || !s->nb) {
        fs_sdd_destroy(s);
        return fs_fail(e, FS_ENOMEM, "out of memory for a sediment of %zu spheres", capacity);
    }
    s->zmax = -INFINITY;
    *out = s;
    return FS_OK;
}

void fs_sdd_destroy(fs_sdd *s)
{
    if (!s)
        return;
    if (s->col) {
        for (size_t i = 0; i < (size_t)s->nc * (size_t)s->nc; i++) {
            free(s->col[i].z);
            free(s->col[i].xy);
            free(s->col[i].id);
        }
    }
    free(s->col);
    free(s->x);
    free(s->y);
    free(s->z);
    free(s->nb);
    free(s->rel);
    free(s->bw);
    free(s->ord);
    free(s->pend);
    free(s);
}

void fs_sdd_clear(fs_sdd *s)
{
    for (size_t i = 0; i < (size_t)s->nc * (size_t)s->nc; i++)
        s->col[i].n = 0;
    s->n = 0;
    s->zmax = -INFINITY;
}

size_t fs_sdd_count(const fs_sdd *s) { return s->n; }
double fs_sdd_period(const fs_sdd *s) { return s->L; }

void fs_sdd_position(const fs_sdd *s, size_t i, double p[3])
{
    p[0] = s->x[i];
    p[1] = s->y[i];
    p[2] = s->z[i];
}

static double wrap(double x, double L) { return fs_sdd_wrap(x, L); }

static int wrap_cell(long i, int nc, int *shift) { return fs_sdd_wrap_cell(i, nc, shift); }

static int cell_of(const fs_sdd *s, double x) { return fs_sdd_cell_of(x, s->inv_cs, s->nc); }

fs_status fs_sdd_add_fixed(fs_sdd *s, const double p[3], fs_error *e)
{
    if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]) || p[2] < 0.5 - 1e-9)
        return fs_fail(e, FS_EINVAL, "fixed sphere at (%g, %g, %g): needs finite x, y and "
                       "z >= 1/2", p[0], p[1], p[2]);
    if (s->n >= UINT32_MAX - 1)
        return fs_fail(e, FS_EINVAL, "the sediment holds at most %u spheres", UINT32_MAX - 1);
    if (s->n == s->cap) {
        size_t nc = s->cap * 2;
        double *x = realloc(s->x, nc * sizeof(double));
        if (x)
            s->x = x;
        double *y = realloc(s->y, nc * sizeof(double));
        if (y)
            s->y = y;
        double *z = realloc(s->z, nc * sizeof(double));
        if (z)
            s->z = z;
        if (!x || !y || !z)
            return fs_fail(e, FS_ENOMEM, "out of memory for %zu fixed spheres", nc);
        s->cap = nc;
    }
    double x = wrap(p[0], s->L), y = wrap(p[1], s->L);
    sdd_col *c = &s->col[(size_t)cell_of(s, y) * (size_t)s->nc + (size_t)cell_of(s, x)];
    if (c->n == c->cap) {
        uint32_t nc = c->cap ? 2 * c->cap : 8;
        double *z = realloc(c->z, nc * sizeof(double));
        if (z)
            c->z = z;
        double *xy = realloc(c->xy, 2 * nc * sizeof(double));
        if (xy)
            c->xy = xy;
        uint32_t *id = realloc(c->id, nc * sizeof(uint32_t));
        if (id)
            c->id = id;
        if (!z || !xy || !id)
            return fs_fail(e, FS_ENOMEM, "out of memory for a neighbour column");
        c->cap = nc;
    }
    /* keep the column sorted by height; new spheres usually land on top */
    uint32_t i = c->n;
    while (i > 0 && c->z[i - 1] > p[2]) {
        c->z[i] = c->z[i - 1];
        c->xy[2 * i] = c->xy[2 * i - 2];
        c->xy[2 * i + 1] = c->xy[2 * i - 1];
        c->id[i] = c->id[i - 1];
        i--;
    }
    c->z[i] = p[2];
    c->xy[2 * i] = x;
    c->xy[2 * i + 1] = y;
    c->id[i] = (uint32_t)s->n;
    c->n++;
    s->x[s->n] = x;
    s->y[s->n] = y;
    s->z[s->n] = p[2];
    s->n++;
    if (p[2] > s->zmax)
        s->zmax = p[2];
    return FS_OK;
}

/* First index in the column with z >= v (z > v when strict): sdd_common.h. */
static uint32_t col_search(const sdd_col *c, double v, int strict)
{
    return fs_sdd_zsearch(c->z, c->n, v, strict);
}

static uint32_t col_lower(const sdd_col *c, double v) { return col_search(c, v, 0); }
static uint32_t col_upper(const sdd_col *c, double v) { return col_search(c, v, 1); }

static int nb_grow(fs_sdd *s)
{
    size_t nc = 2 * s->nbcap;
    sdd_nb *nb = realloc(s->nb, nc * sizeof *nb);
    if (!nb)
        return 0;
    s->nb = nb;
    s->nbcap = nc;
    return 1;
}

/* Gather into s->nb the images of the fixed spheres (index < nlimit) whose centre
 * lies within distance r of p: columns within r horizontally, heights by binary
 * search, then the exact ball test. */
static fs_status gather(fs_sdd *s, const double p[3], double r, size_t nlimit)
{
    s->nbn = 0;
    const double px = p[0], py = p[1], pz = p[2], r2 = r * r;
    long iy0 = (long)floor((py - r) * s->inv_cs), iy1 = (long)floor((py + r) * s->inv_cs);
    for (long iy = iy0; iy <= iy1; iy++) {
        double ylo = iy * s->cs, yhi = ylo + s->cs;
        double dy = py < ylo ? ylo - py : (py > yhi ? py - yhi : 0);
        /* the cells of this row that the disc of radius r reaches */
        double hw = sqrt(fmax(r2 - dy * dy, 0));
        long ix0 = (long)floor((px - hw) * s->inv_cs), ix1 = (long)floor((px + hw) * s->inv_cs);
        int sy;
        int cy = wrap_cell(iy, s->nc, &sy);
        double oy = sy * s->L;
        int sx;
        int cx = wrap_cell(ix0, s->nc, &sx);
        for (long ix = ix0; ix <= ix1; ix++, cx++) {
            if (cx == s->nc) {
                cx = 0;
                sx++;
            }
            double ox = sx * s->L;
            const sdd_col *c = &s->col[(size_t)cy * (size_t)s->nc + (size_t)cx];
            if (c->n == 0 || c->z[0] > pz + r || c->z[c->n - 1] < pz - r)
                continue;
            for (uint32_t i = col_lower(c, pz - r); i < c->n && c->z[i] <= pz + r; i++) {
                double qx = c->xy[2 * i] + ox, qy = c->xy[2 * i + 1] + oy, qz = c->z[i];
                double ex = px - qx, ey = py - qy, ez = pz - qz;
                if (ex * ex + ey * ey + ez * ez > r2 || c->id[i] >= nlimit)
                    continue;
                if (s->nbn == s->nbcap && !nb_grow(s))
                    return FS_ENOMEM;
                sdd_nb *nb = &s->nb[s->nbn++];
                nb->j = c->id[i];
                nb->sx = sx;
                nb->sy = sy;
                nb->q[0] = qx;
                nb->q[1] = qy;
                nb->q[2] = qz;
            }
        }
    }
    return FS_OK;
}

/* --------------------------------------------------------- small vectors */

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross(const double a[3], const double b[3], double c[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    c[0] = x;
    c[1] = y;
    c[2] = z;
}

static double norm(const double a[3]) { return sqrt(dot(a, a)); }

static void quat_to_matrix(const double q[4], double R[9])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);
    R[7] = 2 * (y * z + w * x);
    R[8] = 1 - 2 * (x * x + y * y);
}

/* rel_k = R(q) b_k for all k. */
static void update_rel(sdd_state *d)
{
    double R[9];
    quat_to_matrix(d->qt, R);
    fs_sdd_rotate(R, d->body, d->m, d->rel);
}

/* Vector from fixed image q to fragment sphere k. */
static void pair_vec(const sdd_state *d, int k, const double q[3], double v[3])
{
    for (int a = 0; a < 3; a++)
        v[a] = (d->t[a] - q[a]) + d->rel[3 * k + a];
}

/* Smallest theta in [0, 2 pi) with A cos + B sin = C while the left side
 * decreases: sdd_common.h. */
static double down_cross(double A, double B, double C) { return fs_sdd_down_cross(A, B, C); }

/* ------------------------------------------------------------- contacts */

static fs_status find_contacts(sdd_state *d)
{
    fs_sdd *s = d->s;
    double ec = d->par->eps_c, r = 1 + ec;
    d->ncon = 0;
    d->ng = 0;
    d->ground = 0;
    d->overflow = 0;
    for (int k = 0; k < d->m; k++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = d->t[a] + d->rel[3 * k + a];
        if (p[2] <= 0.5 + ec)
            d->ground = 1;
        if (p[2] - r > s->zmax)
            continue;
        int reuse = 0;
        if (d->lastok && d->m == 1) {
            double ex = p[0] - d->lastc[0], ey = p[1] - d->lastc[1], ez = p[2] - d->lastc[2];
            reuse = sqrt(ex * ex + ey * ey + ez * ez) + r <= d->lastr;
        }
        if (!reuse && gather(s, p, r, d->nlimit))
            return FS_ENOMEM;
        for (size_t i = 0; i < s->nbn; i++) {
            double v[3];
            const double *q = s->nb[i].q;
            pair_vec(d, k, q, v);
            double dd = dot(v, v);
            if (dd > r * r)
                continue;
            if (d->st && sqrt(dd) < d->st->min_dist)
                d->st->min_dist = sqrt(dd);
            if (d->ncon == SDD_MAXC) {
                d->overflow = 1;
                continue;
            }
            sdd_contact *c = &d->c[d->ncon];
            c->k = k;
            c->j = s->nb[i].j;
            c->sx = s->nb[i].sx;
            c->sy = s->nb[i].sy;
            memcpy(c->q, q, 3 * sizeof(double));
            int gi;
            for (gi = 0; gi < d->ng; gi++)
                if (d->g[gi].j == c->j && d->g[gi].sx == c->sx && d->g[gi].sy == c->sy)
                    break;
            if (gi == d->ng) {
                d->g[gi].j = c->j;
                d->g[gi].sx = c->sx;
                d->g[gi].sy = c->sy;
                memcpy(d->g[gi].q, q, 3 * sizeof(double));
                d->g[gi].mask = 0;
                d->ng++;
            }
            d->g[gi].mask |= UINT64_C(1) << d->ncon;
            c->grp = gi;
            d->ncon++;
        }
    }
    d->lastok = 0; /* s->nb was overwritten (or consumed) */
    return FS_OK;
}

/* Index of the contact (k, j, sx, sy), or -1. */
static int contact_index(const sdd_state *d, int k, uint32_t j, int sx, int sy)
{
    for (int i = 0; i < d->ncon; i++)
        if (d->c[i].k == k && d->c[i].j == j && d->c[i].sx == sx && d->c[i].sy == sy)
            return i;
    return -1;
}

/* ------------------------------------------------------------ motions */

/* Velocity of sphere k under the motion. */
static void velocity(const sdd_state *d, const sdd_motion *mo, int k, double v[3])
{
    if (mo->type == MO_FALL) {
        v[0] = 0;
        v[1] = 0;
        v[2] = -1;
        return;
    }
    double w[3];
    for (int a = 0; a < 3; a++)
        w[a] = (d->t[a] - mo->a[a]) + d->rel[3 * k + a];
    cross(mo->u, w, v);
}

/* Classify contact c under the motion:  1 opens (first order),  2 opens at second
 * order (tangential), -1 closes, -2 tangential but closes or dips too deep,
 * -3 the sphere does not move. */
static int classify(const sdd_state *d, const sdd_motion *mo, const sdd_contact *c)
{
    double n[3], v[3];
    pair_vec(d, c->k, c->q, n);
    velocity(d, mo, c->k, v);
    double vv = dot(v, v), nn = dot(n, n);
    if (vv < 1e-28)
        return -3;
    double vn = dot(v, n);
    double cs = vn / sqrt(vv * nn);
    if (cs > d->par->eps_open)
        return 1;
    if (cs < -d->par->eps_open)
        return -1;
    /* second order: f(theta) = |n|^2 + 2 vn theta + fpp theta^2 */
    double fpp = vv;
    if (mo->type != MO_FALL) {
        double acc[3];
        cross(mo->u, v, acc);
        fpp += dot(acc, n);
    }
    if (!(fpp > 0))
        return -2;
    if (vn >= 0)
        return 2;
    double fmin = nn - vn * vn / fpp;
    return fmin >= 1 - 1e-10 ? 2 : -2;
}

/* Set up M1 about group gi; returns 0 ok, 1 degenerate (c above the pivot), -1 unusable. */
static int motion_roll1(const sdd_state *d, int gi, sdd_motion *mo)
{
    const double *q = d->g[gi].q;
    double c[3] = {d->t[0] - q[0], d->t[1] - q[1], d->t[2] - q[2]};
    double rho = sqrt(c[0] * c[0] + c[1] * c[1]);
    double cn = norm(c);
    mo->type = MO_ROLL1;
    mo->ga = gi;
    mo->gb = -1;
    mo->tilt = 0;
    memcpy(mo->a, q, 3 * sizeof(double));
    if (!(rho > 1e-11 * cn)) {
        mo->g = 0;
        return c[2] > 0 ? 1 : -1;
    }
    mo->u[0] = -c[1] / rho;
    mo->u[1] = c[0] / rho;
    mo->u[2] = 0;
    mo->g = -rho / cn;
    return 0;
}

/* Set up M2 about groups ga, gb; 0 ok, 1 degenerate (c above the axis), -1 unusable. */
static int motion_roll2(const sdd_state *d, int ga, int gb, sdd_motion *mo)
{
    const double *qa = d->g[ga].q, *qb = d->g[gb].q;
    double u[3] = {qb[0] - qa[0], qb[1] - qa[1], qb[2] - qa[2]};
    double un = norm(u);
    mo->type = MO_ROLL2;
    mo->ga = ga;
    mo->gb = gb;
    mo->tilt = 0;
    mo->g = 0;
    memcpy(mo->a, qa, 3 * sizeof(double));
    if (!(un > 1e-9))
        return -1;
    for (int a = 0; a < 3; a++)
        u[a] /= un;
    double w[3] = {d->t[0] - qa[0], d->t[1] - qa[1], d->t[2] - qa[2]};
    double vc[3];
    cross(u, w, vc);
    double vn = norm(vc);
    if (!(vn > 1e-12))
        return -1;
    if (vc[2] > 0) {
        for (int a = 0; a < 3; a++) {
            u[a] = -u[a];
            vc[a] = -vc[a];
        }
    }
    memcpy(mo->u, u, sizeof u);
    mo->g = vc[2] / vn;
    if (fabs(vc[2]) <= 1e-11 * vn) {
        double wp = dot(w, u);
        double wperp_z = w[2] - wp * u[2];
        return wperp_z > 1e-12 * vn ? 1 : -1;
    }
    return 0;
}

typedef struct sdd_cand {
    sdd_motion mo;
    int adm;
    uint64_t sup;   /* contacts of its support groups */
    uint64_t block; /* contacts that forbid it */
    uint64_t tang;  /* blocking contacts that are tangential (-2) */
} sdd_cand;

static void evaluate(const sdd_state *d, sdd_cand *cd)
{
    cd->sup = 0;
    if (cd->mo.ga >= 0)
        cd->sup |= d->g[cd->mo.ga].mask;
    if (cd->mo.gb >= 0)
        cd->sup |= d->g[cd->mo.gb].mask;
    cd->block = 0;
    cd->tang = 0;
    for (int i = 0; i < d->ncon; i++) {
        uint64_t bit = UINT64_C(1) << i;
        if (cd->sup & bit)
            continue;
        int cl = classify(d, &cd->mo, &d->c[i]);
        if (cl < 0) {
            cd->block |= bit;
            if (cl == -2)
                cd->tang |= bit;
        }
    }
    cd->adm = cd->block == 0;
}

/* Choose the motion (section 2).  Returns 1 with *best set, 0 at rest.
 * *frustrated: a steeper motion on fewer supports waits for an infinitesimal step. */
static int choose(sdd_state *d, sdd_motion *best, int *frustrated, int allow_tilt)
{
    enum { NC = 1 + SDD_MAXG + SDD_MAXG * (SDD_MAXG - 1) / 2 };
    sdd_cand cand[NC];
    int nc = 0;
    int nd = 0;
    sdd_cand deg[NC];
    double eg = d->par->eps_g;
    *frustrated = 0;

    cand[nc].mo.type = MO_FALL;
    cand[nc].mo.ga = cand[nc].mo.gb = -1;
    cand[nc].mo.g = -1;
    cand[nc].mo.tilt = 0;
    nc++;
    int ngu = d->ng < SDD_MAXG ? d->ng : SDD_MAXG;
    for (int a = 0; a < d->ng && a < SDD_MAXG; a++) {
        sdd_motion mo;
        int r = motion_roll1(d, a, &mo);
        if (r == 0 && mo.g < -eg)
            cand[nc++].mo = mo;
        else if (r == 1)
            deg[nd++].mo = mo;
    }
    for (int a = 0; a < ngu; a++)
        for (int b = a + 1; b < ngu; b++) {
            sdd_motion mo;
            int r = motion_roll2(d, a, b, &mo);
            if (r == 0 && mo.g < -eg)
                cand[nc++].mo = mo;
            else if (r == 1)
                deg[nd++].mo = mo;
        }
    int ib = -1;
    for (int i = 0; i < nc; i++) {
        evaluate(d, &cand[i]);
        if (cand[i].adm && (ib < 0 || cand[i].mo.g < cand[ib].mo.g))
            ib = i;
    }
    if (ib < 0) {
        if (!allow_tilt)
            return 0;
        /* a centre of mass balanced exactly above a support: tilt by a seeded angle */
        for (int i = 0; i < nd; i++) {
            sdd_cand *cd = &deg[i];
            if (cd->mo.type == MO_ROLL1) {
                double ph = SDD_TWO_PI * fs_rng_uniform(d->rng);
                cd->mo.u[0] = -sin(ph);
                cd->mo.u[1] = cos(ph);
                cd->mo.u[2] = 0;
            } else if (fs_rng_next(d->rng) >> 63) {
                for (int a = 0; a < 3; a++)
                    cd->mo.u[a] = -cd->mo.u[a];
            }
            cd->mo.tilt = 1;
            evaluate(d, cd);
            if (cd->adm) {
                *best = cd->mo;
                for (int c = 0; c < d->ncon; c++)
                    d->cls[c] = (cd->sup >> c) & 1 ? 0 : classify(d, &cd->mo, &d->c[c]);
                return 1;
            }
        }
        return 0;
    }
    *best = cand[ib].mo;
    uint64_t sb = cand[ib].sup;
    for (int i = 0; i < nc; i++) {
        const sdd_cand *y = &cand[i];
        if (i == ib || y->adm || !(y->mo.g < best->g - 1e-12))
            continue;
        /* its supports must be among the best's (a motion on fewer supports) */
        if (y->mo.ga >= 0 && y->mo.ga != best->ga && y->mo.ga != best->gb)
            continue;
        if (y->mo.gb >= 0 && y->mo.gb != best->ga && y->mo.gb != best->gb)
            continue;
        uint64_t ok = ~sb | (sb & y->tang);
        if ((y->block & ~ok) == 0) {
            *frustrated = 1;
            break;
        }
    }
    for (int c = 0; c < d->ncon; c++)
        d->cls[c] = (sb >> c) & 1 ? 0 : classify(d, best, &d->c[c]);
    return 1;
}

/* -------------------------------------------------------------- motion */

/* Move the whole cluster so that contact pair (k, q) is at distance exactly 1. */
static void snap(sdd_state *d, int k, const double q[3])
{
    double v[3];
    pair_vec(d, k, q, v);
    double dn = norm(v);
    if (!(dn > 0.5))
        return;
    double f = (1 - dn) / dn;
    for (int a = 0; a < 3; a++)
        d->t[a] += f * v[a];
}

/* Fall M0 until E1 or E2.  *on_ground = 1 when the ground stopped it. */
static fs_status do_fall(sdd_state *d, int *on_ground)
{
    fs_sdd *s = d->s;
    double sbest = INFINITY;
    int kb = -1;
    double qb[3] = {0, 0, 0};
    int hit = 0;
    for (int k = 0; k < d->m; k++) {
        double zk = d->t[2] + d->rel[3 * k + 2];
        if (zk - 0.5 < sbest) {
            sbest = zk - 0.5;
            kb = k;
        }
    }
    for (int k = 0; k < d->m; k++) {
        double px = d->t[0] + d->rel[3 * k], py = d->t[1] + d->rel[3 * k + 1];
        double pz = d->t[2] + d->rel[3 * k + 2];
        long ix0 = (long)floor((px - 1) * s->inv_cs), ix1 = (long)floor((px + 1) * s->inv_cs);
        long iy0 = (long)floor((py - 1) * s->inv_cs), iy1 = (long)floor((py + 1) * s->inv_cs);
        for (long iy = iy0; iy <= iy1; iy++) {
            double ylo = iy * s->cs, yhi = ylo + s->cs;
            double ddy = py < ylo ? ylo - py : (py > yhi ? py - yhi : 0);
            int sy;
            int cy = wrap_cell(iy, s->nc, &sy);
            for (long ix = ix0; ix <= ix1; ix++) {
                double xlo = ix * s->cs, xhi = xlo + s->cs;
                double ddx = px < xlo ? xlo - px : (px > xhi ? px - xhi : 0);
                if (ddx * ddx + ddy * ddy >= 1)
                    continue;
                int sx;
                int cx = wrap_cell(ix, s->nc, &sx);
                const sdd_col *c = &s->col[(size_t)cy * (size_t)s->nc + (size_t)cx];
                if (c->n == 0 || c->z[0] >= pz)
                    continue;
                /* scan from the highest sphere below pz downwards, stop below the best */
                for (uint32_t i = col_upper(c, pz); i-- > 0;) {
                    double qz = c->z[i];
                    if (qz < pz - sbest - 1)
                        break;
                    double dx = (d->t[0] - (c->xy[2 * i] + sx * s->L)) + d->rel[3 * k];
                    double dy = (d->t[1] - (c->xy[2 * i + 1] + sy * s->L)) + d->rel[3 * k + 1];
                    double rho2 = dx * dx + dy * dy;
                    if (rho2 >= 1)
                        continue;
                    uint32_t j = c->id[i];
                    if (j >= d->nlimit)
                        continue;
                    double dz = (d->t[2] - qz) + d->rel[3 * k + 2];
                    double sv = dz - sqrt(1 - rho2);
                    if (sv >= sbest)
                        continue;
                    if (d->ncon && contact_index(d, k, j, sx, sy) >= 0)
                        continue;
                    if (sv < 0)
                        sv = 0;
                    sbest = sv;
                    kb = k;
                    hit = 1;
                    qb[0] = c->xy[2 * i] + sx * s->L;
                    qb[1] = c->xy[2 * i + 1] + sy * s->L;
                    qb[2] = qz;
                }
            }
        }
    }
    d->t[2] -= sbest;
    if (hit) {
        /* the ground may still be the earlier one */
        double zmin = INFINITY;
        for (int k = 0; k < d->m; k++) {
            double zk = d->t[2] + d->rel[3 * k + 2];
            if (zk < zmin)
                zmin = zk;
        }
        if (zmin <= 0.5) {
            d->t[2] += 0.5 - zmin;
            *on_ground = 1;
        } else {
            snap(d, kb, qb);
            *on_ground = 0;
        }
    } else {
        *on_ground = 1;
    }
    return FS_OK;
}

/* Rotate the cluster by th about the axis (u through a): quaternion and COM. */
static void rotate_state(sdd_state *d, const double u[3], const double a[3], double th)
{
    double w[3] = {d->t[0] - a[0], d->t[1] - a[1], d->t[2] - a[2]};
    double c = cos(th), sn = sin(th);
    double uw[3];
    cross(u, w, uw);
    double ud = dot(u, w);
    for (int i = 0; i < 3; i++)
        d->t[i] = a[i] + (w[i] * c + uw[i] * sn + u[i] * ud * (1 - c));
    double h = 0.5 * th;
    double dq[4] = {cos(h), u[0] * sin(h), u[1] * sin(h), u[2] * sin(h)};
    const double *q = d->qt;
    double r[4];
    r[0] = dq[0] * q[0] - dq[1] * q[1] - dq[2] * q[2] - dq[3] * q[3];
    r[1] = dq[0] * q[1] + dq[1] * q[0] + dq[2] * q[3] - dq[3] * q[2];
    r[2] = dq[0] * q[2] - dq[1] * q[3] + dq[2] * q[0] + dq[3] * q[1];
    r[3] = dq[0] * q[3] + dq[1] * q[2] - dq[2] * q[1] + dq[3] * q[0];
    double rn = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
    for (int i = 0; i < 4; i++)
        d->qt[i] = r[i] / rn;
    update_rel(d);
}

/* Decomposition of sphere k about the motion's axis: w = p_k - a, wpar, wperp, u x wperp. */
static void decompose(const sdd_state *d, const sdd_motion *mo, int k, double *wpar,
                      double wperp[3], double uw[3])
{
    double w[3];
    for (int a = 0; a < 3; a++)
        w[a] = (d->t[a] - mo->a[a]) + d->rel[3 * k + a];
    *wpar = dot(w, mo->u);
    for (int a = 0; a < 3; a++)
        wperp[a] = w[a] - *wpar * mo->u[a];
    cross(mo->u, wperp, uw);
}

/* Angle at which every support contact of mask is below the height of its pivot
 * (first angle > SDD_ROOT_MIN where this is newly so), or +inf. */
static double level_event(const sdd_state *d, const sdd_motion *mo, uint64_t mask, double cap)
{
    double thl = 0;
    int any_above = 0;
    for (int i = 0; i < d->ncon; i++) {
        if (!((mask >> i) & 1))
            continue;
        const sdd_contact *c = &d->c[i];
        double wpar, wp[3], uw[3];
        decompose(d, mo, c->k, &wpar, wp, uw);
        /* height of p_k above its pivot: (a_z - q_z) + wpar u_z + wp_z cos + uw_z sin */
        double base = (mo->a[2] - c->q[2]) + wpar * mo->u[2];
        double z0 = base + wp[2];
        if (z0 <= 0)
            continue;
        any_above = 1;
        double th = down_cross(wp[2], uw[2], -base);
        if (th > thl)
            thl = th;
    }
    if (!any_above || !(thl > SDD_ROOT_MIN) || thl >= cap)
        return INFINITY;
    /* all of them must be below (or at) the level at thl */
    for (int i = 0; i < d->ncon; i++) {
        if (!((mask >> i) & 1))
            continue;
        const sdd_contact *c = &d->c[i];
        double wpar, wp[3], uw[3];
        decompose(d, mo, c->k, &wpar, wp, uw);
        double base = (mo->a[2] - c->q[2]) + wpar * mo->u[2];
        double z = base + wp[2] * cos(thl) + uw[2] * sin(thl);
        if (z > 1e-9)
            return INFINITY;
    }
    return thl;
}

/* Disconnect (E4) on M2: the angle at which M1 about group gk stops pushing into every
 * contact of group go (opening rate a_z (c'.d') - d'_z (c'.a) > 0). */
static double disconnect_event(const sdd_state *d, const sdd_motion *mo, int gk, int go,
                               double cap)
{
    const double *qk = d->g[gk].q, *qo = d->g[go].q;
    double A[3] = {qo[0] - qk[0], qo[1] - qk[1], qo[2] - qk[2]};
    double cp[3] = {d->t[0] - qk[0], d->t[1] - qk[1], d->t[2] - qk[2]};
    double P = dot(cp, A);
    if (fabs(P) < 1e-14)
        return INFINITY;
    double thd = 0;
    int any = 0;
    for (int i = 0; i < d->ncon; i++) {
        if (!((d->g[go].mask >> i) & 1))
            continue;
        const sdd_contact *c = &d->c[i];
        double dp[3];
        pair_vec(d, c->k, qk, dp);
        double H = A[2] * dot(cp, dp) / P;
        double wpar, wp[3], uw[3];
        decompose(d, mo, c->k, &wpar, wp, uw);
        /* d'_z(theta) = (a_z - qk_z) + wpar u_z + wp_z cos + uw_z sin */
        double base = (mo->a[2] - qk[2]) + wpar * mo->u[2];
        double dz0 = base + wp[2];
        double th;
        if (P > 0) {
            if (dz0 < H)
                continue;
            th = down_cross(wp[2], uw[2], H - base);
        } else {
            if (dz0 > H)
                continue;
            th = down_cross(-wp[2], -uw[2], base - H);
        }
        any = 1;
        if (th > thd)
            thd = th;
    }
    if (!any || !(thd > SDD_ROOT_MIN) || thd >= cap)
        return INFINITY;
    return thd;
}

enum { EV_E1 = 1, EV_E2, EV_E3, EV_E4, EV_CAP };

/* Roll (M1 or M2) until the first event or the angle cap. */
static fs_status do_roll(sdd_state *d, const sdd_motion *mo, double cap, int *event)
{
    fs_sdd *s = d->s;
    d->lastok = 0;
    /* E3: the bottom of the circle of the centre of mass */
    double wc[3] = {d->t[0] - mo->a[0], d->t[1] - mo->a[1], d->t[2] - mo->a[2]};
    double wcp = dot(wc, mo->u);
    double wcperp[3] = {wc[0] - wcp * mo->u[0], wc[1] - wcp * mo->u[1],
                        wc[2] - wcp * mo->u[2]};
    double uwc[3];
    cross(mo->u, wcperp, uwc);
    double thmax = atan2(uwc[2], wcperp[2]) + SDD_PI;
    if (thmax >= SDD_TWO_PI)
        thmax -= SDD_TWO_PI;
    double th = thmax;
    int ev = EV_E3;
    if (cap < th) {
        th = cap;
        ev = EV_CAP;
    }
    int kb = -1;
    double qb[3] = {0, 0, 0};
    /* E2: ground */
    for (int k = 0; k < d->m; k++) {
        double wpar, wp[3], uw[3];
        decompose(d, mo, k, &wpar, wp, uw);
        double zc = mo->a[2] + wpar * mo->u[2];
        if (zc - sqrt(wp[2] * wp[2] + uw[2] * uw[2]) > 0.5)
            continue;
        double t2 = down_cross(wp[2], uw[2], 0.5 - zc);
        if (t2 < th) {
            th = t2;
            ev = EV_E2;
            kb = k;
        }
    }
    /* E4 */
    if (mo->type == MO_ROLL1) {
        double t4 = level_event(d, mo, d->g[mo->ga].mask, th);
        if (t4 < th) {
            th = t4;
            ev = EV_E4;
        }
    } else {
        uint64_t sm = d->g[mo->ga].mask | d->g[mo->gb].mask;
        double t4 = level_event(d, mo, sm, th);
        if (t4 < th) {
            th = t4;
            ev = EV_E4;
        }
        t4 = disconnect_event(d, mo, mo->ga, mo->gb, th);
        if (t4 < th) {
            th = t4;
            ev = EV_E4;
        }
        t4 = disconnect_event(d, mo, mo->gb, mo->ga, th);
        if (t4 < th) {
            th = t4;
            ev = EV_E4;
        }
    }
    /* E1: sweep every sphere's arc in steps, candidates near each step.  Lowest
     * spheres first: they usually meet the sediment first, and every root found
     * shortens the sweeps of the others. */
    int *ord = s->ord;
    for (int k = 0; k < d->m; k++) {
        double zk = d->rel[3 * k + 2];
        int i = k;
        while (i > 0 && d->rel[3 * ord[i - 1] + 2] > zk) {
            ord[i] = ord[i - 1];
            i--;
        }
        ord[i] = k;
    }
    double cth = cos(th), sth = sin(th);
    for (int ik = 0; ik < d->m; ik++) {
        int k = ord[ik];
        double wpar, wp[3], uw[3];
        decompose(d, mo, k, &wpar, wp, uw);
        double r = norm(wp);
        if (!(r > 1e-12))
            continue;
        /* steps of arc length 1: their points lie within 1/2 of the step's midpoint */
        double step = 1.0 / r;
        for (double th0 = 0; th0 < th; th0 += step) {
            double th1 = th0 + step < th ? th0 + step : th;
            double thm = 0.5 * (th0 + th1), half = 0.5 * r * (th1 - th0);
            double cm = cos(thm), sm = sin(thm);
            double pm[3];
            for (int a = 0; a < 3; a++)
                pm[a] = mo->a[a] + (wpar * mo->u[a] + wp[a] * cm + uw[a] * sm);
            double R = 1 + half + 2 * d->par->eps_c;
            if (pm[2] - R > s->zmax)
                continue;
            if (gather(s, pm, R, d->nlimit))
                return FS_ENOMEM;
            memcpy(d->lastc, pm, sizeof pm);
            d->lastr = R;
            d->lastok = 1;
            for (size_t i = 0; i < s->nbn; i++) {
                const sdd_nb *nb = &s->nb[i];
                const sdd_group *ga = &d->g[mo->ga];
                if (nb->j == ga->j && nb->sx == ga->sx && nb->sy == ga->sy)
                    continue;
                if (mo->gb >= 0) {
                    const sdd_group *gb = &d->g[mo->gb];
                    if (nb->j == gb->j && nb->sx == gb->sx && nb->sy == gb->sy)
                        continue;
                }
                int ci = d->ncon ? contact_index(d, k, nb->j, nb->sx, nb->sy) : -1;
                if (ci >= 0 && d->cls[ci] != 1)
                    continue; /* tangential opening: no re-entry within half a turn */
                const double *q = nb->q;
                double b[3];
                for (int a = 0; a < 3; a++)
                    b[a] = (mo->a[a] - q[a]) + wpar * mo->u[a];
                double bb = dot(b, b), rr = r * r;
                /* the circle's closest approach to q: b_par^2 + (|b_perp| - r)^2 */
                double bp = dot(b, mo->u), bq = sqrt(fmax(bb - bp * bp, 0)) - r;
                if (bp * bp + bq * bq > 1 + 1e-9)
                    continue;
                double Ac = 2 * dot(b, wp), Bc = 2 * dot(b, uw), Cc = 1 - bb - rr;
                /* g = |p - q|^2 - 1 = Ac cos + Bc sin - Cc; no root in [0, th] when g >= 0
                 * at both ends and its minimum is not inside (th < pi): skip the
                 * trigonometry */
                double g0 = Ac - Cc, g1 = Ac * cth + Bc * sth - Cc;
                if (g0 >= 0 && g1 >= 0 &&
                    !(-Bc > 0 && Ac * sth - Bc * cth < 0 && sqrt(Ac * Ac + Bc * Bc) + Cc > 0))
                    continue;
                double t1 = down_cross(Ac, Bc, Cc);
                if (t1 < th) {
                    th = t1;
                    cth = cos(th);
                    sth = sin(th);
                    ev = EV_E1;
                    kb = k;
                    memcpy(qb, q, 3 * sizeof(double));
                }
            }
        }
    }
    if (th > 0)
        rotate_state(d, mo->u, mo->a, th);
    if (ev == EV_E1) {
        snap(d, kb, qb);
    } else if (ev == EV_E2) {
        double zk = d->t[2] + d->rel[3 * kb + 2];
        d->t[2] += 0.5 - zk;
    }
    *event = ev;
    return FS_OK;
}

/* ----------------------------------------------------------------- drop */

static fs_status ensure_scratch(fs_sdd *s, int m, fs_error *e)
{
    if (m <= s->mcap)
        return FS_OK;
    double *rel = realloc(s->rel, 3 * sizeof(double) * (size_t)m);
    if (rel)
        s->rel = rel;
    double *bw = realloc(s->bw, 3 * sizeof(double) * (size_t)m);
    if (bw)
        s->bw = bw;
    int *ord = realloc(s->ord, sizeof(int) * (size_t)m);
    if (ord)
        s->ord = ord;
    if (!rel || !bw || !ord)
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d spheres", m);
    s->mcap = m;
    return FS_OK;
}

static fs_status col_reserve(sdd_col *c, uint32_t need, fs_error *e)
{
    if (c->cap >= need)
        return FS_OK;
    uint32_t nc = c->cap ? c->cap : 8;
    while (nc < need)
        nc *= 2;
    double *z = realloc(c->z, nc * sizeof(double));
    if (z)
        c->z = z;
    double *xy = realloc(c->xy, 2 * nc * sizeof(double));
    if (xy)
        c->xy = xy;
    uint32_t *id = realloc(c->id, nc * sizeof(uint32_t));
    if (id)
        c->id = id;
    if (!z || !xy || !id)
        return fs_fail(e, FS_ENOMEM, "out of memory for a neighbour column");
    c->cap = nc;
    return FS_OK;
}

/* Grow the arrays and the columns for the m spheres at pos (x, y in [0, L)). */
static fs_status reserve(fs_sdd *s, const double *pos, int m, fs_error *e)
{
    size_t need = s->n + (size_t)m;
    if (need > s->cap) {
        size_t nc = s->cap;
        while (nc < need)
            nc *= 2;
        double *x = realloc(s->x, nc * sizeof(double));
        if (x)
            s->x = x;
        double *y = realloc(s->y, nc * sizeof(double));
        if (y)
            s->y = y;
        double *z = realloc(s->z, nc * sizeof(double));
        if (z)
            s->z = z;
        if (!x || !y || !z)
            return fs_fail(e, FS_ENOMEM, "out of memory for %zu fixed spheres", nc);
        s->cap = nc;
    }
    /* count the arrivals per column, then grow each column once */
    if (!s->pend) {
        s->pend = calloc((size_t)s->nc * (size_t)s->nc, sizeof(uint32_t));
        if (!s->pend)
            return fs_fail(e, FS_ENOMEM, "out of memory for the neighbour grid");
    }
    for (int k = 0; k < m; k++)
        s->pend[(size_t)cell_of(s, pos[3 * k + 1]) * (size_t)s->nc + (size_t)cell_of(s, pos[3 * k])]++;
    fs_status rc = FS_OK;
    for (int k = 0; k < m; k++) {
        size_t ci = (size_t)cell_of(s, pos[3 * k + 1]) * (size_t)s->nc + (size_t)cell_of(s, pos[3 * k]);
        if (s->pend[ci] == 0)
            continue;
        if (!rc)
            rc = col_reserve(&s->col[ci], s->col[ci].n + s->pend[ci], e);
        s->pend[ci] = 0;
    }
    return rc;
}

static void place(sdd_state *d, double x, double y)
{
    const fs_sdd *s = d->s;
    d->qt[0] = 1;
    d->qt[1] = d->qt[2] = d->qt[3] = 0;
    update_rel(d);
    double bmin = INFINITY;
    for (int k = 0; k < d->m; k++)
        if (d->rel[3 * k + 2] < bmin)
            bmin = d->rel[3 * k + 2];
    double top = s->n ? s->zmax : 0.5;
    if (top < 0.5)
        top = 0.5;
    d->t[0] = x;
    d->t[1] = y;
    d->t[2] = top + 1.5 - bmin;
}

fs_status fs_sdd_drop(fs_sdd *s, const fs_sdd_params *p, const double *body, int m,
                      double x, double y, fs_rng *rng, double *out, fs_sdd_stats *st,
                      fs_error *e)
{
    fs_sdd_stats local;
    if (!st) {
        fs_sdd_stats_init(&local);
        st = &local;
    }
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one sphere (got %d)", m);
    fs_status pc = fs_sdd_params_check(p, e);
    if (pc)
        return pc;
    if (!isfinite(x) || !isfinite(y))
        return fs_fail(e, FS_EINVAL, "drop position (%g, %g) is not finite", x, y);
    for (int i = 0; i < 3 * m; i++)
        if (!isfinite(body[i]))
            return fs_fail(e, FS_EINVAL, "cluster coordinate %d is not finite", i);
    fs_status rc = ensure_scratch(s, m, e);
    if (rc)
        return rc;
    memcpy(s->bw, body, 3 * sizeof(double) * (size_t)m);

    sdd_state d;
    d.s = s;
    d.par = p;
    d.m = m;
    d.body = s->bw;
    d.rel = s->rel;
    d.nlimit = s->n;
    d.rng = rng;
    d.st = st;
    d.ncon = 0;
    d.lastok = 0;
    place(&d, x, y);

    int redrops = 0, consec = 0;
    int64_t ev = 0, evref = 0, evwin = 0;
    double zref = d.t[2], zwin = d.t[2];
    for (;;) {
        if (find_contacts(&d))
            return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
        if (d.ground) {
            st->ground++;
            break;
        }
        sdd_motion mo;
        int frus = 0;
        if (d.overflow) {
            /* more than SDD_MAXC contacts at once: jammed, frozen where it is */
            st->freezes++;
            break;
        }
        if (!choose(&d, &mo, &frus, 1))
            break;
        double t0[3] = {d.t[0], d.t[1], d.t[2]};
        int evt = 0;
        if (mo.type == MO_FALL) {
            int on_ground = 0;
            do_fall(&d, &on_ground);
            st->falls++;
        } else {
            double cap = INFINITY;
            if (mo.tilt) {
                cap = SDD_TILT;
                st->tilts++;
            } else if (frus) {
                cap = p->dphi;
                st->frustrated_steps++;
            }
            if (do_roll(&d, &mo, cap, &evt))
                return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
            if (mo.type == MO_ROLL1)
                st->rolls1++;
            else
                st->rolls2++;
        }
        st->events++;
        ev++;
        double rise = d.t[2] - t0[2];
        if (rise > st->max_rise)
            st->max_rise = rise;
        double mv[3] = {d.t[0] - t0[0], d.t[1] - t0[1], d.t[2] - t0[2]};
        if (norm(mv) < SDD_STALL) {
            st->stalls++;
            consec++;
        } else {
            consec = 0;
        }
        if (consec >= SDD_STALL_REDROP) {
            consec = 0;
            if (redrops < SDD_MAX_REDROPS) {
                /* re-drop with a new random rotation and position */
                double R[9];
                fs_sdd_haar_rotation(rng, R);
                fs_sdd_rotate(R, s->bw, m, s->bw);
                double nx = s->L * fs_rng_uniform(rng), ny = s->L * fs_rng_uniform(rng);
                redrops++;
                st->redrops++;
                place(&d, nx, ny);
                zref = zwin = d.t[2];
                evref = evwin = ev;
                continue;
            }
            st->freezes++;
            break;
        }
        if (d.t[2] < zref - 1) {
            zref = d.t[2];
            evref = ev;
        } else if (ev - evref >= p->max_events) {
            st->freezes++;
            break;
        }
        /* crawling: a chatter of tiny E1 segments between supports (each segment
         * ends on a new contact before any finite step) that keeps descending
         * but by almost nothing; frozen and counted rather than run to max_events */
        if (p->crawl_window > 0 && ev - evwin >= p->crawl_window) {
            if (zwin - d.t[2] < p->crawl_descent) {
                st->freezes++;
                st->crawls++;
                break;
            }
            zwin = d.t[2];
            evwin = ev;
        }
    }
    /* the final pose: write and fix */
    for (int k = 0; k < m; k++) {
        double q[3];
        for (int a = 0; a < 3; a++)
            q[a] = d.t[a] + d.rel[3 * k + a];
        q[0] = wrap(q[0], s->L);
        q[1] = wrap(q[1], s->L);
        if (q[2] < 0.5)
            q[2] = 0.5;
        out[3 * k] = q[0];
        out[3 * k + 1] = q[1];
        out[3 * k + 2] = q[2];
    }
    /* reserve all memory first, so that the sediment gets all m spheres or none */
    rc = reserve(s, out, m, e);
    if (rc)
        return rc;
    for (int k = 0; k < m; k++) {
        rc = fs_sdd_add_fixed(s, out + 3 * k, e);
        if (rc)
            return rc; /* cannot happen after reserve() */
    }
    st->drops++;
    return FS_OK;
}

/* ----------------------------------------------------------- checks */

static double near_image(double v, double L) { return fs_sdd_near_image(v, L); }

fs_status fs_sdd_check_rest(fs_sdd *s, const fs_sdd_params *p, const double *pos, int m,
                            size_t n_below, int *stable, fs_error *e)
{
    *stable = 0;
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one sphere (got %d)", m);
    fs_status rc = ensure_scratch(s, m, e);
    if (rc)
        return rc;
    /* unwrap: walk the cluster's own contacts from sphere 0 (nearest images), so
     * that clusters wider than L/2 come out whole; unreached spheres take the
     * image nearest to sphere 0 */
    double L = s->L;
    double c[3] = {0, 0, 0};
    int *done = calloc((size_t)m, sizeof(int)), *queue = malloc(sizeof(int) * (size_t)m);
    if (!done || !queue) {
        free(done);
        free(queue);
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d spheres", m);
    }
    for (int k = 0; k < m; k++)
        for (int a = 0; a < 3; a++) {
            double v = pos[3 * k + a] - pos[a];
            if (a < 2)
                v = near_image(v, L);
            s->bw[3 * k + a] = v;
        }
    int head = 0, tail = 0;
    done[0] = 1;
    queue[tail++] = 0;
    while (head < tail) {
        int i = queue[head++];
        for (int k = 0; k < m; k++) {
            if (done[k])
                continue;
            double v[3];
            for (int a = 0; a < 3; a++) {
                v[a] = pos[3 * k + a] - pos[3 * i + a];
                if (a < 2)
                    v[a] = near_image(v[a], L);
            }
            if (dot(v, v) > 1.0001)
                continue;
            for (int a = 0; a < 3; a++)
                s->bw[3 * k + a] = s->bw[3 * i + a] + v[a];
            done[k] = 1;
            queue[tail++] = k;
        }
    }
    free(done);
    free(queue);
    for (int k = 0; k < m; k++)
        for (int a = 0; a < 3; a++)
            c[a] += s->bw[3 * k + a];
    for (int a = 0; a < 3; a++)
        c[a] /= m;
    for (int k = 0; k < m; k++)
        for (int a = 0; a < 3; a++)
            s->bw[3 * k + a] -= c[a];
    sdd_state d;
    fs_rng dummy = {0};
    d.s = s;
    d.par = p;
    d.m = m;
    d.body = s->bw;
    d.rel = s->rel;
    d.nlimit = n_below < s->n ? n_below : s->n;
    d.rng = &dummy;
    d.st = NULL;
    d.lastok = 0;
    d.qt[0] = 1;
    d.qt[1] = d.qt[2] = d.qt[3] = 0;
    update_rel(&d);
    for (int a = 0; a < 3; a++)
        d.t[a] = pos[a] + c[a];
    if (find_contacts(&d))
        return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
    if (d.ground) {
        *stable = 1;
        return FS_OK;
    }
    sdd_motion mo;
    int frus;
    *stable = d.overflow ? 1 : !choose(&d, &mo, &frus, 0);
    return FS_OK;
}

fs_status fs_sdd_contacts(fs_sdd *s, double eps_c, int *count, fs_error *e)
{
    double r = 1 + eps_c;
    for (size_t i = 0; i < s->n; i++) {
        double p[3] = {s->x[i], s->y[i], s->z[i]};
        if (gather(s, p, r, s->n))
            return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
        int n = 0;
        for (size_t b = 0; b < s->nbn; b++)
            if (!(s->nb[b].j == i && s->nb[b].sx == 0 && s->nb[b].sy == 0))
                n++;
        count[i] = n;
    }
    return FS_OK;
}

fs_status fs_sdd_min_distance(fs_sdd *s, double *dmin, fs_error *e)
{
    double best = INFINITY;
    for (size_t i = 0; i < s->n; i++) {
        double p[3] = {s->x[i], s->y[i], s->z[i]};
        if (gather(s, p, 1, s->n))
            return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
        for (size_t b = 0; b < s->nbn; b++) {
            if (s->nb[b].j == i && s->nb[b].sx == 0 && s->nb[b].sy == 0)
                continue;
            const double *q = s->nb[b].q;
            double v[3] = {s->x[i] - q[0], s->y[i] - q[1], s->z[i] - q[2]};
            double dd = dot(v, v);
            if (dd < best)
                best = dd;
        }
    }
    *dmin = sqrt(best);
    return FS_OK;
}
