/* sdd_core.inc: the steepest-descent deposition engine of docs/model.md §7 (the rules
 * as docs/model.md section 7 states them), written once for the dimension
 * SDD_D.  sdd3.c (spheres) and sdd2.c (disks in the x-z plane) include it after
 * their geometry header (sdd_geom3.h, sdd_geom2.h: the pose, the rotation about
 * an axis, the motions' set-up, M2 and its disconnect event in 3D) and define
 * SDD_T (the sediment type) and SDD_FN(name) (its public names).
 *
 * Why it is exact: the cluster's state is one orientation and its centre of
 * mass t; particle k sits at t + R b_k, and every geometric quantity is formed
 * from differences (t - q_j) + R b_k, so heights of order 1e6 cost no more than
 * the stored centres do.  Contacts are rebuilt by proximity (distance
 * <= 1 + eps_c) at every event, so a pair that closes within tolerance is never
 * missed; a new contact is snapped to distance 1 by moving the whole cluster.
 * A contact whose cosine lies inside the band |cos| <= eps_open is decided by
 * the second order of the distance along the motion: this is what lets a
 * support that reached the level of its pivot (E4) release the fall.
 *
 * Neighbour search (section 6): columns of width about SDD_CELLW (2 in 3D, 1
 * in 2D) over the horizontal period (a line in 2D, a square grid in 3D) hold
 * their particles sorted by
 * height, (z, x[, y]) interleaved so that a query touches one place.  A single
 * particle (the fast path, byte for byte the general path's results) gathers
 * once the region it can reach rolling on the pivot it lands on, and that one
 * list serves the next contact searches and the roll (do_fall, roll_single).
 * Each particle of a cluster keeps the list of a ball somewhat larger than
 * its query and answers the next queries inside it from that list, the same
 * lists in the same order (sdd_cache, gather_kept).
 */

#include "fs_assert.h"
#include "internal.h"

#include <limits.h>
#include <math.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>

#define SDD_Z (SDD_D - 1)       /* index of the vertical coordinate */
#define SDD_MAXC 64             /* contacts considered at one event */
#define SDD_TILT 1e-7           /* angle of one tilt, radians */
#define SDD_STALL 1e-10         /* an event moving the COM less than this is a stall */
#define SDD_STALL_REDROP 20     /* consecutive stalls that trigger a re-drop */
#define SDD_MAX_REDROPS 10      /* re-drops of one cluster before it is frozen */
#define SDD_ROOT_MIN 1e-9       /* E4 roots closer than this to 0 count as passed */
#define SDD_DEC (1 + 2 * SDD_D) /* a particle's circle: w_par, wp, uw */

/* ------------------------------------------------------------ sediment */

/* One column of the neighbour grid: its particles sorted by height, each
 * entry SDD_E doubles: the height, the horizontal centre and the particle's
 * index (ent_id), so that a query reads one entry from one place. */
#define SDD_E (SDD_D + 1)
typedef struct sdd_col {
    double *zh; /* z ascending at [E i], x (and y) at [E i + 1 ..], the index
                 * at [E i + D] */
    uint32_t n, cap;
    uint32_t ver; /* shared: odd while a commit changes zh and n (col_read) */
    double top;   /* the highest z, -inf when empty: a query tests it without
                   * touching the column's own, usually cold, memory */
} sdd_col;

#define CZ(c, i) ((c)->zh[SDD_E * (size_t)(i)])
#define CH(c, i, a) ((c)->zh[SDD_E * (size_t)(i) + 1 + (a)])

/* The index of entry i of the entries zh (its last double's place holds it
 * as a 64-bit integer, whatever the byte order), and setting it. */
static inline uint32_t ent_id(const double *zh, size_t i)
{
    uint64_t w;
    memcpy(&w, &zh[SDD_E * i + SDD_D], sizeof w);
    return (uint32_t)w;
}
static inline void ent_set_id(double *zh, size_t i, uint32_t v)
{
    const uint64_t w = v;
    memcpy(&zh[SDD_E * i + SDD_D], &w, sizeof w);
}

/* A column's entries are one block, after a header with its capacity (32
 * bytes, and the block so aligned: no 32-byte entry of 3D straddles two
 * cache lines).  The reads of a settling may run while a commit writes
 * (sdd_parallel.c's stream, SDD_FN(share)): a commit fills the entries
 * beyond a column's count, or a new block, and then publishes the column's
 * zh and n inside a version count (ver odd while it writes them, release
 * stores); a reader takes zh and n between two reads of an even,
 * unchanged ver (col_read), so that what it reads is one consistent, fully
 * written state of the column.  The top is a hint (a settling that saw it
 * change is stale anyway).  Outside the stream these are plain loads. */
#define SDD_BLK_HEAD 32
/* The block's header: its capacity. */
static inline uint32_t *blk_head(const double *zh)
{
    return (uint32_t *)(void *)((char *)(uintptr_t)zh - SDD_BLK_HEAD);
}
/* The entries of the block that starts at base, and the other way round. */
static inline double *blk_entries(void *base)
{
    return (double *)(void *)((char *)base + SDD_BLK_HEAD);
}
static inline void *blk_base(double *zh) { return zh ? (char *)zh - SDD_BLK_HEAD : NULL; }
static double *blk_new(uint32_t cap)
{
    void *v = NULL;
    if (posix_memalign(&v, SDD_BLK_HEAD, SDD_BLK_HEAD + (size_t)cap * SDD_E * sizeof(double)))
        return NULL;
    const uint32_t head[2] = {cap, 0};
    memcpy(v, head, sizeof head);
    return blk_entries(v);
}
static inline uint32_t blk_cap(const double *zh) { return blk_head(zh)[0]; }
/* Column c's entries into the block zh (room for them). */
static void blk_fill(double *zh, const sdd_col *c)
{
    if (c->n)
        memcpy(zh, c->zh, SDD_E * (size_t)c->n * sizeof(double));
}
/* Put particle idx at height z, horizontal centre h, into the sorted entries
 * zh holding n (room for one more): after every entry not above it (new
 * particles usually land on top). */
static inline void col_put(double *zh, uint32_t n, double z, const double *h, uint32_t idx)
{
    uint32_t i = n;
    while (i > 0 && zh[SDD_E * (size_t)(i - 1)] > z) {
        memcpy(&zh[SDD_E * (size_t)i], &zh[SDD_E * (size_t)(i - 1)], SDD_E * sizeof(double));
        i--;
    }
    zh[SDD_E * (size_t)i] = z;
    for (int a = 0; a < SDD_D - 1; a++)
        zh[SDD_E * (size_t)i + 1 + a] = h[a];
    ent_set_id(zh, i, idx);
}
/* Ask for the lines of column c's two top entries, which the settling of a
 * cluster released above it reads soon (its fall, its first contacts): a
 * hint, so the fields are read as such (relaxed: in the stream a commit may
 * be changing them, and a stale hint costs one useless prefetch). */
static inline void col_prefetch(const sdd_col *c)
{
    const double *zh = __atomic_load_n(&c->zh, __ATOMIC_RELAXED);
    const uint32_t n = __atomic_load_n(&c->n, __ATOMIC_RELAXED);
    if (n > 0) {
        __builtin_prefetch(zh + SDD_E * (size_t)(n - 1));
        if (n > 1)
            __builtin_prefetch(zh + SDD_E * (size_t)(n - 2));
    }
}
static inline double col_top(const sdd_col *c)
{
    double v;
    __atomic_load(&c->top, &v, __ATOMIC_RELAXED);
    return v;
}

#if SDD_D == 2
/* 2D: the columns in blocks of SDD_BLKW, each with the highest top of its
 * columns (-inf when all are empty), so that a gather above the surface
 * (most of a cluster's sweep steps) learns from a few blocks that no column
 * reaches it.  Like a column's top, a hint that only grows (until clear):
 * the commit that raises it (the only writer) stores it after the columns'
 * tops. */
#define SDD_BLKW 8
#define SDD_NBLK(nc) (((size_t)(nc) + SDD_BLKW - 1) / SDD_BLKW)

static inline void blk_raise(double *bmax, size_t ci, double top)
{
    double *b = &bmax[ci / SDD_BLKW];
    if (top > *b)
        __atomic_store(b, &top, __ATOMIC_RELAXED);
}
#endif

/* A fixed particle image found by a query: index, image shift per horizontal
 * axis, the unwrapped cell it was found in (x, and y in 3D: the column plus
 * the shift times the columns per axis), centre. */
typedef struct sdd_nb {
    uint32_t j;
    int sh[SDD_D - 1];
    int32_t cell[SDD_D - 1];
    double q[SDD_D];
} sdd_nb;

/* The candidates of one cluster particle: the images gather() returned for
 * the ball of radius R about c in this settling (ok), in its order; any
 * query ball inside it with room to spare (cache_pick) is answered from them.
 * alone (2D clusters): the motion just made left no fixed disk within reach
 * of the particle (a roll whose arc no top reached, arc_clear, or a fall),
 * so the next contact search finds nothing near it (set by roll_sweep and
 * do_fall, cleared by alone_clear). */
typedef struct sdd_cache {
    double c[SDD_D], R;
    int ok;
    uint32_t n, cap;
    int alone;
    sdd_nb *nb;
} sdd_cache;

/* A contact: cluster particle k touches the fixed image f. */
typedef struct sdd_contact {
    int k;
    sdd_nb f;
} sdd_contact;

/* A support group: one fixed image and its contacts (a bit per contact). */
typedef struct sdd_group {
    sdd_nb f;
    uint64_t mask;
} sdd_group;

struct SDD_T {
    double L, cs, inv_cs;
    int nc;      /* columns per horizontal axis */
    size_t ncol; /* columns in all */
    size_t n, cap;
    double *p[SDD_D]; /* centres, one array per coordinate */
    sdd_col *col;
#if SDD_D == 2
    double *bmax; /* per block of SDD_BLKW columns, the highest top (blk_raise) */
#else
    double *dtop; /* per column, the highest top of the 3 x 3 about it (dtop_raise) */
#endif
    double zmax;
    /* scratch */
    sdd_nb *nb;
    size_t nbn, nbcap;
    double *rel, *bw;
    int *ord;
    double *dec;   /* per cluster particle, its circle in a roll (SDD_DEC doubles) */
    sdd_cache *pc; /* per cluster particle (mcap of them) */
    int mcap;
    uint32_t *pend; /* per column, arrivals of the drop being fixed */
    /* A view (SDD_FN(view_create)) shares the columns and centres of a
     * sediment, read only while it settles, and owns the scratch above; it
     * records into rd every column the settling reads (mark[c] == epoch: noted
     * already).  rd is NULL in a sediment, which records nothing. */
    int is_view;
    fs_sdd_reads *rd;
    uint32_t *mark, epoch;
    int threads;    /* of the contact count (pair_sweep); <= 1: one */
    fs_sdd_dcm dcm; /* the events' last (A, B) (fs_sdd_down_cross_memo) */
    /* the smallest squared distance of the pairs within 1, found by the
     * last contact count (dmin_ok) and valid until a particle is added */
    double dmin2;
    int dmin_ok;
    /* shared (SDD_FN(share)): readers may settle on the columns while commits
     * write them; copies replaced by a commit wait in ret[] (tagged) for
     * SDD_FN(reclaim) */
    int shared;
    size_t limit; /* a view of a shared sediment: the particles it sees (SDD_FN(view_limit)) */
    uint64_t rtag;
#if SDD_D == 3
    /* per column, the tag of the commit that last raised its dtop (the
     * stream's versions of what settlings read, SDD_FN(versions)); NULL:
     * not kept */
    uint64_t *dver;
#endif
    struct sdd_ret {
        void *p;
        uint64_t tag;
    } * ret;
    size_t nret, retcap, ret0;
    /* freed blocks of capacity pcap kept for the next copies (SDD_POOL at
     * most): the threads take turns at committing, and blocks freed by one
     * and taken anew by another would spread over both threads' malloc arenas */
    void **pool;
    size_t npool;
    uint32_t pcap;
    struct sdd_draft {
        size_t ci;
        uint32_t n, cap;
        double *zh, ztop; /* ztop: the published top */
        int copy;
    } * dr;
    int drcap;
};

/* The state of the moving cluster during one drop. */
typedef struct sdd_state {
    SDD_T *s;
    const fs_sdd_params *par;
    int m;
    const double *body; /* body frame, D*m */
    double *rel;        /* R b_k, D*m */
    double rbody;       /* the largest |b_k| */
    sdd_pose pose;
    double t[SDD_D]; /* centre of mass */
    size_t nlimit;   /* only fixed particles with index < nlimit */
    sdd_contact c[SDD_MAXC];
    int ncon;
    int overflow;
    sdd_group g[SDD_MAXC];
    int ng;
    int ground;
    uint64_t opens; /* the contacts the chosen motion opens at first order (class 1) */
    fs_rng *rng;
    fs_sdd_stats *st;
    /* the region s->nb holds (the ball lastc, lastr cut to the box lastb: low
     * and high end per axis), reusable by the next contact search of a single
     * particle when it covers the query */
    double lastc[SDD_D], lastr, lastb[2 * SDD_D];
    int lastok;
    int ordok;    /* s->ord holds the height order of the last roll */
    int released; /* placed, no event since */
} sdd_state;

/* Is f the image sh of fixed particle j? */
static int same_image(const sdd_nb *f, uint32_t j, const int *sh)
{
    if (f->j != j)
        return 0;
    for (int a = 0; a < SDD_D - 1; a++)
        if (f->sh[a] != sh[a])
            return 0;
    return 1;
}

static int cell_of(const SDD_T *s, double x) { return fs_sdd_cell_of(x, s->inv_cs, s->nc); }

/* The column of a wrapped horizontal position h (x, and y in 3D). */
static size_t col_of(const SDD_T *s, const double *h)
{
#if SDD_D == 3
    return (size_t)cell_of(s, h[1]) * (size_t)s->nc + (size_t)cell_of(s, h[0]);
#else
    return (size_t)cell_of(s, h[0]);
#endif
}

/* Append column c to a view's read list (note_col's slow path). */
static void note_add(const SDD_T *s, size_t c)
{
    s->mark[c] = s->epoch;
    fs_sdd_reads *rd = s->rd;
    if (rd->n == rd->cap) {
        size_t nc = rd->cap ? 2 * rd->cap : 256;
        uint32_t *x = realloc(rd->col, nc * sizeof *x);
        if (!x) {
            rd->overflow = 1; /* the settling then counts as conflicting */
            return;
        }
        rd->col = x;
        rd->cap = nc;
    }
    rd->col[rd->n++] = (uint32_t)c;
}

/* A view records that its settling read column c (once per settling); a
 * sediment records nothing. */
static inline void note_col(const SDD_T *s, size_t c)
{
    if (s->rd && s->mark[c] != s->epoch)
        note_add(s, c);
}

#if SDD_D == 3
/* 3D: per column, the highest top of the 3 x 3 columns about it (-inf when
 * all are empty: dtop).  A ball of radius below the column width about a
 * point of a column reaches no column outside those 3 x 3, so it holds no
 * fixed centre when its bottom lies above that top: one read, where
 * gather() would test the tops of 4 to 9 columns (and four reads for a
 * radius below twice the width).  The balls a cluster particle keeps
 * (gather_kept) and the falls of its particles are asked so: most of a
 * large fragment's particles lie high above the surface under them, but
 * below the sediment's highest point elsewhere, where the whole sediment's
 * top cannot rule them out.  Like a column's top, a value that only grows
 * (until clear), raised by the commit that raises a top (the only writer)
 * after that top. */
static void dtop_raise(const SDD_T *s, size_t ci, double top)
{
    const long nc = s->nc, iy = (long)(ci / (size_t)nc), ix = (long)(ci % (size_t)nc);
    size_t row[3], col[3];
    for (int i = 0; i < 3; i++) {
        int sh;
        row[i] = (size_t)fs_sdd_wrap_cell(iy - 1 + i, s->nc, &sh) * (size_t)nc;
        col[i] = (size_t)fs_sdd_wrap_cell(ix - 1 + i, s->nc, &sh);
    }
    for (int dy = 0; dy < 3; dy++)
        for (int dx = 0; dx < 3; dx++) {
            const size_t c = row[dy] + col[dx];
            if (top > s->dtop[c]) {
                __atomic_store(&s->dtop[c], &top, __ATOMIC_RELAXED);
                if (s->dver)
                    __atomic_store_n(&s->dver[c], s->rtag, __ATOMIC_RELAXED);
            }
        }
}

/* Do the columns within reach of p horizontally (reach below twice the
 * column width, with room for the rounding of the cells) all have their
 * tops below zlo, by the 3 x 3 tops of one column or of four?  A view notes
 * the dtop values it read (read id ncol + c for column c's: the answer
 * depends on them alone, and a commit that raises one tags it, dver), not
 * the 9 or 25 columns under them, which would cost more than the gather
 * spared and make more settlings stale. */
