/* sdd2.c: the 2D steepest-descent deposition engine of sdd.md (x-z plane).
 *
 * The same structure as the 3D engine (sdd3.c), restricted to the plane: fall
 * M0, roll M1 about the centre of one fixed disk in the sense that lowers the
 * centre of mass (no M2 in 2D); events E1 (new contact), E2 (ground), E3
 * (lowest point of the centre of mass), E4 level (a supporting disk reaches the
 * height of its pivot, then the fall is admissible); steepest admissible
 * motion with the cosine test (eps_open) and the second-order decision inside
 * the tangential band; the remedies of section 4.  The root solver, the periodic
 * wraps and the column search are shared with sdd3.c (sdd_common.h).
 *
 * Pose: one angle psi and the centre of mass t; disk k sits at
 * t + R(psi) b_k.  A roll by theta about the fixed centre a in the sense
 * om = +-1 maps t to a + R(om theta)(t - a) and psi to psi + om theta; rel_k =
 * R(psi) b_k is recomputed from psi, so internal distances never drift.
 * Everything geometric is formed from differences (t - q) + rel_k.
 *
 * In the plane a point p = a + w at angle theta of the roll is
 * a + w cos(theta) + uw sin(theta) with uw = om (-w_z, w_x): the 3D formulas
 * with the axis component w_par = 0, which is what makes the shared root solver
 * apply unchanged (A cos + B sin = C, first decreasing root).
 *
 * Remedies (as in 3D): frustrated step (the chosen roll is admissible and the
 * fall is blocked only by contacts the roll opens or that are tangential to it:
 * one rotation of dphi, cut short by any event); tilt (centre of mass exactly
 * above the pivot: a seeded rotation of 1e-7 rad in a random sense); stall (an
 * event moving the centre of mass by < 1e-10; 20 in a row re-drop the cluster
 * with a new random angle and position, at most 10 times, then it is frozen);
 * freeze (no descent by a diameter in max_events events, a crawl, or more than
 * S2_MAXC contacts at once).
 *
 * Neighbour search: the strip is cut into columns of width about 1 holding
 * their disks sorted by height, (z, x) interleaved.  A fall scans the columns
 * under each disk from the top down and stops below the best fall found; a roll
 * sweeps each disk's arc in steps of arc length 1.
 *
 * Single disks (the fast path; the same results as the general path, checked
 * byte for byte on 10^6 disks): a disk that lands on a fixed disk gathers at
 * once the region it can reach rolling on it (within 1 of the arc down to the
 * level of the pivot, on its side; the whole ball of radius 2 when the sense is
 * undecided or it is below the level).  That one list serves the contact search
 * after the fall, the roll, and the contact search after the roll; E3 is not
 * computed when the level event (always a quarter turn earlier) ends the roll,
 * and the pose of a single disk needs no trigonometry.  The sediment's arrays
 * and columns are sized and touched from the capacity given at creation.
 */
#include "sdd2.h"
#include "sdd_common.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define S2_MAXC 64          /* contacts considered at one event */
#define S2_PI 3.14159265358979323846264338327950
#define S2_TWO_PI FS_SDD_TWO_PI
#define S2_TILT 1e-7        /* angle of one tilt, radians */
#define S2_STALL 1e-10      /* an event moving the COM less than this is a stall */
#define S2_STALL_REDROP 20  /* consecutive stalls that trigger a re-drop */
#define S2_MAX_REDROPS 10   /* re-drops of one cluster before it is frozen */
#define S2_ROOT_MIN 1e-9    /* E4 roots closer than this to 0 count as passed */
#define S2_MAX_COLS 262144  /* columns of the neighbour grid at most */

/* ------------------------------------------------------------ sediment */

/* One column: its disks sorted by height, (z, x) interleaved so that a query
 * touches one cache line and one page per column. */
typedef struct s2_col {
    double *zx;    /* z ascending at [2 i], x at [2 i + 1] */
    uint32_t *id;
    uint32_t n, cap;
} s2_col;

#define CZ(c, i) ((c)->zx[2 * (size_t)(i)])
#define CX(c, i) ((c)->zx[2 * (size_t)(i) + 1])

typedef struct s2_nb {
    uint32_t j;
    int sx;
    double q[2];
} s2_nb;

typedef struct s2_contact {
    int k;        /* cluster disk */
    uint32_t j;   /* fixed disk */
    int sx;       /* its periodic image */
    int grp;      /* support group (fixed image) */
    double q[2];
} s2_contact;

typedef struct s2_group {
    uint32_t j;
    int sx;
    double q[2];
    uint64_t mask;
} s2_group;

enum { MO_FALL = 0, MO_ROLL = 1 };

typedef struct s2_motion {
    int type;
    int ga;       /* support group, -1 for the fall */
    double om;    /* sense of the roll: +1 counter-clockwise in (x, z) */
    double a[2];  /* pivot */
    double g;     /* steepness of the centre of mass */
    int tilt;
} s2_motion;

struct fs_sdd2 {
    double L, cs, inv_cs;
    int nc;
    size_t n, cap;
    double *x, *z;
    s2_col *col;
    double zmax;
    s2_nb *nb;
    size_t nbn, nbcap;
    double *rel, *bw;
    int *ord;
    int mcap;
    uint32_t *pend;   /* per column, arrivals of the drop being fixed */
};

typedef struct s2_state {
    fs_sdd2 *s;
    const fs_sdd_params *par;
    int m;
    const double *body;   /* 2*m */
    double *rel;          /* R(psi) b_k, 2*m */
    double psi;
    double t[2];
    size_t nlimit;
    s2_contact c[S2_MAXC];
    int ncon;
    int overflow;
    s2_group g[S2_MAXC];
    int ng;
    int ground;
    int cls[S2_MAXC];
    fs_rng *rng;
    fs_sdd_stats *st;
    /* the region s->nb holds (ball lastc, lastr cut to the box lastb: x0, x1,
     * z0, z1), reusable by find_contacts and by the roll of a single disk */
    double lastc[2], lastr, lastb[4];
    int lastok;
} s2_state;

static fs_status col_reserve(s2_col *c, uint32_t need, fs_error *e);

fs_status fs_sdd2_create(double L, size_t capacity, fs_sdd2 **out, fs_error *e)
{
    *out = NULL;
    if (!(L >= 2 && L <= 1e6))
        return fs_fail(e, FS_EINVAL, "L = %g: the period must lie in [2, 1e6]", L);
    fs_sdd2 *s = calloc(1, sizeof *s);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory for the sediment");
    s->L = L;
    s->nc = (int)floor(L);
    if (s->nc > S2_MAX_COLS)
        s->nc = S2_MAX_COLS;
    s->cs = L / s->nc;
    s->inv_cs = s->nc / L;
    s->col = calloc((size_t)s->nc, sizeof *s->col);
    if (capacity < 16)
        capacity = 16;
    /* columns sized for the expected share of capacity, so that a deposit of
     * that many disks does not keep reallocating them */
    if (s->col) {
        size_t per = capacity / (size_t)s->nc;
        uint32_t want = per > 1000000 ? 1250000 : (uint32_t)(per + per / 4 + 8);
        fs_error ign;
        for (int i = 0; i < s->nc; i++) {
            if (col_reserve(&s->col[i], want, &ign))
                break; /* they grow on demand instead */
            memset(s->col[i].zx, 0, 2 * sizeof(double) * s->col[i].cap);
            memset(s->col[i].id, 0, sizeof(uint32_t) * s->col[i].cap);
        }
    }
    s->x = malloc(capacity * sizeof(double));
    s->z = malloc(capacity * sizeof(double));
    s->cap = capacity;
    if (s->x && s->z) {
        /* touch the pages now rather than one fault at a time while depositing */
        memset(s->x, 0, capacity * sizeof(double));
        memset(s->z, 0, capacity * sizeof(double));
    }
    s->nbcap = 256;
    s->nb = malloc(s->nbcap * sizeof *s->nb);
    if (!s->col || !s->x || !s->z || !s->nb) {
        fs_sdd2_destroy(s);
        return fs_fail(e, FS_ENOMEM, "out of memory for a sediment of %zu disks", capacity);
    }
    s->zmax = -INFINITY;
    *out = s;
    return FS_OK;
}

void fs_sdd2_destroy(fs_sdd2 *s)
{
    if (!s)
        return;
    if (s->col) {
        for (int i = 0; i < s->nc; i++) {
            free(s->col[i].zx);
            free(s->col[i].id);
        }
    }
    free(s->col);
    free(s->x);
    free(s->z);
    free(s->nb);
    free(s->rel);
    free(s->bw);
    free(s->ord);
    free(s->pend);
    free(s);
}

void fs_sdd2_clear(fs_sdd2 *s)
{
    for (int i = 0; i < s->nc; i++)
        s->col[i].n = 0;
    s->n = 0;
    s->zmax = -INFINITY;
}

size_t fs_sdd2_count(const fs_sdd2 *s) { return s->n; }
double fs_sdd2_period(const fs_sdd2 *s) { return s->L; }

void fs_sdd2_position(const fs_sdd2 *s, size_t i, double p[2])
{
    p[0] = s->x[i];
    p[1] = s->z[i];
}

static int cell_of(const fs_sdd2 *s, double x) { return fs_sdd_cell_of(x, s->inv_cs, s->nc); }

static fs_status col_reserve(s2_col *c, uint32_t need, fs_error *e)
{
    if (c->cap >= need)
        return FS_OK;
    uint32_t nc = c->cap ? c->cap : 8;
    while (nc < need)
        nc *= 2;
    double *zx = realloc(c->zx, 2 * (size_t)nc * sizeof(double));
    if (zx)
        c->zx = zx;
    uint32_t *id = realloc(c->id, nc * sizeof(uint32_t));
    if (id)
        c->id = id;
    if (!zx || !id)
        return fs_fail(e, FS_ENOMEM, "out of memory for a neighbour column");
    c->cap = nc;
    return FS_OK;
}

static fs_status reserve(fs_sdd2 *s, size_t need, fs_error *e)
{
    if (need <= s->cap)
        return FS_OK;
    size_t nc = s->cap;
    while (nc < need)
        nc *= 2;
    double *x = realloc(s->x, nc * sizeof(double));
    if (x)
        s->x = x;
    double *z = realloc(s->z, nc * sizeof(double));
    if (z)
        s->z = z;
    if (!x || !z)
        return fs_fail(e, FS_ENOMEM, "out of memory for %zu fixed disks", nc);
    s->cap = nc;
    return FS_OK;
}

fs_status fs_sdd2_add_fixed(fs_sdd2 *s, const double p[2], fs_error *e)
{
    if (!isfinite(p[0]) || !isfinite(p[1]) || p[1] < 0.5 - 1e-9)
        return fs_fail(e, FS_EINVAL, "fixed disk at (%g, %g): needs finite x and z >= 1/2",
                       p[0], p[1]);
    if (s->n >= UINT32_MAX - 1)
        return fs_fail(e, FS_EINVAL, "the sediment holds at most %u disks", UINT32_MAX - 1);
    fs_status rc = reserve(s, s->n + 1, e);
    if (rc)
        return rc;
    double x = fs_sdd_wrap(p[0], s->L), z = p[1];
    s2_col *c = &s->col[cell_of(s, x)];
    rc = col_reserve(c, c->n + 1, e);
    if (rc)
        return rc;
    /* keep the column sorted by height; new disks usually land on top */
    uint32_t i = c->n;
    while (i > 0 && CZ(c, i - 1) > z) {
        CZ(c, i) = CZ(c, i - 1);
        CX(c, i) = CX(c, i - 1);
        c->id[i] = c->id[i - 1];
        i--;
    }
    CZ(c, i) = z;
    CX(c, i) = x;
    c->id[i] = (uint32_t)s->n;
    c->n++;
    s->x[s->n] = x;
    s->z[s->n] = z;
    s->n++;
    if (z > s->zmax)
        s->zmax = z;
    return FS_OK;
}

static int nb_grow(fs_sdd2 *s)
{
    size_t nc = 2 * s->nbcap;
    s2_nb *nb = realloc(s->nb, nc * sizeof *nb);
    if (!nb)
        return 0;
    s->nb = nb;
    s->nbcap = nc;
    return 1;
}

/* Gather into s->nb the images of the fixed disks (index < nlimit) whose centre
 * lies within distance r of p. */
static fs_status gather(fs_sdd2 *s, const double p[2], double r, size_t nlimit)
{
    s->nbn = 0;
    const double px = p[0], pz = p[1], r2 = r * r;
    long ix0 = (long)floor((px - r) * s->inv_cs), ix1 = (long)floor((px + r) * s->inv_cs);
    int sx;
    int cx = fs_sdd_wrap_cell(ix0, s->nc, &sx);
    for (long ix = ix0; ix <= ix1; ix++, cx++) {
        if (cx == s->nc) {
            cx = 0;
            sx++;
        }
        const s2_col *c = &s->col[cx];
        /* (the bottom of a column is cold memory: test only its top) */
        if (c->n == 0 || CZ(c, c->n - 1) < pz - r)
            continue;
        double ox = sx * s->L;
        for (uint32_t i = fs_sdd_zsearch_stride(c->zx, 2, c->n, pz - r, 0);
             i < c->n && CZ(c, i) <= pz + r; i++) {
            double qx = CX(c, i) + ox, qz = CZ(c, i);
            double ex = px - qx, ez = pz - qz;
            if (ex * ex + ez * ez > r2 || c->id[i] >= nlimit)
                continue;
            if (s->nbn == s->nbcap && !nb_grow(s))
                return FS_ENOMEM;
            s2_nb *nb = &s->nb[s->nbn++];
            nb->j = c->id[i];
            nb->sx = sx;
            nb->q[0] = qx;
            nb->q[1] = qz;
        }
    }
    return FS_OK;
}