static __attribute__((noinline)) int dtop_below(const SDD_T *s, const double p[SDD_D], double reach,
                                                double zlo)
{
    const int wide = !(reach < 0.999 * s->cs);
    if (wide && !(reach < 1.998 * s->cs))
        return 0;
    /* the dtops asked: of p's column, or of the four diagonal to it */
    const long ix = fs_sdd_floor(p[0] * s->inv_cs), iy = fs_sdd_floor(p[1] * s->inv_cs);
    const int n = wide ? 4 : 1;
    size_t c[4];
    for (int i = 0; i < n; i++) {
        int sh;
        const long y = wide ? iy - 1 + 2 * (i / 2) : iy, x = wide ? ix - 1 + 2 * (i % 2) : ix;
        c[i] = (size_t)fs_sdd_wrap_cell(y, s->nc, &sh) * (size_t)s->nc +
               (size_t)fs_sdd_wrap_cell(x, s->nc, &sh);
        double top;
        __atomic_load(&s->dtop[c[i]], &top, __ATOMIC_RELAXED);
        if (!(top < zlo))
            return 0;
    }
    for (int i = 0; s->rd && i < n; i++)
        note_col(s, s->ncol + c[i]);
    return 1;
}

/* Does the ball of radius r about p hold no fixed centre, by the dilated tops?
 * (gather()'s own test of each column it would visit: top below p_z - r) */
static inline int dtop_clear(const SDD_T *s, const double p[SDD_D], double r)
{
    return dtop_below(s, p, r, p[SDD_Z] - r);
}
#endif

/* The capacity a column of capacity cap grows to for need entries: doubled
 * from cap (8 when none) until it holds them. */
static uint32_t cap_for(uint32_t cap, uint32_t need)
{
    uint32_t nc = cap ? cap : 8;
    while (nc < need)
        nc *= 2;
    return nc;
}

/* Give column c room for exactly nc entries (nc >= its count). */
static fs_status col_resize(sdd_col *c, uint32_t nc, fs_error *e)
{
    double *zh = blk_new(nc);
    if (!zh)
        return fs_fail(e, FS_ENOMEM, "out of memory for a neighbour column");
    blk_fill(zh, c);
    free(blk_base(c->zh));
    c->zh = zh;
    c->cap = nc;
    return FS_OK;
}

static fs_status col_reserve(sdd_col *c, uint32_t need, fs_error *e)
{
    if (c->cap >= need)
        return FS_OK;
    return col_resize(c, cap_for(c->cap, need), e);
}

/* Size the columns for their expected share of capacity and a quarter more
 * (so that a deposit of that many particles rarely reallocates them; exactly
 * that, not rounded up to a power of two, and untouched: a page is faulted in
 * when the deposit reaches it, and the room no column needs never is).
 * Sparse grids (fewer than 8 particles a column expected, as in a wide 3D
 * cell) grow on demand. */
static void presize(SDD_T *s, size_t capacity)
{
    size_t per = capacity / s->ncol;
    if (per < 8)
        return;
    uint32_t want = per > 1000000 ? 1250000 : (uint32_t)(per + per / 4 + 8);
    fs_error ign;
    for (size_t i = 0; i < s->ncol; i++)
        if (s->col[i].cap < want && col_resize(&s->col[i], want, &ign))
            break; /* they grow on demand instead */
}

fs_status SDD_FN(create)(double L, size_t capacity, SDD_T **out, fs_error *e)
{
    *out = NULL;
    if (!(L >= 2 && L <= 1e6))
        return fs_fail(e, FS_EINVAL, "L = %g: the period must lie in [2, 1e6]", L);
    SDD_T *s = calloc(1, sizeof *s);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory for the sediment");
    s->L = L;
    /* columns of width SDD_CELLW or a little more, at least two */
    s->nc = (int)floor(L / SDD_CELLW);
    if (s->nc < 2)
        s->nc = 2;
    if (s->nc > SDD_MAX_NC)
        s->nc = SDD_MAX_NC;
    s->cs = L / s->nc;
    s->inv_cs = s->nc / L;
    s->ncol = SDD_D == 3 ? (size_t)s->nc * (size_t)s->nc : (size_t)s->nc;
    s->col = calloc(s->ncol, sizeof *s->col);
    for (size_t i = 0; s->col && i < s->ncol; i++)
        s->col[i].top = -INFINITY;
#if SDD_D == 2
    s->bmax = malloc(SDD_NBLK(s->nc) * sizeof *s->bmax);
    for (size_t i = 0; s->bmax && i < SDD_NBLK(s->nc); i++)
        s->bmax[i] = -INFINITY;
#else
    s->dtop = malloc(s->ncol * sizeof *s->dtop);
    for (size_t i = 0; s->dtop && i < s->ncol; i++)
        s->dtop[i] = -INFINITY;
#endif
    if (capacity < 16)
        capacity = 16;
    if (s->col)
        presize(s, capacity);
    int ok = s->col != NULL;
#if SDD_D == 2
    ok = ok && s->bmax != NULL;
#else
    ok = ok && s->dtop != NULL;
#endif
    for (int a = 0; a < SDD_D; a++) {
        s->p[a] = fs_alloc_filled(capacity * sizeof(double));
        if (s->p[a])
            memset(s->p[a], 0, capacity * sizeof(double));
        else
            ok = 0;
    }
    s->cap = capacity;
    s->nbcap = 256;
    s->nb = malloc(s->nbcap * sizeof *s->nb);
    if (!ok || !s->nb) {
        SDD_FN(destroy)(s);
        return fs_fail(e, FS_ENOMEM, "out of memory for a sediment of %zu " SDD_NOUN "s", capacity);
    }
    s->zmax = -INFINITY;
    *out = s;
    return FS_OK;
}

static void cache_free(SDD_T *s)
{
    for (int k = 0; s->pc && k < s->mcap; k++)
        free(s->pc[k].nb);
    free(s->pc);
}

void SDD_FN(destroy)(SDD_T *s)
{
    if (!s)
        return;
    if (s->col) {
        for (size_t i = 0; i < s->ncol; i++) {
            free(blk_base(s->col[i].zh));
        }
    }
    free(s->col);
#if SDD_D == 2
    free(s->bmax);
#else
    free(s->dtop);
#endif
    for (int a = 0; a < SDD_D; a++)
        free(s->p[a]);
    free(s->nb);
    free(s->rel);
    free(s->bw);
    free(s->ord);
    free(s->dec);
    cache_free(s);
    free(s->pend);
    SDD_FN(share)(s, 0); /* (frees the retired blocks and the pool) */
    free(s->ret);
    free(s->dr);
    free(s);
}

void SDD_FN(clear)(SDD_T *s)
{
    for (size_t i = 0; i < s->ncol; i++) {
        s->col[i].n = 0;
        s->col[i].top = -INFINITY;
    }
#if SDD_D == 2
    for (size_t i = 0; i < SDD_NBLK(s->nc); i++)
        s->bmax[i] = -INFINITY;
#else
    for (size_t i = 0; i < s->ncol; i++)
        s->dtop[i] = -INFINITY;
#endif
    s->n = 0;
    s->zmax = -INFINITY;
    s->dmin_ok = 0;
}

size_t SDD_FN(count)(const SDD_T *s) { return s->n; }

double SDD_FN(top)(const SDD_T *s)
{
    double z;
    __atomic_load(&s->zmax, &z, __ATOMIC_RELAXED);
    return z;
}

double SDD_FN(period)(const SDD_T *s) { return s->L; }

void SDD_FN(position)(const SDD_T *s, size_t i, double p[SDD_D])
{
    for (int a = 0; a < SDD_D; a++)
        p[a] = s->p[a][i];
}

static fs_status reserve_n(SDD_T *s, size_t need, fs_error *e)
{
    if (need <= s->cap)
        return FS_OK;
    size_t nc = s->cap;
    while (nc < need)
        nc *= 2;
    int ok = 1;
    for (int a = 0; a < SDD_D; a++) {
        double *x = realloc(s->p[a], nc * sizeof(double));
        if (x)
            s->p[a] = x;
        else
            ok = 0;
    }
    if (!ok)
        return fs_fail(e, FS_ENOMEM, "out of memory for %zu fixed " SDD_NOUN "s", nc);
    s->cap = nc;
    return FS_OK;
}

/* A fixed particle's centre must be finite and on or above the floor, and
 * the sediment must have room for `more` particles. */
static fs_status fixed_ok(const SDD_T *s, const double p[SDD_D], size_t more, fs_error *e)
{
    int finite = 1;
    for (int a = 0; a < SDD_D; a++)
        finite = finite && isfinite(p[a]);
    if (!finite || p[SDD_Z] < 0.5 - 1e-9)
#if SDD_D == 3
        return fs_fail(e, FS_EINVAL,
                       "fixed sphere at (%g, %g, %g): needs finite x, y and "
                       "z >= 1/2",
                       p[0], p[1], p[2]);
#else
        return fs_fail(e, FS_EINVAL, "fixed disk at (%g, %g): needs finite x and z >= 1/2", p[0],
                       p[1]);
#endif
    if (s->n + more > UINT32_MAX - 1)
        return fs_fail(e, FS_EINVAL, "the sediment holds at most %u " SDD_NOUN "s", UINT32_MAX - 1);
    return FS_OK;
}

/* Particle s->n at (h, z) into the centres and the top height. */
static inline void put_centre(SDD_T *s, const double *h, double z)
{
    for (int a = 0; a < SDD_D - 1; a++)
        s->p[a][s->n] = h[a];
    s->p[SDD_Z][s->n] = z;
    s->n++;
    if (z > s->zmax) /* (read by the views of a shared sediment meanwhile) */
        __atomic_store(&s->zmax, &z, __ATOMIC_RELAXED);
}

/* Does a search whose lowest height is bottom lie wholly above the top of
 * the sediment, so that it finds nothing?  A view records the lowest such
 * bottom (its settling's result depends on no particle reaching it). */
static inline int above_top(const SDD_T *s, double bottom)
{
    if (!(bottom > s->zmax))
        return 0;
    if (s->rd && bottom < s->rd->zlow)
        s->rd->zlow = bottom;
    return 1;
}

fs_status SDD_FN(add_fixed)(SDD_T *s, const double p[SDD_D], fs_error *e)
{
    FS_ASSERT(!s->shared); /* (it may replace a block a view reads: commit_shared does that) */
    fs_status rc = fixed_ok(s, p, 1, e);
    if (rc || (rc = reserve_n(s, s->n + 1, e)))
        return rc;
    double h[SDD_D - 1], z = p[SDD_Z];
    for (int a = 0; a < SDD_D - 1; a++)
        h[a] = fs_sdd_wrap(p[a], s->L);
    sdd_col *c = &s->col[col_of(s, h)];
    rc = col_reserve(c, c->n + 1, e);
    if (rc)
        return rc;
    col_put(c->zh, c->n, z, h, (uint32_t)s->n); /* (the column stays sorted) */
    c->n++;
    c->top = CZ(c, c->n - 1);
#if SDD_D == 2
    blk_raise(s->bmax, (size_t)(c - s->col), c->top);
#else
    dtop_raise(s, (size_t)(c - s->col), c->top);
#endif
    put_centre(s, h, z);
    s->dmin_ok = 0;
    return FS_OK;
}

static int nb_grow(SDD_T *s)
{
    size_t nc = 2 * s->nbcap;
    sdd_nb *nb = realloc(s->nb, nc * sizeof *nb);
    if (!nb)
        return 0;
    s->nb = nb;
    s->nbcap = nc;
    return 1;
}

/* Is the centre q horizontally outside the box b (low and high end per axis)? */
static int out_of_box(const double q[SDD_D], const double *b)
{
    for (int a = 0; a < SDD_D - 1; a++)
        if (q[a] < b[2 * a] || q[a] > b[2 * a + 1])
            return 1;
    return 0;
}

/* The entries of column c and their count as a settling on s reads them: a
 * view (which may run while a commit writes, sdd_parallel.c) between two
 * reads of the column's version, a sediment (the only writer of its
 * columns) plainly. */
static inline const double *col_read(const SDD_T *s, const sdd_col *c, uint32_t *n)
{
    if (!s->is_view) {
        *n = c->n;
        return c->zh;
    }
    for (unsigned k = 1;; k++) {
        uint32_t v = __atomic_load_n(&c->ver, __ATOMIC_ACQUIRE);
        const double *zh = __atomic_load_n(&c->zh, __ATOMIC_ACQUIRE);
        uint32_t cn = __atomic_load_n(&c->n, __ATOMIC_ACQUIRE);
        if ((v & 1) == 0 && __atomic_load_n(&c->ver, __ATOMIC_RELAXED) == v) {
            *n = cn;
            return zh;
        }
        /* a commit is publishing this column (a few stores), unless its
         * thread lost the core meanwhile */
        fs_sdd_spin_pause();
        if (k % 1024 == 0)
            sched_yield();
    }
}

/* Gather the fixed particles (index < nlimit) of one column (image shift sh,
 * offsets o = sh L) whose centre lies within r of p (r2 = r r) and, when b,
 * inside the box b; zlo, zhi: the heights searched. */
static fs_status gather_col(SDD_T *s, const sdd_col *c, const int *sh, const double *o,
                            const int32_t *cell, const double p[SDD_D], double r2, double zlo,
                            double zhi, const double *b, size_t nlimit)
{
    /* the first height >= zlo: the top is one (the caller tested it), and a
     * query near the surface meets the first within a few steps down; deeper
     * ones search the rest */
    uint32_t n;
    const double *zh = col_read(s, c, &n);
    if (n == 0)
        return FS_OK;
    uint32_t i = n - 1;
    for (int k = 0; k < 4 && i > 0 && zh[SDD_E * (size_t)(i - 1)] >= zlo; k++)
        i--;
    if (i > 0 && zh[SDD_E * (size_t)(i - 1)] >= zlo)
        i = fs_sdd_zsearch_stride(zh, SDD_E, i, zlo, 0);
    for (; i < n && zh[SDD_E * (size_t)i] <= zhi; i++) {
        double q[SDD_D];
        for (int a = 0; a < SDD_D - 1; a++)
            q[a] = zh[SDD_E * (size_t)i + 1 + a] + o[a];
        q[SDD_Z] = zh[SDD_E * (size_t)i];
        double ev[SDD_D];
        for (int a = 0; a < SDD_D; a++)
            ev[a] = p[a] - q[a];
        if (geom_dot(ev, ev) > r2)
            continue;
        const uint32_t id = ent_id(zh, i);
        if (id >= nlimit)
            continue;
        if (b && out_of_box(q, b))
            continue;
        if (s->nbn == s->nbcap && !nb_grow(s))
            return FS_ENOMEM;
        /* (element copies, not memcpy: a byte copy may alias everything and
         * makes the compiler reload the loop's state after each one) */
        sdd_nb *nb = &s->nb[s->nbn++];
        nb->j = id;
        for (int a = 0; a < SDD_D - 1; a++) {
            nb->sh[a] = sh[a];
            nb->cell[a] = cell[a];
        }
        for (int a = 0; a < SDD_D; a++)
            nb->q[a] = q[a];
    }
    return FS_OK;
}

#if SDD_D == 3
/* Half the width of the chord that the disc of radius sqrt(r2) about p cuts
 * from the row iy of cells (0 when it only touches it). */
static inline double row_halfwidth(const SDD_T *s, const double p[SDD_D], double r2, long iy)
{
    double ylo = iy * s->cs, yhi = ylo + s->cs;
    double dy = p[1] < ylo ? ylo - p[1] : (p[1] > yhi ? p[1] - yhi : 0);
    double h2 = r2 - dy * dy;
    return sqrt(h2 > 0 ? h2 : 0);
}
#endif

#if SDD_D == 2
/* Does the top of a block holding one of the columns ix0 .. ix1 (unwrapped)
 * reach zlo? */
static inline int blk_reach(const SDD_T *s, long ix0, long ix1, double zlo)
{
    for (long ix = ix0; ix <= ix1;) {
        int sh;
        const int cx = fs_sdd_wrap_cell(ix, s->nc, &sh);
        double top;
        __atomic_load(&s->bmax[cx / SDD_BLKW], &top, __ATOMIC_RELAXED);
        if (!(top < zlo))
            return 1;
        /* the next block, or the first column after the wrap */
        const int ahead = SDD_BLKW - cx % SDD_BLKW;
        ix += ahead < s->nc - cx ? ahead : s->nc - cx;
    }
#ifdef FS_ASSERTIONS
    for (long ix = ix0; ix <= ix1; ix++) { /* (checking builds: every column below) */
        int sh;
        FS_ASSERT(col_top(&s->col[fs_sdd_wrap_cell(ix, s->nc, &sh)]) < zlo);
    }
#endif
    return 0;
}
#endif

/* Gather into s->nb the images of the fixed particles (index < nlimit) whose
 * centre lies within distance r of p, cut to the box b (low and high end per
 * axis) when b is not NULL: columns within r horizontally, heights by binary
 * search, then the exact ball test. */
#if SDD_D == 3
/* A column that passed gather()'s top test, to be searched. */
typedef struct sdd_gcol {
    const sdd_col *c;
    int sh[2];
    int32_t cell[2];
} sdd_gcol;
#define SDD_GPEND 32

/* Search the n columns of g in turn (gather_col). */
static fs_status gather_flush(SDD_T *s, const sdd_gcol *g, int n, const double p[SDD_D], double r2,
                              double zlo, double zhi, const double *b, size_t nlimit)
{
    for (int k = 0; k < n; k++) {
        const double o[2] = {g[k].sh[0] * s->L, g[k].sh[1] * s->L}; /* (as gather's) */
        if (gather_col(s, g[k].c, g[k].sh, o, g[k].cell, p, r2, zlo, zhi, b, nlimit))
            return FS_ENOMEM;
    }
    return FS_OK;
}
#endif

static fs_status gather(SDD_T *s, const double p[SDD_D], double r, const double *b, size_t nlimit)
{
    s->nbn = 0;
    const double zlo = b ? b[2 * SDD_Z] : p[SDD_Z] - r, zhi = b ? b[2 * SDD_Z + 1] : p[SDD_Z] + r;
    const double r2 = r * r;
    int sh[2] = {0, 0};
#if SDD_D == 2
    const double L = s->L;
    double o[2] = {0, 0};
#endif
    size_t row = 0;
    long iy0 = 0, iy1 = 0;
#if SDD_D == 3
    iy0 = fs_sdd_floor((b ? b[2] : p[1] - r) * s->inv_cs);
    iy1 = fs_sdd_floor((b ? b[3] : p[1] + r) * s->inv_cs);
#endif
    int32_t cell[2] = {0, 0};
    const int noting = s->rd != NULL;
#if SDD_D == 3
    /* the columns that pass the top test are listed first (without a branch
     * on the test: its outcome is hard to predict), then searched in the
     * same order */
    sdd_gcol pend[SDD_GPEND + 1];
    int np = 0;
#endif
    for (long iy = iy0; iy <= iy1; iy++) {
        double hw = r;
#if SDD_D == 3
        /* the cells of this row that the disc of radius r reaches */
        hw = row_halfwidth(s, p, r2, iy);
        row = (size_t)fs_sdd_wrap_cell(iy, s->nc, &sh[1]) * (size_t)s->nc;
        cell[1] = (int32_t)iy;
#endif
        long ix0 = fs_sdd_floor((b ? b[0] : p[0] - hw) * s->inv_cs);
        long ix1 = fs_sdd_floor((b ? b[1] : p[0] + hw) * s->inv_cs);
#if SDD_D == 2
        /* no column reaches zlo when no block of the range does: asked of
         * a ball (a cluster's queries, most of them above the surface; a
         * box is a single particle's, deep in it) on a sediment (a view
         * notes every column of the range) */
        if (!noting && !b && !blk_reach(s, ix0, ix1, zlo))
            return FS_OK;
#endif
        /* in runs of columns between wraps of the cell */
        for (long ix = ix0; ix <= ix1;) {
            const int cx = fs_sdd_wrap_cell(ix, s->nc, &sh[0]);
            const long end = ix1 - ix < s->nc - cx ? ix1 : ix + (s->nc - cx - 1);
            const sdd_col *rc = s->col + row + cx; /* (rc[j - ix]: column j) */
#if SDD_D == 2
            o[0] = sh[0] * L;
#endif
            for (long j = ix; j <= end; j++) {
                if (noting)
                    note_col(s, row + (size_t)(cx + (j - ix)));
#if SDD_D == 3
                /* (the bottom of a column is cold memory: test only its top;
                 * an empty column's is -inf) */
                pend[np] = (sdd_gcol){
                    .c = &rc[j - ix], .sh = {sh[0], sh[1]}, .cell = {(int32_t)j, cell[1]}};
                np += !(col_top(&rc[j - ix]) < zlo);
                if (np == SDD_GPEND) {
                    if (gather_flush(s, pend, np, p, r2, zlo, zhi, b, nlimit))
                        return FS_ENOMEM;
                    np = 0;
                }
#else
                /* (2D: a run of few columns, each searched at once) */
                if (col_top(&rc[j - ix]) < zlo)
                    continue;
                cell[0] = (int32_t)j;
                if (gather_col(s, &rc[j - ix], sh, o, cell, p, r2, zlo, zhi, b, nlimit))
                    return FS_ENOMEM;
#endif
            }
            ix = end + 1;
        }
    }
#if SDD_D == 3
    return gather_flush(s, pend, np, p, r2, zlo, zhi, b, nlimit);
#else
    return FS_OK;
#endif
}

/* ------------------------------------------------- candidates reused */

/* A cluster particle queries balls about nearly the same place at every event
 * and every step of a roll, while the sediment does not change during one
 * settling.  So the first query of particle k gathers a ball SDD_CACHE_GROW
 * wider and keeps its list (sdd_cache); a later query whose ball lies inside
 * it, SDD_CACHE_SAFE to spare, is answered by picking from that list.  Why
 * the answer is gather()'s own list: every image within r of p lies within
 * R - SDD_CACHE_SAFE of c, so the wide gather found it (its cell, heights and
 * ball test all hold with that much room, far above rounding); cache_pick
 * applies to each kept image exactly the tests gather() applies for (p, r)
 * (the cells it visits, the heights, the ball test computed the same way;
 * the index bound is the same in one settling); and gather()'s order
 * (unwrapped cell row, cell, height) is kept by picking in the stored order.
 * The wide gather notes every column it reads; an image a narrower query
 * could return lies in one of them, so the columns noted still hold all that
 * can change the result. */
#define SDD_CACHE_GROW 0.25
#define SDD_CACHE_SAFE 1e-6
#define SDD_CACHE_ROOM 1e-4 /* spare radius of a kept ball, above SDD_CACHE_SAFE */

/* Does the kept ball of pc hold the ball of radius r about p, with room? */
static inline int cache_covers(const sdd_cache *pc, const double p[SDD_D], double r)
{
    double ev[SDD_D], room = pc->R - r - SDD_CACHE_SAFE;
    for (int a = 0; a < SDD_D; a++)
        ev[a] = p[a] - pc->c[a];
    /* (without branches: the outcome is hard to predict) */
    return (pc->ok != 0) & (room > 0) & (geom_dot(ev, ev) <= room * room);
}

/* Keep the list s->nb holds as the ball of radius R about c. */
static fs_status cache_keep(SDD_T *s, sdd_cache *pc, const double c[SDD_D], double R)
{
    pc->ok = 0;
    if (s->nbn > pc->cap) {
        uint32_t nc = pc->cap ? pc->cap : 32;
        while (nc < s->nbn)
            nc *= 2;
        sdd_nb *nb = realloc(pc->nb, nc * sizeof *nb);
        if (!nb)
            return FS_ENOMEM;
        pc->nb = nb;
        pc->cap = nc;
    }
    if (s->nbn) /* (pc->nb may still be NULL) */
        memcpy(pc->nb, s->nb, s->nbn * sizeof *s->nb);
    pc->n = (uint32_t)s->nbn;
    memcpy(pc->c, c, sizeof pc->c);
    pc->R = R;
    pc->ok = 1;
    return FS_OK;
}

/* s->nb = the images of pc that gather(s, p, r, NULL, .) would return. */
static void pick_from(SDD_T *s, const sdd_cache *pc, const double p[SDD_D], double r)
{
    s->nbn = 0;
    const double zlo = p[SDD_Z] - r, zhi = p[SDD_Z] + r, r2 = r * r;
    long iy0 = 0, iy1 = 0, ix0 = 0, ix1 = 0, iyr = 0;
    int have = 0; /* ix0, ix1: the cells gather() visits in row iyr */
    int rows = 0; /* iy0, iy1 set (at the first image in the ball) */
    for (uint32_t i = 0; i < pc->n; i++) {
        const sdd_nb *nb = &pc->nb[i];
        if (nb->q[SDD_Z] < zlo || nb->q[SDD_Z] > zhi)
            continue;
        double ev[SDD_D];
        for (int a = 0; a < SDD_D; a++)
            ev[a] = p[a] - nb->q[a];
        if (geom_dot(ev, ev) > r2)
            continue;
        if (SDD_D == 3 && !rows) { /* (in 2D one row, 0) */
            iy0 = fs_sdd_floor((p[1] - r) * s->inv_cs);
            iy1 = fs_sdd_floor((p[1] + r) * s->inv_cs);
            rows = 1;
        }
        long iy = SDD_D == 3 ? nb->cell[SDD_D - 2] : 0;
        if (iy < iy0 || iy > iy1)
            continue;
        if (!have || iy != iyr) {
            double hw = r;
#if SDD_D == 3
            hw = row_halfwidth(s, p, r2, iy);
#endif
            ix0 = fs_sdd_floor((p[0] - hw) * s->inv_cs);
            ix1 = fs_sdd_floor((p[0] + hw) * s->inv_cs);
            iyr = iy;
            have = 1;
        }
        if (nb->cell[0] < ix0 || nb->cell[0] > ix1)
            continue;
        s->nb[s->nbn++] = *nb; /* (no more than pc holds: s->nb held them) */
    }
}

#ifdef FS_ASSERTIONS
/* (checking builds) s->nb holds what gather(s, p, r, NULL, nlimit) returns. */
static void cache_check(SDD_T *s, const double p[SDD_D], double r, size_t nlimit)
{
    size_t n = s->nbn;
    sdd_nb *got = malloc((n ? n : 1) * sizeof *got);
    if (!got)
        return;
    memcpy(got, s->nb, n * sizeof *got);
    if (gather(s, p, r, NULL, nlimit) == FS_OK) {
        FS_ASSERT(s->nbn == n);
        for (size_t i = 0; i < n; i++)
            FS_ASSERT(same_image(&got[i], s->nb[i].j, s->nb[i].sh) &&
                      memcmp(got[i].q, s->nb[i].q, sizeof got[i].q) == 0);
    }
    free(got);
}
#endif

/* s->nb = what gather(s, p, r, NULL, nlimit) returns, picked from pc (which
 * covers the ball): the same tests, in the same order (checking builds
 * compare it with gather's own). */
static inline void cache_pick(SDD_T *s, const sdd_cache *pc, const double p[SDD_D], double r,
                              size_t nlimit)
{
    /* (an empty list, common, without the call) */
    if (pc->n == 0)
        s->nbn = 0;
    else
        pick_from(s, pc, p, r);
#ifdef FS_ASSERTIONS
    cache_check(s, p, r, nlimit);
#else
    (void)nlimit;
#endif
}


/* s->nb = gather(s, p, r, NULL, nlimit) for particle k of a cluster: from
 * its kept list when that covers the ball, else from the ball of radius fr
 * about fc (which holds it), gathered and kept now. */
static inline fs_status gather_kept(SDD_T *s, int k, const double p[SDD_D], double r,
                                    const double fc[SDD_D], double fr, size_t nlimit)
{
    sdd_cache *pc = &s->pc[k];
    if (cache_covers(pc, p, r)) {
        cache_pick(s, pc, p, r, nlimit);
        return FS_OK;
    }
    /* (3D: a kept ball that holds nothing, by the dilated tops, is kept
     * empty without the gather; checking builds gather and assert it.  Asked
     * when the particle's last kept list was empty, or it has none: one that
     * held something was near the sediment, and usually still is) */
    int empty = 0;
#if SDD_D == 3
    empty = (!pc->ok || pc->n == 0) && dtop_clear(s, fc, fr);
#endif
    if (empty) {
#ifdef FS_ASSERTIONS
        if (gather(s, fc, fr, NULL, nlimit) == FS_OK)
            FS_ASSERT(s->nbn == 0);
#endif
        s->nbn = 0;
    } else if (gather(s, fc, fr, NULL, nlimit)) {
        return FS_ENOMEM;
    }
    if (cache_keep(s, pc, fc, fr))
        return FS_ENOMEM;
    if (!cache_covers(pc, p, r)) /* (not with the callers' balls) */
        return gather(s, p, r, NULL, nlimit);
    cache_pick(s, pc, p, r, nlimit);
    return FS_OK;
}

/* --------------------------------------------------------- pose, vectors */

static void update_rel(sdd_state *d) { geom_pose_rel(&d->pose, d->body, d->m, d->rel); }

/* Vector from fixed image q to cluster particle k. */
static void pair_vec(const sdd_state *d, int k, const double q[SDD_D], double v[SDD_D])
{
    for (int a = 0; a < SDD_D; a++)
        v[a] = (d->t[a] - q[a]) + d->rel[SDD_D * k + a];
}

/* Centre of cluster particle k, and the lowest height of them all. */
static void particle_pos(const sdd_state *d, int k, double p[SDD_D])
{
    for (int a = 0; a < SDD_D; a++)
        p[a] = d->t[a] + d->rel[SDD_D * k + a];
}

static double lowest_z(const sdd_state *d)
{
    double z = INFINITY;
    for (int k = 0; k < d->m; k++) {
        double zk = d->t[SDD_Z] + d->rel[SDD_D * k + SDD_Z];
        z = zk < z ? zk : z;
    }
    return z;
}

/* Forget that the last motion left particle k alone (sdd_cache.alone): at
 * the start of every settling, placement and motion, before roll_sweep or
 * do_fall marks it again (2D only: nothing marks a 3D particle). */
static inline void alone_clear(sdd_state *d, int k)
{
#if SDD_D == 2
    d->s->pc[k].alone = 0;
#else
    (void)d;
    (void)k;
#endif
}

/* Record that s->nb holds the ball of radius r about c cut to the box b. */
static void remember(sdd_state *d, const double c[SDD_D], double r, const double *b)
{
    memcpy(d->lastc, c, sizeof d->lastc);
    d->lastr = r;
    memcpy(d->lastb, b, sizeof d->lastb);
    d->lastok = 1;
}

/* Particle k on the circle of the motion: a + w_par u + wp cos + uw sin. */
static void decompose(const sdd_state *d, const sdd_motion *mo, int k, double *wpar,
                      double wp[SDD_D], double uw[SDD_D])
{
    double w[SDD_D];
    for (int a = 0; a < SDD_D; a++)
        w[a] = (d->t[a] - mo->a[a]) + d->rel[SDD_D * k + a];
    geom_perp(mo, w, wpar, wp, uw);
}

/* Particle k's circle in the roll under way, as do_roll decomposed it into
 * s->dec (decompose() of the same state and motion: the same numbers). */
static inline void circle_of(const sdd_state *d, int k, double *wpar, const double **wp,
                             const double **uw)
{
    const double *dk = d->s->dec + SDD_DEC * k;
    *wpar = dk[0];
    *wp = dk + 1;
    *uw = dk + 1 + SDD_D;
}

/* E3: the angle at which the centre of mass is lowest on its circle. */
static double bottom(const sdd_state *d, const sdd_motion *mo)
{
    double w[SDD_D], wpar, wp[SDD_D], uw[SDD_D];
    for (int a = 0; a < SDD_D; a++)
        w[a] = d->t[a] - mo->a[a];
    geom_perp(mo, w, &wpar, wp, uw);
    double th = fs_atan2(uw[SDD_Z], wp[SDD_Z]) + 3.14159265358979323846264338327950;
    return th >= FS_SDD_TWO_PI ? th - FS_SDD_TWO_PI : th;
}

/* ------------------------------------------------------------- contacts */

/* Does the region s->nb holds cover the ball of radius r about p? */
static int last_covers(const sdd_state *d, const double p[SDD_D], double r)
{
    double dd = 0;
    for (int a = 0; a < SDD_D; a++) {
        double ea = p[a] - d->lastc[a];
        dd = a ? dd + ea * ea : ea * ea;
        if (p[a] - r < d->lastb[2 * a] || p[a] + r > d->lastb[2 * a + 1])
            return 0;
    }
    return sqrt(dd) + r <= d->lastr;
}

/* Record the contact of cluster particle k with the fixed image nb. */
static void add_contact(sdd_state *d, int k, const sdd_nb *nb)
{
    d->c[d->ncon].k = k;
    d->c[d->ncon].f = *nb;
    int gi;
    for (gi = 0; gi < d->ng; gi++)
        if (same_image(&d->g[gi].f, nb->j, nb->sh))
            break;
    if (gi == d->ng) {
        d->g[gi].f = *nb;
        d->g[gi].mask = 0;
        d->ng++;
    }
    d->g[gi].mask |= UINT64_C(1) << d->ncon;
    d->ncon++;
}

static fs_status find_contacts(sdd_state *d)
{
    SDD_T *s = d->s;
    double ec = d->par->eps_c, r = 1 + ec;
    d->ncon = 0;
    d->ng = 0;
    d->ground = 0;
    d->overflow = 0;
    /* just placed: the footprint's columns (noted) put every fixed particle
     * near the cluster 3/2 below its lowest particle, and the others lie 3/2
     * away horizontally: no contact, no ground (checking builds search and
     * assert it).  A single particle too: its search would gather a ball of
     * radius 1 + eps_c inside those columns, find nothing and keep nothing
     * (lastok stays 0, as place() left it). */
    const int fresh = d->released;
    d->released = 0;
#ifndef FS_ASSERTIONS
    if (fresh)
        return FS_OK;
#endif
    int reused = 0;
    for (int k = 0; k < d->m; k++) {
        /* (the motion just made left it alone: nothing near) */
#if SDD_D == 2
        const int alone = s->pc[k].alone;
#endif
        double p[SDD_D];
        particle_pos(d, k, p);
        if (p[SDD_Z] <= 0.5 + ec) {
            FS_ASSERT(!fresh);
            d->ground = 1; /* sticky: the contacts do not matter any more */
            d->ncon = 0;
            d->ng = 0;
            d->lastok = 0;
            return FS_OK;
        }
        /* (the checking builds' search of a fresh cluster records nothing: it
         * must not make the settling stale where the release builds' does not) */
        if (fresh ? p[SDD_Z] - r > s->zmax : above_top(s, p[SDD_Z] - r))
            continue;
#if SDD_D == 2
#ifndef FS_ASSERTIONS
        if (alone)
            continue;
#endif
#endif
        int reuse = d->lastok && d->m == 1 && last_covers(d, p, r);
        fs_status rc = FS_OK;
        if (d->m > 1)
            rc = gather_kept(s, k, p, r, p, r + SDD_CACHE_GROW, d->nlimit);
        else if (!reuse)
            rc = gather(s, p, r, NULL, d->nlimit);
        if (rc)
            return rc;
        reused = reuse;
        for (size_t i = 0; i < s->nbn; i++) {
            /* the vertical component alone beyond r: dd adds non-negative terms
             * to its square (rounding is monotonic), so dd > r r too */
            const double *q = s->nb[i].q;
            double vz = (d->t[SDD_Z] - q[SDD_Z]) + d->rel[SDD_D * k + SDD_Z];
            if (vz * vz > r * r)
                continue;
            double v[SDD_D];
            pair_vec(d, k, q, v);
            double dd = geom_dot(v, v);
            if (dd > r * r)
                continue;
#if SDD_D == 2
            FS_ASSERT(!alone);
#endif
            if (d->st && sqrt(dd) < d->st->min_dist)
                d->st->min_dist = sqrt(dd);
            if (d->ncon == SDD_MAXC) {
                d->overflow = 1;
                continue;
            }
            add_contact(d, k, &s->nb[i]);
        }
    }
    FS_ASSERT(!fresh || (d->ncon == 0 && !d->overflow));
    /* s->nb still holds the last region only when it was reused (one particle) */
    d->lastok = d->m == 1 && reused;
    return FS_OK;
}