/* The same for the ball of radius r about p cut to the box b (x0, x1, z0, z1):
 * the ball's list without the disks outside the box, in the same order. */
static fs_status gather_box(fs_sdd2 *s, const double p[2], double r, const double b[4],
                            size_t nlimit)
{
    s->nbn = 0;
    const double px = p[0], pz = p[1], r2 = r * r;
    long ix0 = (long)floor(b[0] * s->inv_cs), ix1 = (long)floor(b[1] * s->inv_cs);
    int sx;
    int cx = fs_sdd_wrap_cell(ix0, s->nc, &sx);
    for (long ix = ix0; ix <= ix1; ix++, cx++) {
        if (cx == s->nc) {
            cx = 0;
            sx++;
        }
        const s2_col *c = &s->col[cx];
        if (c->n == 0 || CZ(c, c->n - 1) < b[2])
            continue;
        double ox = sx * s->L;
        for (uint32_t i = fs_sdd_zsearch_stride(c->zx, 2, c->n, b[2], 0);
             i < c->n && CZ(c, i) <= b[3]; i++) {
            double qx = CX(c, i) + ox, qz = CZ(c, i);
            double ex = px - qx, ez = pz - qz;
            if (qx < b[0] || qx > b[1] || ex * ex + ez * ez > r2 || c->id[i] >= nlimit)
                continue;
            if (s->nbn == s->nbcap && !nb_grow(s))
                return FS_ENOMEM;
            s2_nb *nb = &s->nb[s->nbn++];
            nb->j = c->id[i];
            nb->sx = sx;
            nb->q[0] = qx;
            nb->q[1] = qz;
        }
    }
    return FS_OK;
}

/* The region a single disk at p rolling on the pivot q can reach, or touch at
 * its end: within 1 of its arc from p down to the level of q (E4 ends it there),
 * on the side of p, with a margin; the whole ball of radius R about q when it
 * is not above q or the sense is undecided (a tilt).  level: the roll ends at
 * the level event (a single disk above its pivot). */
static void single_box(const double p[2], const double q[2], double R, double mg, int level,
                       double b[4])
{
    double dx = p[0] - q[0];
    if (level && p[1] >= q[1] && fabs(dx) > 1e-9) {
        if (dx > 0) {
            b[0] = p[0] - 1 - mg;
            b[1] = q[0] + 2 + mg;
        } else {
            b[0] = q[0] - 2 - mg;
            b[1] = p[0] + 1 + mg;
        }
        b[2] = q[1] - 1 - mg;
        b[3] = p[1] + 1 + mg;
    } else {
        b[0] = q[0] - R;
        b[1] = q[0] + R;
        b[2] = q[1] - R;
        b[3] = q[1] + R;
    }
}

/* --------------------------------------------------------- small vectors */

static double dot2(const double a[2], const double b[2]) { return a[0] * b[0] + a[1] * b[1]; }

static void update_rel(s2_state *d)
{
    if (d->m == 1 && d->body[0] == 0 && d->body[1] == 0) {
        d->rel[0] = d->rel[1] = 0; /* a single disk: its pose is its centre */
        return;
    }
    double c = cos(d->psi), sn = sin(d->psi);
    for (int k = 0; k < d->m; k++) {
        double bx = d->body[2 * k], bz = d->body[2 * k + 1];
        d->rel[2 * k] = c * bx - sn * bz;
        d->rel[2 * k + 1] = sn * bx + c * bz;
    }
}

/* Vector from fixed image q to cluster disk k. */
static void pair_vec(const s2_state *d, int k, const double q[2], double v[2])
{
    v[0] = (d->t[0] - q[0]) + d->rel[2 * k];
    v[1] = (d->t[1] - q[1]) + d->rel[2 * k + 1];
}

/* ------------------------------------------------------------- contacts */

static fs_status find_contacts(s2_state *d)
{
    fs_sdd2 *s = d->s;
    double ec = d->par->eps_c, r = 1 + ec;
    d->ncon = 0;
    d->ng = 0;
    d->ground = 0;
    d->overflow = 0;
    int reused = 0;
    for (int k = 0; k < d->m; k++) {
        double p[2];
        p[0] = d->t[0] + d->rel[2 * k];
        p[1] = d->t[1] + d->rel[2 * k + 1];
        if (p[1] <= 0.5 + ec) {
            d->ground = 1; /* sticky: the contacts do not matter any more */
            d->ncon = 0;
            d->ng = 0;
            d->lastok = 0;
            return FS_OK;
        }
        if (p[1] - r > s->zmax)
            continue;
        int reuse = 0;
        if (d->lastok && d->m == 1) {
            double ex = p[0] - d->lastc[0], ez = p[1] - d->lastc[1];
            reuse = sqrt(ex * ex + ez * ez) + r <= d->lastr && p[0] - r >= d->lastb[0] &&
                    p[0] + r <= d->lastb[1] && p[1] - r >= d->lastb[2] &&
                    p[1] + r <= d->lastb[3];
        }
        if (!reuse && gather(s, p, r, d->nlimit))
            return FS_ENOMEM;
        reused = reuse;
        for (size_t i = 0; i < s->nbn; i++) {
            double v[2];
            const double *q = s->nb[i].q;
            pair_vec(d, k, q, v);
            double dd = dot2(v, v);
            if (dd > r * r)
                continue;
            if (d->st && sqrt(dd) < d->st->min_dist)
                d->st->min_dist = sqrt(dd);
            if (d->ncon == S2_MAXC) {
                d->overflow = 1;
                continue;
            }
            s2_contact *c = &d->c[d->ncon];
            c->k = k;
            c->j = s->nb[i].j;
            c->sx = s->nb[i].sx;
            c->q[0] = q[0];
            c->q[1] = q[1];
            int gi;
            for (gi = 0; gi < d->ng; gi++)
                if (d->g[gi].j == c->j && d->g[gi].sx == c->sx)
                    break;
            if (gi == d->ng) {
                d->g[gi].j = c->j;
                d->g[gi].sx = c->sx;
                d->g[gi].q[0] = q[0];
                d->g[gi].q[1] = q[1];
                d->g[gi].mask = 0;
                d->ng++;
            }
            d->g[gi].mask |= UINT64_C(1) << d->ncon;
            c->grp = gi;
            d->ncon++;
        }
    }
    /* s->nb still holds the last ball only when it was reused (one disk) */
    d->lastok = d->m == 1 && reused;
    return FS_OK;
}