/* Index of the contact of particle k with the image (j, sh), or -1. */
static int contact_index(const sdd_state *d, int k, uint32_t j, const int *sh)
{
    for (int i = 0; i < d->ncon; i++)
        if (d->c[i].k == k && same_image(&d->c[i].f, j, sh))
            return i;
    return -1;
}

/* fs_sdd_down_cross for the events of a roll: a single sphere asks with its
 * one circle's (A, B) for each support contact and disconnect event, so it
 * reuses R and the angle (fs_sdd_down_cross_memo); elsewhere the memo would
 * rarely hit. */
static inline double event_cross(const sdd_state *d, double A, double B, double C)
{
    if (SDD_D == 3 && d->m == 1)
        return fs_sdd_down_cross_memo(&d->s->dcm, A, B, C);
    return fs_sdd_down_cross(A, B, C);
}

/* ------------------------------------------------------------ motions */

/* classify() under the fall, v = -e_z, with the operations whose results
 * differ: vv = 1 and fpp = vv exactly; vn = v.n = -n_z (the products with the
 * zero components add zeros, which can change only the sign of a zero vn, and
 * every use of vn and cs = vn / sqrt(nn) is a comparison, blind to it);
 * vv nn = nn and vn vn / fpp = vn vn exactly. */
static int classify_fall(const sdd_state *d, const sdd_contact *c)
{
    double n[SDD_D];
    pair_vec(d, c->k, c->f.q, n);
    double nn = geom_dot(n, n), vn = -n[SDD_Z];
    double cs = vn / sqrt(nn);
    if (cs > d->par->eps_open)
        return 1;
    if (cs < -d->par->eps_open)
        return -1;
    if (vn >= 0)
        return 2;
    double fmin = nn - vn * vn;
    return fmin >= 1 - 1e-10 ? 2 : -2;
}

/* Classify contact c under the motion:  1 opens (first order),  2 opens at second
 * order (tangential), 3 stays closed exactly (3D: its fixed centre lies on the
 * rotation's axis), -1 closes, -2 tangential but closes or dips too deep,
 * -3 the particle does not move. */
static inline int classify(const sdd_state *d, const sdd_motion *mo, const sdd_contact *c)
{
    if (mo->type == MO_FALL)
        return classify_fall(d, c);
    double n[SDD_D], v[SDD_D], w[SDD_D];
    pair_vec(d, c->k, c->f.q, n);
    for (int a = 0; a < SDD_D; a++)
        w[a] = (d->t[a] - mo->a[a]) + d->rel[SDD_D * c->k + a];
    geom_velocity(mo, w, v);
    double vv = geom_dot(v, v), nn = geom_dot(n, n);
    if (vv < 1e-28)
        return -3;
    double vn = geom_dot(v, n);
    double cs = vn / sqrt(vv * nn);
    if (cs > d->par->eps_open)
        return 1;
    if (cs < -d->par->eps_open)
        return -1;
    /* A fixed centre on the axis keeps its distance to every point of the
     * cluster: the contact is held exactly, as a support's is (a rod rolling
     * about a rod it lies along; the second order below would be rounding
     * noise there, and the settling and --check could disagree). */
    if (geom_on_axis(mo, c->f.q))
        return 3;
    /* second order: f(theta) = |n|^2 + 2 vn theta + fpp theta^2 */
    double fpp = vv + geom_accel_n(mo, w, v, n);
    if (!(fpp > 0))
        return -2;
    if (vn >= 0)
        return 2;
    double fmin = nn - vn * vn / fpp;
    return fmin >= 1 - 1e-10 ? 2 : -2;
}

typedef struct sdd_cand {
    sdd_motion mo;
    int adm;
    uint64_t sup;   /* contacts of its support groups */
    uint64_t block; /* contacts that forbid it */
    uint64_t tang;  /* blocking contacts that are tangential (-2) */
    uint64_t open;  /* contacts it opens at first order (1) */
} sdd_cand;

/* The contacts of the motion's support groups. */
static uint64_t support_mask(const sdd_state *d, const sdd_motion *mo)
{
    return (mo->ga >= 0 ? d->g[mo->ga].mask : 0) | (mo->gb >= 0 ? d->g[mo->gb].mask : 0);
}

static inline void evaluate(const sdd_state *d, sdd_cand *cd)
{
    cd->sup = support_mask(d, &cd->mo);
    cd->block = 0;
    cd->tang = 0;
    cd->open = 0;
    for (int i = 0; i < d->ncon; i++) {
        uint64_t bit = UINT64_C(1) << i;
        if (cd->sup & bit)
            continue;
        int cl = classify(d, &cd->mo, &d->c[i]);
        if (cl == 1)
            cd->open |= bit;
        if (cl < 0) {
            cd->block |= bit;
            if (cl == -2)
                cd->tang |= bit;
        }
    }
    cd->adm = cd->block == 0;
}

#if SDD_D == 3
#define SDD_NCAND (1 + SDD_MAXG + SDD_MAXG * (SDD_MAXG - 1) / 2)
#else
#define SDD_NCAND (1 + SDD_MAXG)
#endif

/* The candidate motions: the fall, M1 about each support group (and M2 about
 * each pair in 3D) that descends (c); the degenerate ones (centre of mass
 * exactly above the pivot or axis) apart (deg), for a tilt. */
typedef struct sdd_cands {
    sdd_cand c[SDD_NCAND], deg[SDD_NCAND];
    int nc, nd;
} sdd_cands;

/* File motion mo as geom_roll1/2 judged it (r). */
static void cand_add(sdd_cands *cs, const sdd_motion *mo, int r, double eg)
{
    if (r == 0 && mo->g < -eg)
        cs->c[cs->nc++].mo = *mo;
    else if (r == 1)
        cs->deg[cs->nd++].mo = *mo;
}

/* A roll about the fixed image of group ga (and gb for M2), before the
 * geometry sets its axis and steepness. */
static sdd_motion motion_on(const sdd_state *d, int type, int ga, int gb)
{
    sdd_motion mo = {.type = type, .ga = ga, .gb = gb};
    memcpy(mo.a, d->g[ga].f.q, sizeof mo.a);
    return mo;
}

static void candidates(const sdd_state *d, sdd_cands *cs)
{
    double eg = d->par->eps_g;
    memset(&cs->c[0].mo, 0, sizeof cs->c[0].mo);
    cs->c[0].mo.type = MO_FALL;
    cs->c[0].mo.ga = cs->c[0].mo.gb = -1;
    cs->c[0].mo.g = -1;
    cs->nc = 1;
    cs->nd = 0;
    int ngu = d->ng < SDD_MAXG ? d->ng : SDD_MAXG;
    for (int a = 0; a < ngu; a++) {
        sdd_motion mo = motion_on(d, MO_ROLL1, a, -1);
        cand_add(cs, &mo, geom_roll1(d->t, &mo), eg);
    }
#if SDD_D == 3
    for (int a = 0; a < ngu; a++)
        for (int b = a + 1; b < ngu; b++) {
            sdd_motion mo = motion_on(d, MO_ROLL2, a, b);
            cand_add(cs, &mo, geom_roll2(d->t, d->g[b].f.q, &mo), eg);
        }
#endif
}

/* Choose the motion (section 2).  Returns 1 with *best set (and d->opens), 0 at rest.
 * *frustrated: a steeper motion on fewer supports waits for an infinitesimal step. */
static int choose(sdd_state *d, sdd_motion *best, int *frustrated, int allow_tilt)
{
    sdd_cands cs;
    sdd_cand *cand = cs.c;
    *frustrated = 0;
    candidates(d, &cs);
    int ib = -1;
    for (int i = 0; i < cs.nc; i++) {
        evaluate(d, &cand[i]);
        if (cand[i].adm && (ib < 0 || cand[i].mo.g < cand[ib].mo.g))
            ib = i;
    }
    if (ib < 0) {
        if (!allow_tilt)
            return 0;
        /* a centre of mass balanced exactly above a support: tilt by a seeded angle */
        for (int i = 0; i < cs.nd; i++) {
            sdd_cand *cd = &cs.deg[i];
            geom_tilt(&cd->mo, d->rng);
            cd->mo.tilt = 1;
            evaluate(d, cd);
            if (cd->adm) {
                *best = cd->mo;
                d->opens = cd->open;
                return 1;
            }
        }
        return 0;
    }
    *best = cand[ib].mo;
    uint64_t sb = cand[ib].sup;
    for (int i = 0; i < cs.nc; i++) {
        const sdd_cand *y = &cand[i];
        if (i == ib || y->adm || !(y->mo.g < best->g - 1e-12))
            continue;
        /* its supports must be among the best's (a motion on fewer supports) */
        if (y->mo.ga >= 0 && y->mo.ga != best->ga && y->mo.ga != best->gb)
            continue;
        if (y->mo.gb >= 0 && y->mo.gb != best->ga && y->mo.gb != best->gb)
            continue;
        /* blocked only by contacts that the best opens, or by tangential
         * contacts of its own supports */
        uint64_t ok = ~sb | (sb & y->tang);
        if ((y->block & ~ok) == 0) {
            *frustrated = 1;
            break;
        }
    }
    d->opens = cand[ib].open; /* (its classes, as evaluate found them) */
    return 1;
}

/* -------------------------------------------------------------- motion */

/* Move the whole cluster so that contact pair (k, q) is at distance exactly 1. */
static void snap(sdd_state *d, int k, const double q[SDD_D])
{
    double v[SDD_D];
    pair_vec(d, k, q, v);
    double dn = sqrt(geom_dot(v, v));
    if (!(dn > 0.5))
        return;
    double f = (1 - dn) / dn;
    /* a snap closes a contact found within tolerance: a tiny move, never a jump */
    FS_ASSERT(fabs(1 - dn) <= d->par->eps_c + 1e-9);
    for (int a = 0; a < SDD_D; a++)
        d->t[a] += f * v[a];
}

/* The best fall found so far: its length s, the particle kb and the fixed
 * image qb that stop it (hit: a fixed particle, not the ground); all: every
 * fixed particle counts, no index test. */
typedef struct sdd_fall {
    double s;
    int kb, hit, all;
    double qb[SDD_D];
} sdd_fall;

/* The fall of particle k (at p, horizontal image shifts sh) onto the fixed
 * particles of column c, shortening the best fall f. */
static void fall_col(const sdd_state *d, const sdd_col *c, const int *sh, int k,
                     const double p[SDD_D], sdd_fall *f)
{
    const SDD_T *s = d->s;
    /* (the loop below would stop at once: nothing within reach below the best) */
    if (col_top(c) < p[SDD_Z] - f->s - 1) /* (also when empty) */
        return;
    double o[SDD_D - 1];
    for (int a = 0; a < SDD_D - 1; a++)
        o[a] = sh[a] * s->L;
    uint32_t n;
    const double *zh = col_read(s, c, &n);
    if (n == 0)
        return;
    /* from the highest particle below p_z downwards, stop below the best */
    for (uint32_t i = fs_sdd_zsearch_stride(zh, SDD_E, n, p[SDD_Z], 1); i-- > 0;) {
        double qz = zh[SDD_E * (size_t)i];
        if (qz < p[SDD_Z] - f->s - 1)
            break;
        double rho2 = 0;
        for (int a = 0; a < SDD_D - 1; a++) {
            double da = (d->t[a] - (zh[SDD_E * (size_t)i + 1 + a] + o[a])) + d->rel[SDD_D * k + a];
            rho2 += da * da;
        }
        if (rho2 >= 1)
            continue;
        uint32_t j = ent_id(zh, i);
        if (!f->all && j >= d->nlimit)
            continue;
        double dz = (d->t[SDD_Z] - qz) + d->rel[SDD_D * k + SDD_Z];
        double sv = dz - sqrt(1 - rho2);
        if (sv >= f->s)
            continue;
        if (d->ncon && contact_index(d, k, j, sh) >= 0)
            continue;
        if (sv < 0)
            sv = 0;
        f->s = sv;
        f->kb = k;
        f->hit = 1;
        for (int a = 0; a < SDD_D - 1; a++)
            f->qb[a] = zh[SDD_E * (size_t)i + 1 + a] + o[a];
        f->qb[SDD_Z] = qz;
    }
}

/* The fall of particle k (at p): the columns within 1 of it horizontally. */
static void fall_one(const sdd_state *d, int k, const double p[SDD_D], sdd_fall *f)
{
    const SDD_T *s = d->s;
    int sh[2] = {0, 0};
    size_t row = 0;
    long iy0 = 0, iy1 = 0;
    double ddy = 0;
#if SDD_D == 3
    iy0 = fs_sdd_floor((p[1] - 1) * s->inv_cs);
    iy1 = fs_sdd_floor((p[1] + 1) * s->inv_cs);
#endif
    long ix0 = fs_sdd_floor((p[0] - 1) * s->inv_cs), ix1 = fs_sdd_floor((p[0] + 1) * s->inv_cs);
    for (long iy = iy0; iy <= iy1; iy++) {
#if SDD_D == 3
        double ylo = iy * s->cs, yhi = ylo + s->cs;
        ddy = p[1] < ylo ? ylo - p[1] : (p[1] > yhi ? p[1] - yhi : 0);
        row = (size_t)fs_sdd_wrap_cell(iy, s->nc, &sh[1]) * (size_t)s->nc;
#endif
        for (long ix = ix0; ix <= ix1; ix++) {
            if (SDD_D == 3) {
                /* skip the corner cells beyond reach */
                double xlo = ix * s->cs, xhi = xlo + s->cs;
                double ddx = p[0] < xlo ? xlo - p[0] : (p[0] > xhi ? p[0] - xhi : 0);
                if (ddx * ddx + ddy * ddy >= 1)
                    continue;
            }
            int cx = fs_sdd_wrap_cell(ix, s->nc, &sh[0]);
            note_col(s, row + (size_t)cx);
            fall_col(d, &s->col[row + (size_t)cx], sh, k, p, f);
        }
    }
}

/* Fall M0 until E1 or E2.  A single disk that lands on a fixed disk gathers
 * the region it can reach rolling on it at once (geom_single_box): it serves the
 * contact search and the roll that usually follows (the same lists in the same
 * order as their own gathers, so the results do not change). */
static fs_status do_fall(sdd_state *d)
{
    SDD_T *s = d->s;
    /* first the ground (min of z - 1/2 is min z - 1/2: rounding is monotonic) */
    sdd_fall f = {.s = lowest_z(d) - 0.5, .kb = -1, .all = !s->is_view && d->nlimit >= s->n};
    for (int k = 0; k < d->m; k++) {
        alone_clear(d, k);
        double p[SDD_D];
        particle_pos(d, k, p);
#if SDD_D == 3
        /* (every column within 1 of it below the reach of the best fall:
         * fall_col's own test of each, which would return at once; checking
         * builds make the fall anyway and assert that it found nothing) */
        const int clear = d->m > 1 && dtop_below(s, p, 1, p[SDD_Z] - f.s - 1);
#ifdef FS_ASSERTIONS
        const sdd_fall f0 = f;
#else
        if (clear)
            continue;
#endif
#endif
        fall_one(d, k, p, &f);
#if SDD_D == 3 && defined(FS_ASSERTIONS)
        FS_ASSERT(!clear || (f.s == f0.s && f.kb == f0.kb));
#endif
    }
    d->t[SDD_Z] -= f.s;
    if (!f.hit)
        return FS_OK;
    /* the ground may still be the earlier one */
    double zmin = lowest_z(d);
    if (zmin <= 0.5) {
        d->t[SDD_Z] += 0.5 - zmin;
        return FS_OK;
    }
    snap(d, f.kb, f.qb);
#if SDD_D == 2
    /* a cluster's disks that no block's top reaches within 1 + eps_c (1e-6
     * to spare) are alone where the fall left them (a sediment: a view does
     * not read the blocks) */
    if (d->m > 1 && !s->rd) {
        const double room = 1 + d->par->eps_c + 1e-6;
        for (int k = 0; k < d->m; k++) {
            double p[SDD_D];
            particle_pos(d, k, p);
            const long ix0 = fs_sdd_floor((p[0] - room) * s->inv_cs);
            const long ix1 = fs_sdd_floor((p[0] + room) * s->inv_cs);
            s->pc[k].alone = !blk_reach(s, ix0, ix1, p[SDD_Z] - room);
        }
    }
#endif
    if (d->m == 1) {
        double R = 2 + 4 * d->par->eps_c, p0[SDD_D], b[2 * SDD_D];
        particle_pos(d, 0, p0);
        geom_single_box(p0, f.qb, R, 4 * d->par->eps_c, 1, b);
        if (gather(s, f.qb, R, b, d->nlimit))
            return FS_ENOMEM;
        remember(d, f.qb, R, b);
    }
    return FS_OK;
}

/* Rotate the cluster by th about the motion's axis: orientation and COM
 * ((sn, c): fs_sincos of th, which the roll has at hand).  A single
 * particle's offset from the COM is zero in every orientation (every caller
 * gives a body centred on its COM, sdd.h, which place() makes the offset),
 * and its orientation is never read: only its centre moves. */
static void rotate_state(sdd_state *d, const sdd_motion *mo, double th, double sn, double c)
{
#ifdef FS_ASSERTIONS
    double sx, cx;
    fs_sincos(th, &sx, &cx);
    FS_ASSERT(sx == sn && cx == c);
    for (int a = 0; d->m == 1 && a < SDD_D; a++)
        FS_ASSERT(d->rel[a] == 0);
#endif
    if (d->m == 1) {
        geom_rotate_com(d->t, mo, sn, c);
        return;
    }
    geom_rotate(&d->pose, d->t, mo, th, sn, c);
    update_rel(d);
}

/* Angle at which every support contact of mask is below the height of its pivot
 * (first angle > SDD_ROOT_MIN where this is newly so), or +inf. */
static double level_event(const sdd_state *d, const sdd_motion *mo, uint64_t mask, double cap)
{
    /* the height of p_k above its pivot is z[0] + z[1] cos + z[2] sin */
    double thl = 0, z[SDD_MAXC][3];
    int any_above = 0;
    for (int i = 0; i < d->ncon; i++) {
        if (!((mask >> i) & 1))
            continue;
        double wpar, b[SDD_D];
        const double *wp, *uw;
        circle_of(d, d->c[i].k, &wpar, &wp, &uw);
        geom_offset(mo, wpar, d->c[i].f.q, b); /* (2D: zero, the pivot is q) */
        z[i][0] = b[SDD_Z];
        z[i][1] = wp[SDD_Z];
        z[i][2] = uw[SDD_Z];
        if (z[i][0] + z[i][1] <= 0)
            continue;
        any_above = 1;
        double th = event_cross(d, z[i][1], z[i][2], -z[i][0]);
        if (th > thl)
            thl = th;
    }
    if (!any_above || !(thl > SDD_ROOT_MIN) || thl >= cap)
        return INFINITY;
    if ((mask & (mask - 1)) == 0)
        return thl; /* one support contact: level at thl by construction */
    /* all of them must be below (or at) the level at thl */
    double cl, sl;
    fs_sincos(thl, &sl, &cl);
    for (int i = 0; i < d->ncon; i++)
        if ((mask >> i) & 1 && z[i][0] + z[i][1] * cl + z[i][2] * sl > 1e-9)
            return INFINITY;
    return thl;
}

#if SDD_D == 3
/* Disconnect (E4) on M2: the angle at which M1 about group gk stops pushing into every
 * contact of group go (opening rate a_z (c'.d') - d'_z (c'.a) > 0). */
static double disconnect_event(const sdd_state *d, const sdd_motion *mo, int gk, int go, double cap)
{
    const double *qk = d->g[gk].f.q, *qo = d->g[go].f.q;
    double A[3] = {qo[0] - qk[0], qo[1] - qk[1], qo[2] - qk[2]};
    double cp[3] = {d->t[0] - qk[0], d->t[1] - qk[1], d->t[2] - qk[2]};
    double P = geom_dot(cp, A);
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
        double H = A[2] * geom_dot(cp, dp) / P;
        double wpar, b[3];
        const double *wp, *uw;
        circle_of(d, c->k, &wpar, &wp, &uw);
        /* d'_z(theta) = (a_z - qk_z) + wpar u_z + wp_z cos + uw_z sin */
        geom_offset(mo, wpar, qk, b);
        double base = b[2];
        double dz0 = base + wp[2];
        double th;
        if (P > 0) {
            if (dz0 < H)
                continue;
            th = event_cross(d, wp[2], uw[2], H - base);
        } else {
            if (dz0 > H)
                continue;
            th = event_cross(d, -wp[2], -uw[2], base - H);
        }
        any = 1;
        if (th > thd)
            thd = th;
    }
    if (!any || !(thd > SDD_ROOT_MIN) || thd >= cap)
        return INFINITY;
    return thd;
}
#endif

enum { EV_E1 = 1, EV_E2, EV_E3, EV_E4, EV_CAP };

/* The first event of a roll: angle, kind, the particle and fixed image of E1
 * (or the particle of E2). */
typedef struct sdd_hit {
    double th, cth, sth;
    int ev, kb;
    double qb[SDD_D];
} sdd_hit;

/* Take the event ev at th if it comes first. */
static int hit_take(sdd_hit *h, double th, int ev)
{
    if (!(th < h->th))
        return 0;
    h->th = th;
    h->ev = ev;
    return 1;
}

/* E4 of the roll before h->th: level (and disconnect on M2). */
static void roll_e4(const sdd_state *d, const sdd_motion *mo, sdd_hit *h)
{
    hit_take(h, level_event(d, mo, support_mask(d, mo), h->th), EV_E4);
#if SDD_D == 3
    if (mo->type == MO_ROLL2) {
        hit_take(h, disconnect_event(d, mo, mo->ga, mo->gb, h->th), EV_E4);
        hit_take(h, disconnect_event(d, mo, mo->gb, mo->ga, h->th), EV_E4);
    }
#endif
}

/* E1 candidates of particle k (circle wpar, wp, uw about the axis, radius r)
 * among s->nb, before angle h->th. */
static void roll_hits(const sdd_state *d, const sdd_motion *mo, int k, double wpar,
                      const double wp[SDD_D], const double uw[SDD_D], double r, sdd_hit *h)
{
    const SDD_T *s = d->s;
    const double reach2 = (r + 1.00000001) * (r + 1.00000001);
    for (size_t i = 0; i < s->nbn; i++) {
        const sdd_nb *nb = &s->nb[i];
        const double *q = nb->q;
        double b[SDD_D];
        geom_offset(mo, wpar, q, b);
        double bb = geom_dot(b, b);
        if (bb > reach2)
            continue; /* beyond reach (implies the test below, without the sqrt) */
        if (same_image(&d->g[mo->ga].f, nb->j, nb->sh) ||
            (mo->gb >= 0 && same_image(&d->g[mo->gb].f, nb->j, nb->sh)))
            continue; /* a support */
        if (d->ncon) {
            int ci = contact_index(d, k, nb->j, nb->sh);
            if (ci >= 0 && !((d->opens >> ci) & 1))
                continue; /* tangential opening: no re-entry within half a turn */
        }
        /* the circle's closest approach to q */
        if (geom_approach2(mo, b, bb, r) > 1 + 1e-9)
            continue;
        double Ac = 2 * geom_dot(b, wp), Bc = 2 * geom_dot(b, uw), Cc = 1 - bb - r * r;
        /* g = |p - q|^2 - 1 = Ac cos + Bc sin - Cc; no root in [0, th] when g >= 0
         * at both ends and its minimum is not inside (th < pi): skip the
         * trigonometry */
        double g0 = Ac - Cc, g1 = Ac * h->cth + Bc * h->sth - Cc;
        if (g0 >= 0 && g1 >= 0 &&
            !(-Bc > 0 && Ac * h->sth - Bc * h->cth < 0 && sqrt(Ac * Ac + Bc * Bc) + Cc > 0))
            continue;
        if (hit_take(h, fs_sdd_down_cross(Ac, Bc, Cc), EV_E1)) {
            fs_sincos(h->th, &h->sth, &h->cth);
            h->kb = k;
            memcpy(h->qb, q, sizeof h->qb);
        }
    }
}

/* E1 of a single particle: one region about the pivot covers the whole circle
 * (cut to the arc down to the level of the pivot when E4 ends the roll); the
 * one gathered by the fall onto this pivot serves when it covers it (any extra
 * particle it holds lies beyond reach within th, rejected by roll_hits). */
static fs_status roll_single(sdd_state *d, const sdd_motion *mo, int had, double lev, sdd_hit *h)
{
    SDD_T *s = d->s;
    double ec2 = 2 * d->par->eps_c;
    double wpar;
    const double *wp, *uw;
    circle_of(d, 0, &wpar, &wp, &uw);
    double r = sqrt(geom_dot(wp, wp));
    double R = r + 1 + ec2;
    if (above_top(s, mo->a[SDD_Z] - R))
        return FS_OK;
    double b[2 * SDD_D], p0[SDD_D];
    particle_pos(d, 0, p0);
    geom_single_box(p0, mo->a, R, ec2, lev < INFINITY && h->th <= lev, b);
    int covered = had && d->lastr >= R;
    for (int a = 0; a < SDD_D; a++)
        covered = covered && d->lastc[a] == mo->a[a] && d->lastb[2 * a] <= b[2 * a] &&
                  d->lastb[2 * a + 1] >= b[2 * a + 1];
    if (covered) {
        R = d->lastr;
        memcpy(b, d->lastb, sizeof b);
    } else if (gather(s, mo->a, R, b, d->nlimit)) {
        return FS_ENOMEM;
    }
    remember(d, mo->a, R, b);
    roll_hits(d, mo, 0, wpar, wp, uw, r, h);
    return FS_OK;
}

/* Sort ord (a permutation of the m particles) by ascending height of rel,
 * equal heights in index order, by insertion; 0 when that would take more
 * than budget moves (ord is then some permutation). */
static int height_insert(const double *rel, int m, int *ord, long budget)
{
    for (int k = 1; k < m; k++) {
        const int x = ord[k];
        const double zx = rel[SDD_D * x + SDD_Z];
        int i = k;
        while (i > 0) {
            const int y = ord[i - 1];
            const double zy = rel[SDD_D * y + SDD_Z];
            if (!(zy > zx || (zy == zx && y > x)))
                break;
            ord[i--] = y;
            if (--budget < 0) {
                ord[i] = x;
                return 0;
            }
        }
        ord[i] = x;
    }
    return 1;
}

/* The bin of height z: clamped as a double (an infinite iw, from a spread
 * below m / DBL_MAX, gives inf or NaN, which go to the last bin). */
static inline int height_bin(double z, double zlo, double iw, int m)
{
    const double x = (z - zlo) * iw;
    return x < m ? (int)x : m - 1;
}

/* ord = the particles of the cluster by ascending height of rel, equal
 * heights in index order; cnt: room for m + 1 counts; again: ord holds the
 * order of the cluster's last roll, which turned it little, so insertion
 * usually sorts it within m + 16 moves (tried first).  Otherwise a counting sort
 * into m bins of equal height (a bin index does not decrease with the
 * height), then insertion within the bins: the same order in fewer steps
 * than a merge sort.  The order is not free: two roots closer than their
 * rounding can be taken in either order by roll_hits's pruning, so the
 * sweep must meet the particles in this one. */
static void height_order(const double *rel, int m, int *ord, int *cnt, int again)
{
    if (again && height_insert(rel, m, ord, (long)m + 16))
        return;
    double zlo = INFINITY, zhi = -INFINITY;
    for (int k = 0; k < m; k++) {
        double z = rel[SDD_D * k + SDD_Z];
        zlo = z < zlo ? z : zlo;
        zhi = z > zhi ? z : zhi;
    }
    const double iw = zhi > zlo ? m / (zhi - zlo) : 0;
    for (int b = 0; b <= m; b++)
        cnt[b] = 0;
    for (int k = 0; k < m; k++)
        cnt[height_bin(rel[SDD_D * k + SDD_Z], zlo, iw, m) + 1]++;
    for (int b = 0; b < m; b++)
        cnt[b + 1] += cnt[b];
    for (int k = 0; k < m; k++)
        ord[cnt[height_bin(rel[SDD_D * k + SDD_Z], zlo, iw, m)]++] = k;
    height_insert(rel, m, ord, LONG_MAX);
}

/* The angles of a sweep's steps (arc length slen, angle step): cos and sin of
 * the current step's midpoint (c, s), of one step (cst, sst) and of half a
 * step (chs, shs) once needed, and how many steps came by rotation since the
 * last fs_sincos (n); whole: the current step is a whole one.  The midpoints
 * of whole steps lie one step apart, so after the first their cosine and sine
 * follow by angle addition, a few ulps (per step) from fs_sincos of the
 * midpoint: a step's ball is widened by a bound of the difference (slack),
 * so that it holds the ball about the exact point.  A sweep only gathers the
 * candidates that roll_hits tests, and its roots do not depend on the ball,
 * so the first hit is the same (but for two roots closer than their rounding,
 * about eps r radians, which roll_hits's pruning may take in either order). */
typedef struct sdd_sc {
    double th, s, c; /* fs_sincos(th) (th NaN: none yet) */
} sdd_sc;

typedef struct sdd_turn {
    double slen, step, c, s, cst, sst, chs, shs;
    int n, whole, have_hs;
    sdd_sc *memo; /* the last midpoint of the roll's sweeps given by fs_sincos */
} sdd_turn;

/* (c, s) turned by the angle whose cosine and sine are (cr, sr). */
static inline void turn_by(double *c, double *s, double cr, double sr)
{
    double c1 = *c * cr - *s * sr, s1 = *s * cr + *c * sr;
    *c = c1;
    *s = s1;
}

/* The cosine and sine of midpoint thm of a step (whole: th1 = th0 + step). */
static void turn_to(sdd_turn *tn, double thm, int whole)
{
    if (whole && tn->whole) {
        turn_by(&tn->c, &tn->s, tn->cst, tn->sst);
        tn->n++;
    } else {
        /* (the particles whose steps have one length share their first
         * midpoint: its sine and cosine are the same numbers) */
        sdd_sc *mz = tn->memo;
        if (thm != mz->th) {
            fs_sincos(thm, &mz->s, &mz->c);
            mz->th = thm;
        }
        tn->s = mz->s;
        tn->c = mz->c;
        tn->n = 0;
        if (whole) {
            /* the first step (a whole step follows only whole ones): its
             * midpoint is half a step, exactly, and one step is twice that */
            FS_ASSERT(thm == 0.5 * tn->step);
            tn->chs = tn->c;
            tn->shs = tn->s;
            tn->cst = 1 - 2 * tn->s * tn->s;
            tn->sst = 2 * tn->s * tn->c;
            tn->have_hs = 1;
        }
    }
    tn->whole = whole;
#ifdef FS_ASSERTIONS
    /* (checking builds) the bound that turn_slack widens the ball by */
    double sx, cx;
    fs_sincos(thm, &sx, &cx);
    FS_ASSERT(fabs(cx - tn->c) + fabs(sx - tn->s) <= 1e-13 * (tn->n + 1));
#endif
}

/* Widening of a step's ball for the rotated angles: (c, s) errs by about
 * 4e-16 per rotation and the angle by an ulp of the midpoint (< pi) per step;
 * at radius r the point moves by r times that.  1e-13 per step is about 100
 * times that bound, and 900 times the largest difference measured (1.1e-16
 * per step over 10^6 steps). */
static inline double turn_slack(const sdd_turn *tn, double r)
{
    return tn->n ? 1e-13 * r * (tn->n + 1) : 0;
}

/* The cosine and sine half a step after the current midpoint (where a whole
 * step ends). */
static void turn_half(sdd_turn *tn, double *c, double *s)
{
    if (!tn->have_hs) {
        fs_sincos(0.5 * tn->step, &tn->shs, &tn->chs);
        tn->have_hs = 1;
    }
    *c = tn->c;
    *s = tn->s;
    turn_by(c, s, tn->chs, tn->shs);
}

/* The steps of a sweep.  An arc of length l (at most, by the sweep's bound
 * when it starts) is swept in steps of arc length l / SDD_ARC_STEPS, at least
 * 1 and at most SDD_ARC_MAX, and a kept ball of a cluster reaches up to
 * SDD_STEP_AHEAD steps past the one it is gathered for (see step_gather).
 * Longer steps gather larger balls less often; the ball about a step's
 * midpoint, radius 1 + half its arc length (+ 2 eps_c), holds every place the
 * particle can touch in the step, whatever the length.  The values were
 * chosen by counting instructions of steady cycles (bench/README.md): a 2D
 * ball is a short run of columns and the sweeps of large clusters are long,
 * so 2D steps are longer and its kept balls reach further; in 3D a ball's
 * cost grows faster with its radius. */
#define SDD_ARC_STEPS 2.0
#define SDD_ARC_MAX (SDD_D == 2 ? 5.0 : 2.0)
#define SDD_STEP_AHEAD (SDD_D == 2 ? 3 : 1)

/* s->nb = gather(s, pm, R, NULL, nlimit) for a step of particle k's sweep
 * (midpoint pm, radius R; tn: its angle; the step ends at th1, the sweep at
 * most at thend), from its kept list.  When that does not cover it, keep a
 * ball that holds the balls of this step and of the next ones up to a
 * steps on (a from the steps left, at most SDD_STEP_AHEAD, at least 1): the
 * ball about the arc's point a half steps past pm, radius R + a l / 2 (l the
 * step's arc length), holds every midpoint within arc length a l / 2 of it;
 * the next steps' radii are no larger (but for slack, far inside
 * SDD_CACHE_ROOM). */