static int contact_index(const s2_state *d, int k, uint32_t j, int sx)
{
    for (int i = 0; i < d->ncon; i++)
        if (d->c[i].k == k && d->c[i].j == j && d->c[i].sx == sx)
            return i;
    return -1;
}

/* ------------------------------------------------------------ motions */

/* w = p_k - a and uw = om (-w_z, w_x): p(theta) = a + w cos + uw sin. */
static void decompose(const s2_state *d, const s2_motion *mo, int k, double w[2], double uw[2])
{
    w[0] = (d->t[0] - mo->a[0]) + d->rel[2 * k];
    w[1] = (d->t[1] - mo->a[1]) + d->rel[2 * k + 1];
    uw[0] = -mo->om * w[1];
    uw[1] = mo->om * w[0];
}

/* Classify contact c under the motion: 1 opens (first order), 2 opens at second
 * order (tangential), -1 closes, -2 tangential but closes or dips too deep, -3 the
 * disk does not move. */
static int classify(const s2_state *d, const s2_motion *mo, const s2_contact *c)
{
    double n[2], v[2], w[2] = {0, 0};
    pair_vec(d, c->k, c->q, n);
    if (mo->type == MO_FALL) {
        v[0] = 0;
        v[1] = -1;
    } else {
        decompose(d, mo, c->k, w, v);
    }
    double vv = dot2(v, v), nn = dot2(n, n);
    if (vv < 1e-28)
        return -3;
    double vn = dot2(v, n);
    double cs = vn / sqrt(vv * nn);
    if (cs > d->par->eps_open)
        return 1;
    if (cs < -d->par->eps_open)
        return -1;
    /* second order: f(theta) = |n|^2 + 2 vn theta + fpp theta^2; the acceleration
     * of a rotation at unit rate is -w */
    double fpp = vv;
    if (mo->type != MO_FALL)
        fpp -= dot2(w, n);
    if (!(fpp > 0))
        return -2;
    if (vn >= 0)
        return 2;
    double fmin = nn - vn * vn / fpp;
    return fmin >= 1 - 1e-10 ? 2 : -2;
}

/* M1 about group gi: 0 ok, 1 degenerate (c above the pivot), -1 unusable. */
static int motion_roll(const s2_state *d, int gi, s2_motion *mo)
{
    const double *q = d->g[gi].q;
    double cx = d->t[0] - q[0], cz = d->t[1] - q[1];
    double cn = sqrt(cx * cx + cz * cz);
    mo->type = MO_ROLL;
    mo->ga = gi;
    mo->tilt = 0;
    mo->a[0] = q[0];
    mo->a[1] = q[1];
    if (!(fabs(cx) > 1e-11 * cn)) {
        mo->g = 0;
        mo->om = 1;
        return cz > 0 ? 1 : -1;
    }
    mo->om = cx > 0 ? -1 : 1;
    mo->g = -fabs(cx) / cn;
    return 0;
}

typedef struct s2_cand {
    s2_motion mo;
    int adm;
    uint64_t sup, block, tang;
} s2_cand;