static fs_status step_gather(sdd_state *d, const sdd_motion *mo, int k, double wpar,
                             const double wp[SDD_D], const double uw[SDD_D], sdd_turn *tn,
                             double th1, double thend, const double pm[SDD_D], double R)
{
    SDD_T *s = d->s;
    if (cache_covers(&s->pc[k], pm, R)) {
        cache_pick(s, &s->pc[k], pm, R, d->nlimit);
        return FS_OK;
    }
    int a = 1;
    while (a < SDD_STEP_AHEAD && th1 + a * tn->step < thend)
        a++;
    double pf[SDD_D], cf, sf;
    turn_half(tn, &cf, &sf);
    for (int i = 1; i < a; i++)
        turn_by(&cf, &sf, tn->chs, tn->shs);
    geom_arc_point(mo, wpar, wp, uw, cf, sf, pf);
    return gather_kept(s, k, pm, R, pf, R + 0.5 * a * tn->slen + SDD_CACHE_ROOM, d->nlimit);
}

#if SDD_D == 2
/* Does no column top come within reach of a cluster particle's arc (its
 * circle wp, uw about the pivot, from 0 to h->th)?  When no column within
 * room of the arc horizontally holds a disk room below the arc's lowest
 * point, no fixed disk lies within room of any point of it.  A sediment
 * asks the blocks of those columns; a view asks their tops and notes them
 * (its result depends on them, as its steps' gathers' would).  The arc's
 * extent along each axis is that of its ends, or the circle's whole where a
 * turning point may lie inside (f' = uw cos - wp sin changes sign at most
 * once in an angle below pi).  (In 3D the columns' tests cost more than the
 * steps they spare: +2.9 % instructions on a steady L = 32 cycle,
 * bench/README.md.) */
static int arc_clear(const SDD_T *s, const sdd_motion *mo, const double wp[SDD_D],
                     const double uw[SDD_D], const sdd_hit *h, double room)
{
    double lo[SDD_D], hi[SDD_D];
    for (int a = 0; a < SDD_D; a++) {
        const double f0 = wp[a], f1 = wp[a] * h->cth + uw[a] * h->sth;
        const double ra = sqrt(wp[a] * wp[a] + uw[a] * uw[a]);
        if (h->th <= 3) {
            const double d0 = uw[a], d1 = uw[a] * h->cth - wp[a] * h->sth;
            lo[a] = d0 < 0 && d1 > 0 ? -ra : (f0 < f1 ? f0 : f1);
            hi[a] = d0 > 0 && d1 < 0 ? ra : (f0 > f1 ? f0 : f1);
        } else {
            lo[a] = -ra;
            hi[a] = ra;
        }
    }
    const double zlo = mo->a[SDD_Z] + lo[SDD_Z] - room;
    if (above_top(s, zlo))
        return 1;
    const long ix0 = fs_sdd_floor((mo->a[0] + lo[0] - room) * s->inv_cs);
    const long ix1 = fs_sdd_floor((mo->a[0] + hi[0] + room) * s->inv_cs);
    if (!s->rd)
        return !blk_reach(s, ix0, ix1, zlo);
    for (long ix = ix0; ix <= ix1; ix++) {
        int sh;
        const size_t c = (size_t)fs_sdd_wrap_cell(ix, s->nc, &sh);
        note_col(s, c);
        if (!(col_top(&s->col[c]) < zlo))
            return 0;
    }
    return 1;
}
#endif

/* E1 of a cluster: sweep every particle's arc (its circle as do_roll left it
 * in s->dec) in steps, candidates near each step.  Lowest particles first
 * (height_order): they usually meet the sediment first, and every root found
 * shortens the sweeps of the others.  (Every root below the angle at which
 * a particle's sweep begins is met, in one of its step balls; but two roots
 * closer than their rounding, or equal, are taken in the order met, so the
 * order is part of the result.) */
static fs_status roll_sweep(sdd_state *d, const sdd_motion *mo, sdd_hit *h)
{
    SDD_T *s = d->s;
    int *ord = s->ord;
    double unbounded[2 * SDD_D];
    for (int a = 0; a < 2 * SDD_D; a++)
        unbounded[a] = a % 2 ? INFINITY : -INFINITY;
    height_order(d->rel, d->m, ord, ord + d->m, d->ordok);
    d->ordok = 1;
    sdd_sc memo = {.th = NAN};
    for (int ik = 0; ik < d->m; ik++) {
        int k = ord[ik];
        const double *dk = s->dec + SDD_DEC * k, wpar = dk[0], *wp = dk + 1, *uw = dk + 1 + SDD_D;
        double r = sqrt(geom_dot(wp, wp));
        if (!(r > 1e-12))
            continue;
#if SDD_D == 2
        /* No disk within 1 of the arc: its steps would meet nothing.  And none
         * within 1 + eps_c of where the roll leaves the particle (on the arc,
         * or eps_c off it after the snap of an E1): its next contact search
         * finds nothing.  1e-6 to spare covers the tolerance of a root's
         * closest approach (roll_hits: 1e-9) and the rounding of the column
         * indices and of the rotated pose.  (Checking builds sweep it anyway
         * and assert that it met nothing; find_contacts asserts the other
         * half.) */
        const int clear = arc_clear(s, mo, wp, uw, h, 1 + 2 * d->par->eps_c + 1e-6);
        s->pc[k].alone = clear;
#ifdef FS_ASSERTIONS
        const double th_clear = h->th;
#else
        if (clear)
            continue;
#endif
#endif
        /* steps of angle step, arc length slen: their points lie within
         * slen / 2 of the step's midpoint (the angle first, so that an
         * unclamped step halves h->th exactly: two steps, no sliver) */
        double step = h->th / SDD_ARC_STEPS, lo = 1 / r, hi = SDD_ARC_MAX / r;
        step = step > lo ? (step < hi ? step : hi) : lo;
        double slen = r * step;
        sdd_turn tn = {.slen = slen, .step = step, .memo = &memo};
        for (double th0 = 0; th0 < h->th; th0 += step) {
            int whole = th0 + step < h->th;
            double th1 = whole ? th0 + step : h->th;
            double thm = 0.5 * (th0 + th1), half = 0.5 * r * (th1 - th0);
            double pm[SDD_D];
            turn_to(&tn, thm, whole);
            geom_arc_point(mo, wpar, wp, uw, tn.c, tn.s, pm);
            double R = 1 + half + 2 * d->par->eps_c + turn_slack(&tn, r);
            if (above_top(s, pm[SDD_Z] - R))
                continue;
            if (d->m == 1 ? gather(s, pm, R, NULL, d->nlimit)
                          : step_gather(d, mo, k, wpar, wp, uw, &tn, th1, h->th, pm, R))
                return FS_ENOMEM;
            if (d->m == 1)
                remember(d, pm, R, unbounded); /* (what a single particle reuses) */
            /* (most steps of a cluster find nothing: no call then) */
            if (s->nbn)
                roll_hits(d, mo, k, wpar, wp, uw, r, h);
        }
#if SDD_D == 2 && defined(FS_ASSERTIONS)
        FS_ASSERT(!clear || h->th == th_clear);
#endif
    }
    return FS_OK;
}

/* Roll (M1, or M2 in 3D) until the first event or the angle cap. */
static fs_status do_roll(sdd_state *d, const sdd_motion *mo, double cap)
{
    int had = d->lastok;
    d->lastok = 0;
    /* E3: the bottom of the circle of the centre of mass.  A single disk above
     * its pivot reaches the level of the pivot (E4) a quarter turn before the
     * bottom, so E3 cannot come first and is not computed then (every other
     * event is compared with the level angle, the same result). */
    const int single = d->m == 1 && mo->type == MO_ROLL1;
    sdd_hit h = {.th = INFINITY, .ev = EV_E3, .kb = -1};
    /* each particle's circle, kept in s->dec for the events and the sweeps */
    for (int k = 0; k < d->m; k++) {
        double *dk = d->s->dec + SDD_DEC * k;
        decompose(d, mo, k, &dk[0], dk + 1, dk + 1 + SDD_D);
        alone_clear(d, k);
    }
    double lev = single ? level_event(d, mo, d->g[mo->ga].mask, INFINITY) : INFINITY;
    if (!(lev < INFINITY))
        h.th = bottom(d, mo);
    hit_take(&h, cap, EV_CAP);
    /* E2: ground.  Every particle of a cluster stays at its distance from
     * the point a of the axis, at most |t - a| + rbody (a re-drop's rotated
     * body keeps its lengths but for rounding, far inside the 1e-9 added):
     * none within reach of the ground when a lies higher above it (checking
     * builds look anyway, and assert it). */
    int near_ground = 1;
    if (d->m > 1) {
        double ta[SDD_D];
        for (int a = 0; a < SDD_D; a++)
            ta[a] = d->t[a] - mo->a[a];
        near_ground = mo->a[SDD_Z] - (sqrt(geom_dot(ta, ta)) + d->rbody + 1e-9) <= 0.5;
    }
#ifdef FS_ASSERTIONS
    const int look = 1;
#else
    const int look = near_ground;
#endif
    for (int k = 0; look && k < d->m; k++) {
        const double *dk = d->s->dec + SDD_DEC * k, *wp = dk + 1, *uw = dk + 1 + SDD_D;
        double zc = geom_axis_z(mo, dk[0]);
        if (zc - sqrt(wp[SDD_Z] * wp[SDD_Z] + uw[SDD_Z] * uw[SDD_Z]) > 0.5)
            continue;
        FS_ASSERT(near_ground);
        if (hit_take(&h, event_cross(d, wp[SDD_Z], uw[SDD_Z], 0.5 - zc), EV_E2))
            h.kb = k;
    }
    /* E4 (for a single particle: its level angle, known, when before th) */
    if (single)
        hit_take(&h, lev, EV_E4);
    else
        roll_e4(d, mo, &h);
    fs_sincos(h.th, &h.sth, &h.cth);
    fs_status rc = single ? roll_single(d, mo, had, lev, &h) : roll_sweep(d, mo, &h);
    if (rc)
        return rc;
    if (h.th > 0)
        rotate_state(d, mo, h.th, h.sth, h.cth); /* (sincos of h.th: roll_hits keeps them so) */
    if (h.ev == EV_E1) {
        snap(d, h.kb, h.qb);
    } else if (h.ev == EV_E2) {
        double zk = d->t[SDD_Z] + d->rel[SDD_D * h.kb + SDD_Z];
        d->t[SDD_Z] += 0.5 - zk;
    }
    return FS_OK;
}

/* ----------------------------------------------------------------- drop */

static fs_status ensure_scratch(SDD_T *s, int m, fs_error *e)
{
    if (m <= s->mcap)
        return FS_OK;
    double *rel = realloc(s->rel, SDD_D * sizeof(double) * (size_t)m);
    if (rel)
        s->rel = rel;
    double *bw = realloc(s->bw, SDD_D * sizeof(double) * (size_t)m);
    if (bw)
        s->bw = bw;
    int *ord = realloc(s->ord, sizeof(int) * (2 * (size_t)m + 1)); /* (and height_order's counts) */
    if (ord)
        s->ord = ord;
    double *dec = realloc(s->dec, SDD_DEC * sizeof(double) * (size_t)m);
    if (dec)
        s->dec = dec;
    sdd_cache *pc = realloc(s->pc, sizeof *pc * (size_t)m);
    if (pc) {
        memset(pc + s->mcap, 0, sizeof *pc * (size_t)(m - s->mcap));
        s->pc = pc;
    }
    if (!rel || !bw || !ord || !dec || !pc)
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d " SDD_NOUN "s", m);
    s->mcap = m;
    return FS_OK;
}

/* Grow the arrays and the columns for the m particles at pos (wrapped), so
 * that the sediment gets all of them or none. */
static fs_status reserve(SDD_T *s, const double *pos, int m, fs_error *e)
{
    fs_status rc = reserve_n(s, s->n + (size_t)m, e);
    if (rc)
        return rc;
    /* count the arrivals per column, then grow each column once */
    if (!s->pend) {
        s->pend = calloc(s->ncol, sizeof(uint32_t));
        if (!s->pend)
            return fs_fail(e, FS_ENOMEM, "out of memory for the neighbour grid");
    }
    for (int k = 0; k < m; k++)
        s->pend[col_of(s, pos + SDD_D * k)]++;
    for (int k = 0; k < m; k++) {
        size_t ci = col_of(s, pos + SDD_D * k);
        if (s->pend[ci] == 0)
            continue;
        if (!rc)
            rc = col_reserve(&s->col[ci], s->col[ci].n + s->pend[ci], e);
        s->pend[ci] = 0;
    }
    return rc;
}

/* Reach of the release footprint: every fixed particle within this distance
 * (horizontally) of a particle of the cluster lies below its release height.
 * More than 1 + eps_c, so that the first contact search finds nothing. */
#define SDD_REACH 1.5

/* The highest fixed particle (or the floor, 1/2) in the columns within
 * SDD_REACH horizontally of a particle of the cluster as placed; a view notes
 * each of them (they set the release height). */
static double footprint_top(const sdd_state *d)
{
    const SDD_T *s = d->s;
    double top = 0.5, R = SDD_REACH;
    for (int k = 0; k < d->m; k++) {
        double p[SDD_D];
        particle_pos(d, k, p);
        int sh[2] = {0, 0};
        size_t row = 0;
        long iy0 = 0, iy1 = 0;
        double ddy = 0;
#if SDD_D == 3
        iy0 = fs_sdd_floor((p[1] - R) * s->inv_cs);
        iy1 = fs_sdd_floor((p[1] + R) * s->inv_cs);
#endif
        long ix0 = fs_sdd_floor((p[0] - R) * s->inv_cs), ix1 = fs_sdd_floor((p[0] + R) * s->inv_cs);
        for (long iy = iy0; iy <= iy1; iy++) {
#if SDD_D == 3
            double ylo = iy * s->cs, yhi = ylo + s->cs;
            ddy = p[1] < ylo ? ylo - p[1] : (p[1] > yhi ? p[1] - yhi : 0);
            row = (size_t)fs_sdd_wrap_cell(iy, s->nc, &sh[1]) * (size_t)s->nc;
#endif
            for (long ix = ix0; ix <= ix1; ix++) {
                double xlo = ix * s->cs, xhi = xlo + s->cs;
                double ddx = p[0] < xlo ? xlo - p[0] : (p[0] > xhi ? p[0] - xhi : 0);
                if (ddx * ddx + ddy * ddy >= R * R)
                    continue;
                size_t ci = row + (size_t)fs_sdd_wrap_cell(ix, s->nc, &sh[0]);
                note_col(s, ci);
                /* (the cached top: the column's own memory stays cold; -inf when empty) */
                double ct = col_top(&s->col[ci]);
                top = ct > top ? ct : top;
                col_prefetch(&s->col[ci]);
            }
        }
    }
    return top;
}

/* Release the cluster at the horizontal position h, its lowest particle 3/2
 * above the highest fixed particle of its footprint (footprint_top): above
 * everything it could meet on the way down, and not dependent on the rest of
 * the packing (which lets distant clusters settle independently). */
static void place(sdd_state *d, const double h[SDD_D - 1])
{
    geom_pose_identity(&d->pose);
    update_rel(d);
    double bmin = INFINITY;
    for (int k = 0; k < d->m; k++)
        if (d->rel[SDD_D * k + SDD_Z] < bmin)
            bmin = d->rel[SDD_D * k + SDD_Z];
    for (int a = 0; a < SDD_D - 1; a++)
        d->t[a] = h[a];
    d->t[SDD_Z] = 0;
    d->t[SDD_Z] = footprint_top(d) + 1.5 - bmin;
    d->ncon = 0;
    d->lastok = 0;
    d->released = 1;
    for (int k = 0; k < d->m; k++)
        alone_clear(d, k);
}

static void state_init(sdd_state *d, SDD_T *s, const fs_sdd_params *p, int m, size_t nlimit,
                       fs_rng *rng, fs_sdd_stats *st)
{
    d->s = s;
    d->par = p;
    d->m = m;
    d->body = s->bw;
    d->rel = s->rel;
    d->rbody = 0; /* (used for clusters only) */
    for (int k = 0; m > 1 && k < m; k++) {
        const double bk = sqrt(geom_dot(s->bw + SDD_D * k, s->bw + SDD_D * k));
        d->rbody = bk > d->rbody ? bk : d->rbody;
    }
    d->nlimit = nlimit;
    d->rng = rng;
    d->st = st;
    d->ncon = 0;
    d->lastok = 0;
    d->ordok = 0;
    d->released = 0;
    /* the sediment (or the index bound) may have changed since the last settling */
    for (int k = 0; k < m; k++) {
        s->pc[k].ok = 0;
        alone_clear(d, k);
    }
}

/* One event of the settling: choose and make the motion.  *rest = 1 when the
 * cluster is at rest (ground, jammed or no admissible descending motion). */
static fs_status step(sdd_state *d, int *rest)
{
    fs_sdd_stats *st = d->st;
    *rest = 1;
    if (find_contacts(d))
        return FS_ENOMEM;
    if (d->ground) {
        st->ground++;
        return FS_OK;
    }
    if (d->overflow) {
        /* more than SDD_MAXC contacts at once: jammed, frozen where it is */
        st->freezes++;
        return FS_OK;
    }
    sdd_motion mo;
    int frus = 0;
    if (!choose(d, &mo, &frus, 1))
        return FS_OK;
    *rest = 0;
    if (mo.type == MO_FALL) {
        st->falls++;
        return do_fall(d);
    }
    double cap = INFINITY;
    if (mo.tilt) {
        cap = SDD_TILT;
        st->tilts++;
    } else if (frus) {
        cap = d->par->dphi;
        st->frustrated_steps++;
    }
    if (mo.type == MO_ROLL1)
        st->rolls1++;
    else
        st->rolls2++;
    return do_roll(d, &mo, cap);
}

/* Settle the placed cluster by events until it rests or is frozen. */
static fs_status settle(sdd_state *d)
{
    SDD_T *s = d->s;
    const fs_sdd_params *p = d->par;
    fs_sdd_stats *st = d->st;
    int redrops = 0, consec = 0;
    int64_t ev = 0, evref = 0, evwin = 0;
    double zref = d->t[SDD_Z], zwin = d->t[SDD_Z];
    for (;;) {
        double t0[SDD_D];
        memcpy(t0, d->t, sizeof t0);
        int rest;
        if (step(d, &rest))
            return FS_ENOMEM;
        if (rest)
            return FS_OK;
        st->events++;
        ev++;
        double rise = d->t[SDD_Z] - t0[SDD_Z];
        if (rise > st->max_rise)
            st->max_rise = rise;
        double mv[SDD_D];
        for (int a = 0; a < SDD_D; a++)
            mv[a] = d->t[a] - t0[a];
        if (sqrt(geom_dot(mv, mv)) < SDD_STALL) {
            st->stalls++;
            consec++;
        } else {
            consec = 0;
        }
        /* docs/model.md §7.6: a stall, no progress (no descent by a diameter in
         * max_events events) or a crawl (a chatter of tiny E1 segments between
         * supports that descends by less than crawl_descent over crawl_window
         * events) must not leave the cluster where it is: it may still be able
         * to descend.  Re-drop it; freeze it only when its re-drops are used up. */
        int again = 0; /* 1 stall, 2 no progress, 3 crawl */
        if (consec >= SDD_STALL_REDROP) {
            consec = 0;
            again = 1;
        } else if (d->t[SDD_Z] < zref - 1) {
            zref = d->t[SDD_Z];
            evref = ev;
        } else if (ev - evref >= p->max_events) {
            again = 2;
        }
        if (!again && p->crawl_window > 0 && ev - evwin >= p->crawl_window) {
            if (zwin - d->t[SDD_Z] < p->crawl_descent)
                again = 3;
            zwin = d->t[SDD_Z];
            evwin = ev;
        }
        if (!again)
            continue;
        if (redrops >= SDD_MAX_REDROPS) {
            st->freezes++;
            st->crawls += again == 3;
            return FS_OK;
        }
        /* re-drop with a new random orientation and position */
        double h[SDD_D - 1];
        geom_redraw(s->bw, d->m, d->rng, s->L, h);
        redrops++;
        st->redrops++;
        place(d, h);
        zref = zwin = d->t[SDD_Z];
        evref = evwin = ev;
    }
}

/* Settle one rigid cluster released at the horizontal position h on s as it
 * is (a sediment, or a view that records what it reads), its final centres
 * (wrapped, on or above the floor) into out; nothing is added to s. */
static fs_status settle_cluster(SDD_T *s, const fs_sdd_params *p, const double *body, int m,
                                const double h[SDD_D - 1], fs_rng *rng, double *out,
                                fs_sdd_stats *st, fs_error *e)
{
    fs_sdd_stats local;
    if (!st) {
        fs_sdd_stats_init(&local);
        st = &local;
    }
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one " SDD_NOUN " (got %d)", m);
    fs_status rc = fs_sdd_params_check(p, e);
    if (rc)
        return rc;
#if SDD_D == 3
    if (!isfinite(h[0]) || !isfinite(h[1]))
        return fs_fail(e, FS_EINVAL, "drop position (%g, %g) is not finite", h[0], h[1]);
#else
    if (!isfinite(h[0]))
        return fs_fail(e, FS_EINVAL, "drop position %g is not finite", h[0]);
#endif
    for (int i = 0; i < SDD_D * m; i++)
        if (!isfinite(body[i]))
            return fs_fail(e, FS_EINVAL, "cluster coordinate %d is not finite", i);
    rc = ensure_scratch(s, m, e);
    if (rc)
        return rc;
    memcpy(s->bw, body, SDD_D * sizeof(double) * (size_t)m);
    sdd_state d;
    state_init(&d, s, p, m, s->n, rng, st);
    place(&d, h);
    if (settle(&d))
        return fs_fail(e, FS_ENOMEM, "out of memory in the neighbour search");
    /* the final pose */
    for (int k = 0; k < m; k++) {
        double *q = out + SDD_D * k;
        for (int a = 0; a < SDD_D; a++)
            q[a] = d.t[a] + d.rel[SDD_D * k + a];
        for (int a = 0; a < SDD_D - 1; a++)
            q[a] = fs_sdd_wrap(q[a], s->L);
        if (q[SDD_Z] < 0.5)
            q[SDD_Z] = 0.5;
        FS_ASSERT(isfinite(q[SDD_Z]) && q[0] >= 0 && q[0] < s->L); /* a pose in the cell */
    }
    st->drops++;
    return FS_OK;
}

/* ------------------------------------------------- shared columns */

/* Room for n drafts and for n more retired blocks (one per draft at most). */
static fs_status shared_room(SDD_T *s, int n, fs_error *e)
{
    if (n > s->drcap) {
        struct sdd_draft *d = realloc(s->dr, (size_t)n * sizeof *d);
        if (!d)
            return fs_fail(e, FS_ENOMEM, "out of memory for a commit");
        s->dr = d;
        s->drcap = n;
    }
    if (s->nret + (size_t)n > s->retcap) {
        size_t nc = s->retcap ? s->retcap : 256;
        while (nc < s->nret + (size_t)n)
            nc *= 2;
        struct sdd_ret *r = realloc(s->ret, nc * sizeof *r);
        if (!r)
            return fs_fail(e, FS_ENOMEM, "out of memory for a commit");
        s->ret = r;
        s->retcap = nc;
    }
    return FS_OK;
}

#define SDD_POOL 1024

/* A block of capacity cap for a copy: from the pool when it has one. */
static double *blk_take(SDD_T *s, uint32_t cap)
{
    if (cap != s->pcap || s->npool == 0)
        return blk_new(cap);
    return blk_entries(s->pool[--s->npool]);
}

/* Free a retired block, or keep it in the pool. */
static void blk_drop(SDD_T *s, void *p)
{
    uint32_t cap = blk_cap(blk_entries(p));
    if (!s->pool && (s->pool = malloc(SDD_POOL * sizeof *s->pool)))
        s->pcap = cap;
    if (s->pool && cap == s->pcap && s->npool < SDD_POOL)
        s->pool[s->npool++] = p;
    else
        free(p);
}

static void retire(SDD_T *s, void *p)
{
    s->ret[s->nret].p = p;
    s->ret[s->nret].tag = s->rtag;
    s->nret++;
}

/* The draft of column ci among the nd of a commit of m particles, or NULL.
 * A small commit searches them (a single disk settles in about a
 * microsecond, and the committing thread changes: a per-column array would
 * be a cache miss at each commit); a larger one looks it up in pend[]. */
#define SDD_DRAFT_SCAN 16
static inline struct sdd_draft *draft_of(const SDD_T *s, size_t ci, int nd, int m)
{
    if (m > SDD_DRAFT_SCAN)
        return s->pend[ci] ? &s->dr[s->pend[ci] - 1] : NULL;
    for (int q = 0; q < nd; q++)
        if (s->dr[q].ci == ci)
            return &s->dr[q];
    return NULL;
}

/* The columns the m particles at out enter, as drafts (s->dr, pend[c]: the
 * draft's index + 1); each one copied (with room for its arrivals) unless its
 * arrivals all lie at or above its top and fit.
 * Returns the drafts, or -1 (pend cleared, nothing changed) when the memory
 * for the copies is not there. */
static int shared_plan(SDD_T *s, const double *out, int m, fs_error *e)
{
    int nd = 0;
    for (int k = 0; k < m; k++) {
        double q[SDD_D];
        for (int a = 0; a < SDD_D - 1; a++)
            q[a] = fs_sdd_wrap(out[SDD_D * k + a], s->L);
        q[SDD_Z] = out[SDD_D * k + SDD_Z];
        size_t ci = col_of(s, q);
        struct sdd_draft *d = draft_of(s, ci, nd, m);
        if (!d) {
            d = &s->dr[nd++];
            if (m > SDD_DRAFT_SCAN)
                s->pend[ci] = (uint32_t)nd;
            const sdd_col *c = &s->col[ci];
            *d = (struct sdd_draft){.ci = ci, .n = c->n, .ztop = c->n ? c->top : -INFINITY};
        }
        /* an arrival below the published top would move entries readers see */
        if (q[SDD_Z] < d->ztop)
            d->copy = 1;
        d->n++; /* (the count it will have) */
    }
    int ok = 1;
    for (int q = 0; q < nd && ok; q++) {
        struct sdd_draft *d = &s->dr[q];
        const sdd_col *c = &s->col[d->ci];
        d->cap = c->cap;
        if (d->n > c->cap)
            d->copy = 1;
        if (!d->copy)
            continue;
        const uint32_t cap = cap_for(c->cap, d->n);
        d->cap = cap;
        d->zh = blk_take(s, cap);
        ok = d->zh != NULL;
        if (ok)
            blk_fill(d->zh, c);
    }
    for (int q = 0; q < nd; q++)
        if (!ok) {
            free(blk_base(s->dr[q].zh));
            if (m > SDD_DRAFT_SCAN)
                s->pend[s->dr[q].ci] = 0;
        } else {
            s->dr[q].n = s->col[s->dr[q].ci].n;
        }
    if (!ok)
        fs_fail(e, FS_ENOMEM, "out of memory for a neighbour column");
    return ok ? nd : -1;
}

/* Put the m particles at out into their nd drafts, in order, as add_fixed
 * puts them: sorted in, in a copy or beyond the published count. */
static void shared_place(SDD_T *s, const double *out, int m, int nd)
{
    for (int k = 0; k < m; k++) {
        const double *pk = out + SDD_D * k;
        double h[SDD_D - 1], z = pk[SDD_Z];
        for (int a = 0; a < SDD_D - 1; a++)
            h[a] = fs_sdd_wrap(pk[a], s->L);
        struct sdd_draft *d = draft_of(s, col_of(s, h), nd, m);
        /* (in place its arrivals lie at or above the published top: col_put
         * sorts each in among the earlier arrivals, moving none of the
         * entries that readers see) */
        sdd_col *c = &s->col[d->ci];
        col_put(d->copy ? d->zh : c->zh, d->n, z, h, (uint32_t)s->n);
        d->n++;
        put_centre(s, h, z);
    }
}

/* Publish the nd drafts of a commit of m particles: each column's block (a
 * copy, the old one retired) and count inside its version count, then its
 * top (a hint). */
static void shared_publish(SDD_T *s, int nd, int m)
{
    for (int q = 0; q < nd; q++) {
        struct sdd_draft *d = &s->dr[q];
        sdd_col *c = &s->col[d->ci];
        if (m > SDD_DRAFT_SCAN)
            s->pend[d->ci] = 0;
        const uint32_t v = c->ver;
        __atomic_store_n(&c->ver, v + 1, __ATOMIC_RELAXED);
        if (d->copy) {
            if (c->zh)
                retire(s, blk_base(c->zh));
            __atomic_store_n(&c->zh, d->zh, __ATOMIC_RELEASE);
            c->cap = d->cap; /* (not read by views) */
        }
        __atomic_store_n(&c->n, d->n, __ATOMIC_RELEASE);
        __atomic_store_n(&c->ver, v + 2, __ATOMIC_RELEASE);
        double top = c->zh[SDD_E * (size_t)(d->n - 1)];
        __atomic_store(&c->top, &top, __ATOMIC_RELAXED);
#if SDD_D == 2
        blk_raise(s->bmax, d->ci, top);
#else
        dtop_raise(s, d->ci, top);
#endif
    }
}

/* The commit of a shared sediment: readers may be settling on the columns
 * meanwhile, so an entry they can see is never moved or changed.  A column
 * whose arrivals all lie at or above its top, with room left, gets them
 * sorted in place beyond its published count (as add_fixed sorts them: only
 * arrivals move); any other is copied with its arrivals sorted in, and the
 * copy replaces it (the old arrays wait for SDD_FN(reclaim)).  The counts are
 * published last.  The result is add_fixed's, particle by particle; memory is
 * taken first, so the sediment gets all m particles or none. */
static fs_status commit_shared(SDD_T *s, const double *out, int m, fs_error *e)
{
    fs_status rc = FS_OK;
    for (int k = 0; k < m && !rc; k++)
        rc = fixed_ok(s, out + SDD_D * k, (size_t)m, e);
    if (rc || (rc = reserve_n(s, s->n + (size_t)m, e)) || (rc = shared_room(s, m, e)))
        return rc;
    int nd = shared_plan(s, out, m, e);
    if (nd < 0)
        return FS_ENOMEM;
    shared_place(s, out, m, nd);
    shared_publish(s, nd, m);
    s->dmin_ok = 0;
    return FS_OK;
}

/* Free the pool's blocks. */
static void pool_free(SDD_T *s)
{
    while (s->npool)
        free(s->pool[--s->npool]);
    free(s->pool);
    s->pool = NULL;
}

void SDD_FN(share)(SDD_T *s, int on)
{
    FS_ASSERT(!s->is_view);
    SDD_FN(reclaim)(s, UINT64_MAX);
    pool_free(s);
    s->shared = on;
}

void SDD_FN(view_limit)(SDD_T *v, size_t n) { v->limit = n; }

void SDD_FN(retire_tag)(SDD_T *s, uint64_t tag) { s->rtag = tag; }

void SDD_FN(versions)(SDD_T *s, uint64_t *ver)
{
#if SDD_D == 3
    s->dver = ver ? ver + s->ncol : NULL;
#else
    (void)s;
    (void)ver;
#endif
}

void SDD_FN(reclaim)(SDD_T *s, uint64_t safe)
{
    while (s->ret0 < s->nret && s->ret[s->ret0].tag <= safe)
        blk_drop(s, s->ret[s->ret0++].p);
    if (s->ret0 == s->nret)
        s->ret0 = s->nret = 0;
    else if (s->ret0 > 4096) {
        memmove(s->ret, s->ret + s->ret0, (s->nret - s->ret0) * sizeof *s->ret);
        s->nret -= s->ret0;
        s->ret0 = 0;
    }
}

/* Fix the m particles at out (wrapped) in the sediment: all of them or none. */
static fs_status commit(SDD_T *s, const double *out, int m, fs_error *e)
{
    FS_ASSERT(!s->is_view);
    if (s->shared) {
        if (!s->pend && !(s->pend = calloc(s->ncol, sizeof(uint32_t))))
            return fs_fail(e, FS_ENOMEM, "out of memory for the neighbour grid");
        return commit_shared(s, out, m, e);
    }
    /* reserve all memory first, so that the sediment gets all m particles or none */
    fs_status rc = reserve(s, out, m, e);
    if (rc)
        return rc;
    for (int k = 0; k < m; k++) {
        rc = SDD_FN(add_fixed)(s, out + SDD_D * k, e);
        if (rc)
            return rc; /* cannot happen after reserve() */
    }
    return FS_OK;
}

/* Drop one rigid cluster at the horizontal position h (the public drop). */
static fs_status drop(SDD_T *s, const fs_sdd_params *p, const double *body, int m,
                      const double h[SDD_D - 1], fs_rng *rng, double *out, fs_sdd_stats *st,
                      fs_error *e)
{
    fs_status rc = settle_cluster(s, p, body, m, h, rng, out, st, e);
    return rc ? rc : commit(s, out, m, e);
}

/* ------------------------------------------------------------- views */

fs_status SDD_FN(view_create)(const SDD_T *s, SDD_T **out, fs_error *e)
{
    *out = NULL;
    SDD_T *v = calloc(1, sizeof *v);
    if (v) {
        v->is_view = 1;
        v->mark = calloc(SDD_FN(columns)(s), sizeof *v->mark);
        v->nbcap = 256;
        v->nb = malloc(v->nbcap * sizeof *v->nb);
    }
    if (!v || !v->mark || !v->nb) {
        SDD_FN(view_destroy)(v);
        return fs_fail(e, FS_ENOMEM, "out of memory for a deposition worker");
    }
    *out = v;
    return FS_OK;
}

void SDD_FN(view_destroy)(SDD_T *v)
{
    if (!v)
        return;
    free(v->nb);
    free(v->rel);
    free(v->bw);
    free(v->ord);
    free(v->dec);
    cache_free(v);
    free(v->mark);
    free(v);
}