static void evaluate(const s2_state *d, s2_cand *cd)
{
    cd->sup = cd->mo.ga >= 0 ? d->g[cd->mo.ga].mask : 0;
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

static void set_cls(s2_state *d, const s2_motion *mo, uint64_t sup)
{
    for (int c = 0; c < d->ncon; c++)
        d->cls[c] = (sup >> c) & 1 ? 0 : classify(d, mo, &d->c[c]);
}

/* Choose the motion (section 2).  Returns 1 with *best set, 0 at rest.
 * *frustrated: the fall is steeper and waits for an infinitesimal step. */
static int choose(s2_state *d, s2_motion *best, int *frustrated, int allow_tilt)
{
    s2_cand cand[1 + S2_MAXC], deg[S2_MAXC];
    int nc = 0, nd = 0;
    double eg = d->par->eps_g;
    *frustrated = 0;
    cand[0].mo.type = MO_FALL;
    cand[0].mo.ga = -1;
    cand[0].mo.om = 0;
    cand[0].mo.a[0] = cand[0].mo.a[1] = 0;
    cand[0].mo.g = -1;
    cand[0].mo.tilt = 0;
    nc = 1;
    for (int a = 0; a < d->ng; a++) {
        s2_motion mo;
        int r = motion_roll(d, a, &mo);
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
        /* the centre of mass balanced exactly above a pivot: tilt by a seeded sense */
        for (int i = 0; i < nd; i++) {
            s2_cand *cd = &deg[i];
            cd->mo.om = (fs_rng_next(d->rng) >> 63) ? 1 : -1;
            cd->mo.tilt = 1;
            evaluate(d, cd);
            if (cd->adm) {
                *best = cd->mo;
                set_cls(d, best, cd->sup);
                return 1;
            }
        }
        return 0;
    }
    *best = cand[ib].mo;
    uint64_t sb = cand[ib].sup;
    if (ib != 0 && !cand[0].adm && cand[0].mo.g < best->g - 1e-12) {
        /* the fall is steeper: frustrated when only contacts that the roll opens,
         * or tangential contacts of its own support, block it */
        uint64_t ok = ~sb | (sb & cand[0].tang);
        if ((cand[0].block & ~ok) == 0)
            *frustrated = 1;
    }
    set_cls(d, best, sb);
    return 1;
}

/* -------------------------------------------------------------- motion */

/* Move the whole cluster so that pair (k, q) is at distance exactly 1. */
static void snap(s2_state *d, int k, const double q[2])
{
    double v[2];
    pair_vec(d, k, q, v);
    double dn = sqrt(dot2(v, v));
    if (!(dn > 0.5))
        return;
    double f = (1 - dn) / dn;
    d->t[0] += f * v[0];
    d->t[1] += f * v[1];
}

/* Fall M0 until E1 or E2.  A single disk that lands on a fixed disk gathers
 * the ball of radius 2 around it at once: it serves the contact search and the
 * roll that usually follows (the same lists in the same order as their own
 * gathers, so the results do not change). */
static fs_status do_fall(s2_state *d)
{
    fs_sdd2 *s = d->s;
    double sbest = INFINITY;
    int kb = -1, hit = 0;
    double qb[2] = {0, 0};
    const int all = d->nlimit >= s->n; /* every fixed disk counts: no index test */
    for (int k = 0; k < d->m; k++) {
        double zk = d->t[1] + d->rel[2 * k + 1];
        if (zk - 0.5 < sbest) {
            sbest = zk - 0.5;
            kb = k;
        }
    }
    for (int k = 0; k < d->m; k++) {
        double px = d->t[0] + d->rel[2 * k], pz = d->t[1] + d->rel[2 * k + 1];
        long ix0 = (long)floor((px - 1) * s->inv_cs), ix1 = (long)floor((px + 1) * s->inv_cs);
        int sx;
        int cx = fs_sdd_wrap_cell(ix0, s->nc, &sx);
        for (long ix = ix0; ix <= ix1; ix++, cx++) {
            if (cx == s->nc) {
                cx = 0;
                sx++;
            }
            const s2_col *c = &s->col[cx];
            if (c->n == 0)
                continue;
            double ox = sx * s->L;
            /* from the highest disk below pz downwards, stop below the best */
            for (uint32_t i = fs_sdd_zsearch_stride(c->zx, 2, c->n, pz, 1); i-- > 0;) {
                double qz = CZ(c, i);
                if (qz < pz - sbest - 1)
                    break;
                double dx = (d->t[0] - (CX(c, i) + ox)) + d->rel[2 * k];
                double rho2 = dx * dx;
                if (rho2 >= 1)
                    continue;
                if (all) {
                    if (d->ncon && contact_index(d, k, c->id[i], sx) >= 0)
                        continue;
                } else {
                    uint32_t j = c->id[i];
                    if (j >= d->nlimit || (d->ncon && contact_index(d, k, j, sx) >= 0))
                        continue;
                }
                double dz = (d->t[1] - qz) + d->rel[2 * k + 1];
                double sv = dz - sqrt(1 - rho2);
                if (sv >= sbest)
                    continue;
                if (sv < 0)
                    sv = 0;
                sbest = sv;
                kb = k;
                hit = 1;
                qb[0] = CX(c, i) + ox;
                qb[1] = qz;
            }
        }
    }
    d->t[1] -= sbest;
    if (hit) {
        double zmin = INFINITY;
        for (int k = 0; k < d->m; k++) {
            double zk = d->t[1] + d->rel[2 * k + 1];
            if (zk < zmin)
                zmin = zk;
        }
        if (zmin <= 0.5) {
            d->t[1] += 0.5 - zmin;
        } else {
            snap(d, kb, qb);
            if (d->m == 1) {
                double R = 2 + 4 * d->par->eps_c;
                double p0[2] = {d->t[0] + d->rel[0], d->t[1] + d->rel[1]};
                single_box(p0, qb, R, 4 * d->par->eps_c, 1, d->lastb);
                if (gather_box(s, qb, R, d->lastb, d->nlimit))
                    return FS_ENOMEM;
                d->lastc[0] = qb[0];
                d->lastc[1] = qb[1];
                d->lastr = R;
                d->lastok = 1;
            }
        }
    }
    return FS_OK;
}

/* Rotate the cluster by th in the sense om about a: angle and centre of mass. */
static void rotate_state(s2_state *d, double om, const double a[2], double th)
{
    double wx = d->t[0] - a[0], wz = d->t[1] - a[1];
    double c = cos(th), sn = om * sin(th);
    d->t[0] = a[0] + (c * wx - sn * wz);
    d->t[1] = a[1] + (sn * wx + c * wz);
    d->psi = fs_sdd_wrap(d->psi + om * th, S2_TWO_PI);
    update_rel(d);
}

/* Level event (E4): the angle at which every support contact of mask is below
 * the height of its pivot (first angle > S2_ROOT_MIN where this is newly so). */
static double level_event(const s2_state *d, const s2_motion *mo, uint64_t mask, double cap)
{
    double thl = 0;
    int any_above = 0;
    for (int i = 0; i < d->ncon; i++) {
        if (!((mask >> i) & 1))
            continue;
        double w[2], uw[2];
        decompose(d, mo, d->c[i].k, w, uw);
        if (w[1] <= 0)
            continue;
        any_above = 1;
        double th = fs_sdd_down_cross(w[1], uw[1], 0);
        if (th > thl)
            thl = th;
    }
    if (!any_above || !(thl > S2_ROOT_MIN) || thl >= cap)
        return INFINITY;
    if ((mask & (mask - 1)) == 0)
        return thl; /* one support contact: level at thl by construction */
    double cl = cos(thl), sl = sin(thl);
    for (int i = 0; i < d->ncon; i++) {
        if (!((mask >> i) & 1))
            continue;
        double w[2], uw[2];
        decompose(d, mo, d->c[i].k, w, uw);
        if (w[1] * cl + uw[1] * sl > 1e-9)
            return INFINITY;
    }
    return thl;
}

enum { EV_E1 = 1, EV_E2, EV_E3, EV_E4, EV_CAP };

/* E1 candidates of disk k (circle w, uw about a) among s->nb, before angle *th. */
static void roll_hits(s2_state *d, const s2_motion *mo, int k, const double w[2],
                      const double uw[2], double r, double *th, double *cth, double *sth,
                      int *ev, int *kb, double qb[2])
{
    const fs_sdd2 *s = d->s;
    const s2_group *ga = &d->g[mo->ga];
    for (size_t i = 0; i < s->nbn; i++) {
        const s2_nb *nb = &s->nb[i];
        if (nb->j == ga->j && nb->sx == ga->sx)
            continue;
        if (d->ncon) {
            int ci = contact_index(d, k, nb->j, nb->sx);
            if (ci >= 0 && d->cls[ci] != 1)
                continue; /* tangential opening: no re-entry within half a turn */
        }
        const double *q = nb->q;
        double b[2] = {mo->a[0] - q[0], mo->a[1] - q[1]};
        double bb = dot2(b, b);
        if (bb > (r + 1.00000001) * (r + 1.00000001))
            continue; /* beyond reach (implies the test below, without the sqrt) */
        double bq = sqrt(bb) - r;
        if (bq * bq > 1 + 1e-9)
            continue;
        double Ac = 2 * dot2(b, w), Bc = 2 * dot2(b, uw), Cc = 1 - bb - r * r;
        double g0 = Ac - Cc, g1 = Ac * *cth + Bc * *sth - Cc;
        if (g0 >= 0 && g1 >= 0 &&
            !(-Bc > 0 && Ac * *sth - Bc * *cth < 0 && sqrt(Ac * Ac + Bc * Bc) + Cc > 0))
            continue;
        double t1 = fs_sdd_down_cross(Ac, Bc, Cc);
        if (t1 < *th) {
            *th = t1;
            *cth = cos(t1);
            *sth = sin(t1);
            *ev = EV_E1;
            *kb = k;
            qb[0] = q[0];
            qb[1] = q[1];
        }
    }
}

/* Roll M1 until the first event or the angle cap. */
static fs_status do_roll(s2_state *d, const s2_motion *mo, double cap, int *event)
{
    fs_sdd2 *s = d->s;
    int had = d->lastok;
    d->lastok = 0;
    /* E3: the bottom of the circle of the centre of mass.  A single disk above
     * its pivot reaches the level of the pivot (E4) a quarter turn before the
     * bottom, so E3 cannot come first and is not computed then (every other
     * event is compared with the level angle, the same result). */
    double th = INFINITY;
    int ev = EV_E3;
    double lev = d->m == 1 ? level_event(d, mo, d->g[mo->ga].mask, INFINITY) : INFINITY;
    if (!(lev < INFINITY)) {
        double wc[2] = {d->t[0] - mo->a[0], d->t[1] - mo->a[1]};
        double uwcz = mo->om * wc[0];
        double thmax = atan2(uwcz, wc[1]) + S2_PI;
        if (thmax >= S2_TWO_PI)
            thmax -= S2_TWO_PI;
        th = thmax;
    }
    if (cap < th) {
        th = cap;
        ev = EV_CAP;
    }
    int kb = -1;
    double qb[2] = {0, 0};
    /* E2: ground */
    for (int k = 0; k < d->m; k++) {
        double w[2], uw[2];
        decompose(d, mo, k, w, uw);
        if (mo->a[1] - sqrt(w[1] * w[1] + uw[1] * uw[1]) > 0.5)
            continue;
        double t2 = fs_sdd_down_cross(w[1], uw[1], 0.5 - mo->a[1]);
        if (t2 < th) {
            th = t2;
            ev = EV_E2;
            kb = k;
        }
    }
    /* E4 level (level_event(.., cap) is its uncapped value when below cap) */
    double t4 = d->m == 1 ? (lev < th ? lev : INFINITY) : level_event(d, mo, d->g[mo->ga].mask, th);
    if (t4 < th) {
        th = t4;
        ev = EV_E4;
    }
    double cth = cos(th), sth = sin(th);
    double ec2 = 2 * d->par->eps_c;
    if (d->m == 1) {
        /* one ball around the pivot covers the whole circle; kept for the next
         * contact search */
        double w[2], uw[2];
        decompose(d, mo, 0, w, uw);
        double r = sqrt(dot2(w, w));
        double R = r + 1 + ec2;
        if (!(mo->a[1] - R > s->zmax)) {
            /* the region the roll can reach (the arc down to the level of the
             * pivot when E4 ends it, else the whole circle); the one gathered by
             * the fall onto this pivot serves when it covers it: any extra disk it
             * holds lies beyond reach within th (rejected by roll_hits) */
            double b[4];
            double p0[2] = {d->t[0] + d->rel[0], d->t[1] + d->rel[1]};
            single_box(p0, mo->a, R, ec2, lev < INFINITY && th <= lev, b);
            if (had && d->lastc[0] == mo->a[0] && d->lastc[1] == mo->a[1] && d->lastr >= R &&
                d->lastb[0] <= b[0] && d->lastb[1] >= b[1] && d->lastb[2] <= b[2] &&
                d->lastb[3] >= b[3]) {
                R = d->lastr;
                memcpy(b, d->lastb, sizeof b);
            } else if (gather_box(s, mo->a, R, b, d->nlimit)) {
                return FS_ENOMEM;
            }
            d->lastc[0] = mo->a[0];
            d->lastc[1] = mo->a[1];
            d->lastr = R;
            memcpy(d->lastb, b, sizeof b);
            d->lastok = 1;
            roll_hits(d, mo, 0, w, uw, r, &th, &cth, &sth, &ev, &kb, qb);
        }
    } else {
        /* sweep every disk's arc in steps of arc length 1, lowest disks first */
        int *ord = s->ord;
        for (int k = 0; k < d->m; k++) {
            double zk = d->rel[2 * k + 1];
            int i = k;
            while (i > 0 && d->rel[2 * ord[i - 1] + 1] > zk) {
                ord[i] = ord[i - 1];
                i--;
            }
            ord[i] = k;
        }
        for (int ik = 0; ik < d->m; ik++) {
            int k = ord[ik];
            double w[2], uw[2];
            decompose(d, mo, k, w, uw);
            double r = sqrt(dot2(w, w));
            if (!(r > 1e-12))
                continue;
            double step = 1.0 / r;
            for (double th0 = 0; th0 < th; th0 += step) {
                double th1 = th0 + step < th ? th0 + step : th;
                double thm = 0.5 * (th0 + th1), half = 0.5 * r * (th1 - th0);
                double cm = cos(thm), sm = sin(thm);
                double pm[2] = {mo->a[0] + (w[0] * cm + uw[0] * sm),
                                mo->a[1] + (w[1] * cm + uw[1] * sm)};
                double R = 1 + half + ec2;
                if (pm[1] - R > s->zmax)
                    continue;
                if (gather(s, pm, R, d->nlimit))
                    return FS_ENOMEM;
                roll_hits(d, mo, k, w, uw, r, &th, &cth, &sth, &ev, &kb, qb);
            }
        }
    }
    if (th > 0)
        rotate_state(d, mo->om, mo->a, th);
    if (ev == EV_E1) {
        snap(d, kb, qb);
    } else if (ev == EV_E2) {
        double zk = d->t[1] + d->rel[2 * kb + 1];
        d->t[1] += 0.5 - zk;
    }
    *event = ev;
    return FS_OK;
}

/* ----------------------------------------------------------------- drop */

static fs_status ensure_scratch(fs_sdd2 *s, int m, fs_error *e)
{
    if (m <= s->mcap)
        return FS_OK;
    double *rel = realloc(s->rel, 2 * sizeof(double) * (size_t)m);
    if (rel)
        s->rel = rel;
    double *bw = realloc(s->bw, 2 * sizeof(double) * (size_t)m);
    if (bw)
        s->bw = bw;
    int *ord = realloc(s->ord, sizeof(int) * (size_t)m);
    if (ord)
        s->ord = ord;
    if (!rel || !bw || !ord)
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d disks", m);
    s->mcap = m;
    return FS_OK;
}

static void place(s2_state *d, double x)
{
    const fs_sdd2 *s = d->s;
    d->psi = 0;
    update_rel(d);
    double bmin = INFINITY;
    for (int k = 0; k < d->m; k++)
        if (d->rel[2 * k + 1] < bmin)
            bmin = d->rel[2 * k + 1];
    double top = s->n ? s->zmax : 0.5;
    if (top < 0.5)
        top = 0.5;
    d->t[0] = x;
    d->t[1] = top + 1.5 - bmin;
    d->ncon = 0;
    d->lastok = 0;
}

static void rotate_body(double *b, int m, double ang)
{
    double c = cos(ang), sn = sin(ang);
    for (int k = 0; k < m; k++) {
        double x = b[2 * k], z = b[2 * k + 1];
        b[2 * k] = c * x - sn * z;
        b[2 * k + 1] = sn * x + c * z;
    }
}

fs_status fs_sdd2_drop(fs_sdd2 *s, const fs_sdd_params *p, const double *body, int m,
                       double x, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e)
{
    fs_sdd_stats local;
    if (!st) {
        fs_sdd_stats_init(&local);
        st = &local;
    }
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one disk (got %d)", m);
    fs_status rc = fs_sdd_params_check(p, e);
    if (rc)
        return rc;
    if (!isfinite(x))
        return fs_fail(e, FS_EINVAL, "drop position %g is not finite", x);
    for (int i = 0; i < 2 * m; i++)
        if (!isfinite(body[i]))
            return fs_fail(e, FS_EINVAL, "cluster coordinate %d is not finite", i);
    rc = ensure_scratch(s, m, e);
    if (rc)
        return rc;
    memcpy(s->bw, body, 2 * sizeof(double) * (size_t)m);

    s2_state d;
    d.s = s;
    d.par = p;
    d.m = m;
    d.body = s->bw;
    d.rel = s->rel;
    d.nlimit = s->n;
    d.rng = rng;
    d.st = st;
    place(&d, x);

    int redrops = 0, consec = 0;
    int64_t ev = 0, evref = 0, evwin = 0;
    double zref = d.t[1], zwin = d.t[1];
    for (;;) {
        if (find_contacts(&d))
            return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
        if (d.ground) {
            st->ground++;
            break;
        }
        if (d.overflow) {
            st->freezes++;
            break;
        }
        s2_motion mo;
        int frus = 0;
        if (!choose(&d, &mo, &frus, 1))
            break;
        double t0[2] = {d.t[0], d.t[1]};
        if (mo.type == MO_FALL) {
            if (do_fall(&d))
                return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
            st->falls++;
        } else {
            double cap = INFINITY;
            int evt = 0;
            if (mo.tilt) {
                cap = S2_TILT;
                st->tilts++;
            } else if (frus) {
                cap = p->dphi;
                st->frustrated_steps++;
            }
            if (do_roll(&d, &mo, cap, &evt))
                return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
            st->rolls1++;
        }
        st->events++;
        ev++;
        double rise = d.t[1] - t0[1];
        if (rise > st->max_rise)
            st->max_rise = rise;
        double mx = d.t[0] - t0[0], mz = d.t[1] - t0[1];
        if (sqrt(mx * mx + mz * mz) < S2_STALL) {
            st->stalls++;
            consec++;
        } else {
            consec = 0;
        }
        if (consec >= S2_STALL_REDROP) {
            consec = 0;
            if (redrops < S2_MAX_REDROPS) {
                rotate_body(s->bw, m, S2_TWO_PI * fs_rng_uniform(rng));
                double nx = s->L * fs_rng_uniform(rng);
                redrops++;
                st->redrops++;
                place(&d, nx);
                zref = zwin = d.t[1];
                evref = evwin = ev;
                continue;
            }
            st->freezes++;
            break;
        }
        if (d.t[1] < zref - 1) {
            zref = d.t[1];
            evref = ev;
        } else if (ev - evref >= p->max_events) {
            st->freezes++;
            break;
        }
        if (p->crawl_window > 0 && ev - evwin >= p->crawl_window) {
            if (zwin - d.t[1] < p->crawl_descent) {
                st->freezes++;
                st->crawls++;
                break;
            }
            zwin = d.t[1];
            evwin = ev;
        }
    }
    for (int k = 0; k < m; k++) {
        double qx = fs_sdd_wrap(d.t[0] + d.rel[2 * k], s->L);
        double qz = d.t[1] + d.rel[2 * k + 1];
        if (qz < 0.5)
            qz = 0.5;
        out[2 * k] = qx;
        out[2 * k + 1] = qz;
    }
    /* reserve all memory first, so that the sediment gets all m disks or none */
    rc = reserve(s, s->n + (size_t)m, e);
    if (!rc && !s->pend) {
        s->pend = calloc((size_t)s->nc, sizeof(uint32_t));
        if (!s->pend)
            rc = fs_fail(e, FS_ENOMEM, "out of memory for the neighbour grid");
    }
    if (!rc) {
        for (int k = 0; k < m; k++)
            s->pend[cell_of(s, out[2 * k])]++;
        for (int k = 0; k < m; k++) {
            int ci = cell_of(s, out[2 * k]);
            if (s->pend[ci] == 0)
                continue;
            if (!rc)
                rc = col_reserve(&s->col[ci], s->col[ci].n + s->pend[ci], e);
            s->pend[ci] = 0;
        }
    }
    if (rc)
        return rc;
    for (int k = 0; k < m; k++) {
        rc = fs_sdd2_add_fixed(s, out + 2 * k, e);
        if (rc)
            return rc; /* cannot happen after the reservations */
    }
    st->drops++;
    return FS_OK;
}

/* ----------------------------------------------------------- checks */

fs_status fs_sdd2_check_rest(fs_sdd2 *s, const fs_sdd_params *p, const double *pos, int m,
                             size_t n_below, int *stable, fs_error *e)
{
    *stable = 0;
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one disk (got %d)", m);
    fs_status rc = ensure_scratch(s, m, e);
    if (rc)
        return rc;
    /* unwrap: walk the cluster's own contacts from disk 0 (nearest images) */
    double L = s->L;
    int *done = calloc((size_t)m, sizeof(int)), *queue = malloc(sizeof(int) * (size_t)m);
    if (!done || !queue) {
        free(done);
        free(queue);
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d disks", m);
    }
    for (int k = 0; k < m; k++) {
        s->bw[2 * k] = fs_sdd_near_image(pos[2 * k] - pos[0], L);
        s->bw[2 * k + 1] = pos[2 * k + 1] - pos[1];
    }
    int head = 0, tail = 0;
    done[0] = 1;
    queue[tail++] = 0;
    while (head < tail) {
        int i = queue[head++];
        for (int k = 0; k < m; k++) {
            if (done[k])
                continue;
            double vx = fs_sdd_near_image(pos[2 * k] - pos[2 * i], L);
            double vz = pos[2 * k + 1] - pos[2 * i + 1];
            if (vx * vx + vz * vz > 1.0001)
                continue;
            s->bw[2 * k] = s->bw[2 * i] + vx;
            s->bw[2 * k + 1] = s->bw[2 * i + 1] + vz;
            done[k] = 1;
            queue[tail++] = k;
        }
    }
    free(done);
    free(queue);
    double c[2] = {0, 0};
    for (int k = 0; k < m; k++) {
        c[0] += s->bw[2 * k];
        c[1] += s->bw[2 * k + 1];
    }
    c[0] /= m;
    c[1] /= m;
    for (int k = 0; k < m; k++) {
        s->bw[2 * k] -= c[0];
        s->bw[2 * k + 1] -= c[1];
    }
    s2_state d;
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
    d.psi = 0;
    update_rel(&d);
    d.t[0] = pos[0] + c[0];
    d.t[1] = pos[1] + c[1];
    if (find_contacts(&d))
        return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
    if (d.ground) {
        *stable = 1;
        return FS_OK;
    }
    s2_motion mo;
    int frus;
    *stable = d.overflow ? 1 : !choose(&d, &mo, &frus, 0);
    return FS_OK;
}

/* Every pair of fixed disk images within distance r, by a sweep over the
 * columns: for each column, its neighbour columns within r, merged by height
 * with a pointer that only moves up (linear in the disks, and local in memory,
 * unlike one gather per disk).  The same predicate and arithmetic as gather():
 * count[i] (if count) receives the number of images within r of disk i, not
 * counting itself; *best (if best) the smallest squared distance among them. */
static void pair_sweep(const fs_sdd2 *s, double r, int *count, double *best)
{
    const double r2 = r * r;
    const int K = (int)ceil(r * s->inv_cs);
    if (count)
        for (size_t i = 0; i < s->n; i++)
            count[i] = 0;
    double bb = INFINITY;
    for (int ca = 0; ca < s->nc; ca++) {
        const s2_col *a = &s->col[ca];
        if (a->n == 0)
            continue;
        for (long ix = (long)ca - K; ix <= (long)ca + K; ix++) {
            int sx;
            int cb = fs_sdd_wrap_cell(ix, s->nc, &sx);
            const s2_col *b = &s->col[cb];
            if (b->n == 0)
                continue;
            double ox = sx * s->L;
            uint32_t lo = 0;
            for (uint32_t i = 0; i < a->n; i++) {
                double px = CX(a, i), pz = CZ(a, i);
                while (lo < b->n && CZ(b, lo) < pz - r)
                    lo++;
                int n = 0;
                for (uint32_t j = lo; j < b->n && CZ(b, j) <= pz + r; j++) {
                    if (sx == 0 && cb == ca && j == i)
                        continue;
                    double ex = px - (CX(b, j) + ox), ez = pz - CZ(b, j);
                    double dd = ex * ex + ez * ez;
                    if (dd > r2)
                        continue;
                    n++;
                    if (dd < bb)
                        bb = dd;
                }
                if (count)
                    count[a->id[i]] += n;
            }
        }
    }
    if (best)
        *best = bb;
}

fs_status fs_sdd2_contacts(fs_sdd2 *s, double eps_c, int *count, fs_error *e)
{
    (void)e;
    pair_sweep(s, 1 + eps_c, count, NULL);
    return FS_OK;
}

fs_status fs_sdd2_min_distance(fs_sdd2 *s, double *dmin, fs_error *e)
{
    (void)e;
    double best;
    pair_sweep(s, 1, NULL, &best);
    *dmin = sqrt(best);
    return FS_OK;
}

/* ------------------------------------------------------------- clusters */

fs_status fs_sdd2_cluster_parse(const char *spec, fs_sdd_cluster *c, fs_error *e)
{
    c->m = 0;
    c->xyz = NULL;
    if (strcmp(spec, "disk") == 0) {
        double z[3] = {0, 0, 0};
        return fs_sdd_cluster_from(z, 1, c, e);
    }
    if (strncmp(spec, "chain:", 6) == 0) {
        char *end;
        errno = 0;
        long n = strtol(spec + 6, &end, 10);
        if (errno || end == spec + 6 || *end || n < 1 || n > 100000)
            return fs_fail(e, FS_EINVAL,
                           "--shape %s: chain:n needs an integer n in [1, 100000]", spec);
        double *xyz = calloc(3 * (size_t)n, sizeof(double));
        if (!xyz)
            return fs_fail(e, FS_ENOMEM, "out of memory for a chain of %ld disks", n);
        for (long i = 0; i < n; i++)
            xyz[3 * i] = (double)i;
        fs_status rc = fs_sdd_cluster_from(xyz, (int)n, c, e);
        free(xyz);
        return rc;
    }
    if (strchr(spec, ':') && !strchr(spec, '/') && !strchr(spec, '.'))
        return fs_fail(e, FS_EINVAL,
                       "--shape %s: unknown 2D shape; allowed: disk, chain:n or the path of "
                       "an extended XYZ file", spec);
    FILE *f = fopen(spec, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL,
                       "--shape %s: not a 2D shape (disk, chain:n) and not a readable file: %s",
                       spec, strerror(errno));
    fclose(f);
    fs_status rc = fs_sdd_cluster_read_xyz(spec, c, e);
    if (rc)
        return rc;
    for (int k = 0; k < c->m; k++) {
        if (fabs(c->xyz[3 * k + 1]) > 1e-9) {
            fs_sdd_cluster_free(c);
            return fs_fail(e, FS_EINVAL, "--shape %s: disk %d has y != 0 (a 2D cluster "
                           "lies in the x-z plane: every y must be 0)", spec, k + 1);
        }
        c->xyz[3 * k + 1] = 0;
    }
    return FS_OK;
}

void fs_sdd2_rotation(fs_rng *r, double R[4])
{
    double a = S2_TWO_PI * fs_rng_uniform(r);
    double c = cos(a), sn = sin(a);
    R[0] = c;
    R[1] = -sn;
    R[2] = sn;
    R[3] = c;
}

void fs_sdd2_rotate(const double R[4], const double *xyz, int m, double *out)
{
    for (int k = 0; k < m; k++) {
        double x = xyz[3 * k], z = xyz[3 * k + 2];
        out[2 * k] = R[0] * x + R[1] * z;
        out[2 * k + 1] = R[2] * x + R[3] * z;
    }
}