fs_status SDD_FN(view_settle)(SDD_T *v, const SDD_T *s, const fs_sdd_params *p, const double *body,
                              int m, const double h[SDD_D - 1], fs_rng *rng, double *out,
                              fs_sdd_stats *st, fs_sdd_reads *rd, fs_error *e)
{
    FS_ASSERT(v->is_view && !s->is_view);
    /* the sediment's geometry and storage, shared (read only until the commit) */
    v->L = s->L;
    v->cs = s->cs;
    v->inv_cs = s->inv_cs;
    v->nc = s->nc;
    v->ncol = s->ncol;
    /* (shared: the columns may hold particles fixed since the settling began;
     * every query leaves out those beyond the limit, the count of fixed
     * particles when it began, so that it settles on that sediment) */
    v->n = s->shared ? v->limit : s->n;
    v->cap = 0;
    for (int a = 0; a < SDD_D; a++)
        v->p[a] = NULL;
    v->col = s->col;
#if SDD_D == 2
    v->bmax = s->bmax;
#else
    v->dtop = s->dtop;
#endif
    /* the shortcut above the sediment's top: the top read now is at least
     * that of the particles it sees (they were fixed before the count that
     * set the limit was published, and the top only grows); a search it
     * leaves out reads no column, so the settling records the lowest one
     * instead (rd->zlow), and it is stale once a particle reaches that
     * height (fs_sdd_top) */
    v->zmax = SDD_FN(top)(s);
    if (++v->epoch == 0) {
        memset(v->mark, 0, SDD_FN(columns)(s) * sizeof *v->mark);
        v->epoch = 1;
    }
    rd->n = 0;
    rd->overflow = 0;
    rd->zlow = INFINITY;
    v->rd = rd;
    fs_status rc = settle_cluster(v, p, body, m, h, rng, out, st, e);
    v->rd = NULL;
    return rc;
}

fs_status SDD_FN(add_cluster)(SDD_T *s, const double *pos, int m, fs_error *e)
{
    return commit(s, pos, m, e);
}

size_t SDD_FN(column)(const SDD_T *s, const double *pos) { return col_of(s, pos); }
/* (the read ids: the columns, then in 3D each column's dtop) */
size_t SDD_FN(columns)(const SDD_T *s) { return SDD_D == 3 ? 2 * s->ncol : s->ncol; }

/* ----------------------------------------------------------- checks */

/* Body-frame coordinates into s->bw of a cluster at pos (any periodic images):
 * walk the cluster's own contacts from particle 0 (nearest images), so that
 * clusters wider than L/2 come out whole; unreached particles take the image
 * nearest to particle 0.  c receives the centre of mass relative to pos[0..]. */
static fs_status unwrap(SDD_T *s, const double *pos, int m, double c[SDD_D], fs_error *e)
{
    double L = s->L;
    int *done = calloc((size_t)m, sizeof(int)), *queue = malloc(sizeof(int) * (size_t)m);
    if (!done || !queue) {
        free(done);
        free(queue);
        return fs_fail(e, FS_ENOMEM, "out of memory for a cluster of %d " SDD_NOUN "s", m);
    }
    for (int k = 0; k < m; k++)
        for (int a = 0; a < SDD_D; a++) {
            double v = pos[SDD_D * k + a] - pos[a];
            s->bw[SDD_D * k + a] = a < SDD_Z ? fs_sdd_near_image(v, L) : v;
        }
    int head = 0, tail = 0;
    done[0] = 1;
    queue[tail++] = 0;
    while (head < tail) {
        int i = queue[head++];
        for (int k = 0; k < m; k++) {
            if (done[k])
                continue;
            double v[SDD_D];
            for (int a = 0; a < SDD_D; a++) {
                v[a] = pos[SDD_D * k + a] - pos[SDD_D * i + a];
                if (a < SDD_Z)
                    v[a] = fs_sdd_near_image(v[a], L);
            }
            if (geom_dot(v, v) > 1.0001)
                continue;
            for (int a = 0; a < SDD_D; a++)
                s->bw[SDD_D * k + a] = s->bw[SDD_D * i + a] + v[a];
            done[k] = 1;
            queue[tail++] = k;
        }
    }
    free(done);
    free(queue);
    for (int a = 0; a < SDD_D; a++)
        c[a] = 0;
    for (int k = 0; k < m; k++)
        for (int a = 0; a < SDD_D; a++)
            c[a] += s->bw[SDD_D * k + a];
    for (int a = 0; a < SDD_D; a++)
        c[a] /= m;
    for (int k = 0; k < m; k++)
        for (int a = 0; a < SDD_D; a++)
            s->bw[SDD_D * k + a] -= c[a];
    return FS_OK;
}

fs_status SDD_FN(check_rest)(SDD_T *s, const fs_sdd_params *p, const double *pos, int m,
                             size_t n_below, int *stable, fs_error *e)
{
    *stable = 0;
    if (m < 1)
        return fs_fail(e, FS_EINVAL, "a cluster needs at least one " SDD_NOUN " (got %d)", m);
    fs_status rc = ensure_scratch(s, m, e);
    if (rc)
        return rc;
    double c[SDD_D] = {0};
    rc = unwrap(s, pos, m, c, e);
    if (rc)
        return rc;
    sdd_state d;
    fs_rng dummy = {0};
    state_init(&d, s, p, m, n_below < s->n ? n_below : s->n, &dummy, NULL);
    geom_pose_identity(&d.pose);
    update_rel(&d);
    for (int a = 0; a < SDD_D; a++)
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

/* count[k]++, atomically when several threads count at once. */
static inline void count_one(int *count, uint32_t k, int atomic)
{
    if (atomic)
        __atomic_fetch_add(&count[k], 1, __ATOMIC_RELAXED);
    else
        count[k]++;
}

/* The two radii of a sweep: r for the count (r2 = r r), and rb <= r for the
 * smallest distance (rb2 = rb rb), each with its own window and distance test. */
typedef struct sdd_radii {
    double r, r2, rb, rb2;
} sdd_radii;

/* Is qz within r of pz, as a one-sided sweep from pz's side tests it? */
static inline int pair_window(double pz, double qz, double r)
{
    return qz >= pz - r && qz <= pz + r;
}

/* The verdict on a pair whose squared distance is dd, from the side of
 * particle ia (at height pz; the other, ib, at qz) when wa, and from the side
 * of ib when wb (each side's window of r passed): a side counts the pair for
 * its particle when dd <= r2, and *best takes dd when the sweep of radius rb
 * takes it from either side (as two sides judged in turn do).  best: NULL
 * when the sweep of radius rb does not visit this column pair; its window
 * and test (rb <= r) lie inside those of r, so the squared distance it takes
 * is the one the sweep of radius rb alone computes. */
static inline void pair_take(double pz, double qz, double dd, uint32_t ia, uint32_t ib, int wa,
                             int wb, const sdd_radii *ra, int *count, int atomic, double *best)
{
    if (dd <= ra->r2 && count) {
        if (wa)
            count_one(count, ia, atomic);
        if (wb)
            count_one(count, ib, atomic);
    }
    /* (the same conjunction, the test that rarely holds first) */
    if (best && dd < *best && dd <= ra->rb2 &&
        ((wa && pair_window(pz, qz, ra->rb)) || (wb && pair_window(qz, pz, ra->rb))))
        *best = dd;
}

/* One side of a pair: particle i of column a against particle j of column b
 * seen with the image shift o, with the window and the distance arithmetic a
 * one-sided sweep uses from that side (heights within r, then |difference|^2
 * <= r2). */
static inline void pair_side(const sdd_col *a, uint32_t i, const sdd_col *b, uint32_t j,
                             const double *o, const sdd_radii *ra, int *count, int atomic,
                             double *best)
{
    double pz = CZ(a, i), qz = CZ(b, j), ev[SDD_D];
    if (!pair_window(pz, qz, ra->r))
        return;
    for (int x = 0; x < SDD_D - 1; x++)
        ev[x] = CH(a, i, x) - (CH(b, j, x) + o[x]);
    ev[SDD_Z] = pz - qz;
    pair_take(pz, qz, geom_dot(ev, ev), ent_id(a->zh, i), 0, 1, 0, ra, count, atomic, best);
}

/* Both sides of a pair of columns seen without an image shift, as the two
 * pair_side calls judge them, with the distance computed once: the offsets
 * are zeros, which change no centre coordinate but the sign of a zero, and
 * the difference from the other side is the exact negation (rounding is
 * symmetric), so both sides square the same numbers; each side keeps its
 * own window, which subtracts and adds r from its own end. */
static inline void pair_both(const sdd_col *a, uint32_t i, const sdd_col *b, uint32_t j,
                             const sdd_radii *ra, int *count, int atomic, double *best)
{
    const double pz = CZ(a, i), qz = CZ(b, j);
    const int wa = pair_window(pz, qz, ra->r), wb = pair_window(qz, pz, ra->r);
    if (!wa && !wb)
        return;
    double ev[SDD_D];
    for (int x = 0; x < SDD_D - 1; x++)
        ev[x] = CH(a, i, x) - CH(b, j, x);
    ev[SDD_Z] = pz - qz;
    pair_take(pz, qz, geom_dot(ev, ev), ent_id(a->zh, i), ent_id(b->zh, j), wa, wb, ra, count,
              atomic, best);
}

/* The gap along one axis between the interval [lo, hi] and the cell's
 * interval cell[0..1] (0 when they overlap). */
static inline double cell_gap(double lo, double hi, const double *cell)
{
    return hi < cell[0] ? cell[0] - hi : (lo > cell[1] ? lo - cell[1] : 0);
}

/* The pairs of column a with column b (image shift sh; self: b is a itself,
 * unshifted, and each pair is taken once), merged by height with a pointer
 * that only moves up, each pair judged from both of its ends (pair_side); the
 * window is widened by 1e-6 so that it holds every pair either side's own
 * window holds (for r, and so for rb <= r). */
static void pair_cols(const SDD_T *s, const sdd_col *a, const sdd_col *b, const int *sh, int self,
                      const double *cell, const sdd_radii *ra, int *count, int atomic, double *best)
{
    double o[SDD_D - 1], om[SDD_D - 1];
    for (int x = 0; x < SDD_D - 1; x++) {
        o[x] = sh[x] * s->L;
        om[x] = -sh[x] * s->L;
    }
    const double wide = ra->r + 1e-6, wide2 = wide * wide;
    int plain = 1; /* no image shift: pair_both */
    for (int x = 0; x < SDD_D - 1; x++)
        plain = plain && sh[x] == 0;
    uint32_t lo = 0;
    for (uint32_t i = 0; i < a->n; i++) {
        if (cell) {
            /* farther than r + 1e-6 horizontally from column b's cell (low and
             * high end per axis, in a's frame): every difference from it has a
             * square beyond r r (the margin holds the rounding of the cell
             * edges, of the image offsets and of the cell a centre was filed
             * in, for L <= 1e6), so neither side takes it */
            double h2 = 0;
            for (int x = 0; x < SDD_D - 1; x++) {
                const double g = cell_gap(CH(a, i, x), CH(a, i, x), cell + 2 * x);
                h2 += g * g;
            }
            if (h2 > wide2)
                continue;
        }
        double pz = CZ(a, i);
        while (lo < b->n && CZ(b, lo) < pz - wide)
            lo++;
        for (uint32_t j = self && lo <= i ? i + 1 : lo; j < b->n && CZ(b, j) <= pz + wide; j++) {
            if (plain) {
                pair_both(a, i, b, j, ra, count, atomic, best);
                continue;
            }
            pair_side(a, i, b, j, o, ra, count, atomic, best);
            pair_side(b, j, a, i, om, ra, count, atomic, best);
        }
    }
}

/* Is the box of column a's centres (low and high end per horizontal axis)
 * farther than wide from the cell of column b, by pair_cols' own test
 * (wide2 = wide wide)?  Each of a's centres lies inside the box, so its gap
 * to the cell on every axis is at least the box's (rounding is monotonic):
 * pair_cols would then pass over every one of them. */
static inline int box_far(const double *box, const double *cell, double wide2)
{
    double h2 = 0;
    for (int x = 0; x < SDD_D - 1; x++) {
        const double g = cell_gap(box[2 * x], box[2 * x + 1], cell + 2 * x);
        h2 += g * g;
    }
    return h2 > wide2;
}

/* Is the column offset (dx, dy) within reach of radius r (K columns at most
 * per axis; the gap between the two cells, less a margin for rounding)? */
static inline int col_reach(const SDD_T *s, long dx, long dy, long K, double r)
{
    if (labs(dx) > K || dy > K)
        return 0;
    double gx = (labs(dx) > 1 ? labs(dx) - 1 : 0) * s->cs;
    double gy = (dy > 1 ? dy - 1 : 0) * s->cs;
    return !(gx * gx + gy * gy > r * r + 1e-6);
}

/* Every pair of fixed particle images within distance r, by a sweep over the
 * columns: for each column, its neighbour columns within r on one side (half
 * of the offsets, each pair once, and the column itself; corner columns out of
 * reach skipped), merged by height (linear in the particles, and local in
 * memory, unlike one gather per particle).  Each pair is judged from both of
 * its ends as a sweep over every offset would judge it, so the result is
 * that sweep's: count[i] (if count) receives the number of images within r of
 * particle i, not counting itself; *best (if best) the smallest squared
 * distance among the images within rb <= r, exactly what the sweep of radius
 * rb alone finds (its column pairs, windows and tests are kept apart). */
static void pair_sweep(const SDD_T *s, double r, int *count, double rb, double *best)
{
    const sdd_radii ra = {r, r * r, rb, rb * rb};
    const long K = (long)ceil(r * s->inv_cs), Kb = (long)ceil(rb * s->inv_cs);
    const long ky = SDD_D == 3 ? K : 0;
    const int threads = s->threads > 1 && s->n >= 4096 ? s->threads : 1, atomic = threads > 1;
    if (count)
        for (size_t i = 0; i < s->n; i++)
            count[i] = 0;
    double bb = INFINITY;
    (void)threads;
    /* the box of each column's centres: a column pair not side by side is
     * passed over when the whole box is out of reach (most are, with r just
     * above the column width); without the memory, each centre is tested */
    const double wide = r + 1e-6, wide2 = wide * wide;
    const int edge = s->cs > wide;
    double *box = malloc(s->ncol * 2 * (SDD_D - 1) * sizeof *box);
    for (size_t ca = 0; box && ca < s->ncol; ca++) {
        const sdd_col *a = &s->col[ca];
        double *bx = box + 2 * (SDD_D - 1) * ca;
        for (int x = 0; x < SDD_D - 1; x++) {
            bx[2 * x] = INFINITY;
            bx[2 * x + 1] = -INFINITY;
        }
        for (uint32_t i = 0; i < a->n; i++)
            for (int x = 0; x < SDD_D - 1; x++) {
                const double c = CH(a, i, x);
                bx[2 * x] = c < bx[2 * x] ? c : bx[2 * x];
                bx[2 * x + 1] = c > bx[2 * x + 1] ? c : bx[2 * x + 1];
            }
    }
    /* columns in parallel: the counts are sums and the minimum a minimum, so
     * the result does not depend on the threads or their order */
#ifdef FS_HAVE_OPENMP
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(dynamic, 256)              \
    reduction(min                                                                                  \
              : bb)
#endif
    for (size_t ca = 0; ca < s->ncol; ca++) {
        const sdd_col *a = &s->col[ca];
        if (a->n == 0)
            continue;
        long ax = (long)(ca % (size_t)s->nc), ay = (long)(ca / (size_t)s->nc);
        for (long dy = 0; dy <= ky; dy++) {
            int sh[2] = {0, 0};
            size_t row = 0;
            if (SDD_D == 3)
                row = (size_t)fs_sdd_wrap_cell(ay + dy, s->nc, &sh[1]) * (size_t)s->nc;
            for (long dx = dy ? -K : 0; dx <= K; dx++) {
                if (!col_reach(s, dx, dy, K, r))
                    continue;
                double *bp = best && col_reach(s, dx, dy, Kb, rb) ? &bb : NULL;
                if (!count && !bp)
                    continue;
                size_t cb = row + (size_t)fs_sdd_wrap_cell(ax + dx, s->nc, &sh[0]);
                const sdd_col *b = &s->col[cb];
                if (b->n == 0)
                    continue;
                /* column pairs not side by side (a gap, or corner to corner),
                 * and with columns wider than the reach any pair of two
                 * columns: most particles of a are out of reach of b's cell,
                 * and often the box of them all */
                double cell[4] = {(ax + dx) * s->cs, (ax + dx + 1) * s->cs, (ay + dy) * s->cs,
                                  (ay + dy + 1) * s->cs};
                const int far = labs(dx) > 1 || dy > 1 || (dx != 0 && dy != 0),
                          test = far || (edge && (dx != 0 || dy != 0));
                if (test && box && box_far(box + 2 * (SDD_D - 1) * ca, cell, wide2))
                    continue;
                pair_cols(s, a, b, sh, dx == 0 && dy == 0, test ? cell : NULL, &ra, count, atomic,
                          bp);
            }
        }
    }
    free(box);
    if (best)
        *best = bb;
}

void SDD_FN(set_threads)(SDD_T *s, int threads) { s->threads = threads; }

/* The count also finds the smallest distance of the pairs within 1 (kept for
 * SDD_FN(min_distance) until the sediment changes): eps_c > 0, so the sweep
 * of radius 1 + eps_c holds that of radius 1. */
fs_status SDD_FN(contacts)(SDD_T *s, double eps_c, int *count, fs_error *e)
{
    (void)e;
    double r = 1 + eps_c;
    if (r >= 1) {
        pair_sweep(s, r, count, 1, &s->dmin2);
        s->dmin_ok = 1;
    } else {
        pair_sweep(s, r, count, r, NULL);
    }
    return FS_OK;
}

fs_status SDD_FN(min_distance)(SDD_T *s, double *dmin, fs_error *e)
{
    (void)e;
    double best = s->dmin2;
    if (!s->dmin_ok)
        pair_sweep(s, 1, NULL, 1, &best);
    *dmin = sqrt(best);
    return FS_OK;
}
