/* fragment_offlattice.c: the fragmentation engine for spheres and disks
 * (docs/model.md §3, §4).  The same scheme as the lattice engine (fragment.c):
 * particles are bucketed by box column, then by box (height slab); inside a
 * box a cell grid of side >= 1 + eps_c finds the contacts (centre distance
 * <= 1 + eps_c, in the box's unrolled coordinates, so a fragment never wraps
 * around the periodic cell), each pair once from half of the neighbour cells
 * (ocontacts), and a breadth-first search the components.  A box
 * column writes into a range of the member array known in advance, so the
 * canonical order (box column, box, smallest member index) does not depend on
 * the number of threads.
 */
#include "internal.h"
#include "sdd_common.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Box coordinates of particle i: column (bx, by), slab bz, and the local
 * (unrolled) position inside the box. */
struct place {
    const fs_off *pk;
    double ell, shift[3];
    int32_t nbx;
};

static void locate(const struct place *pl, uint32_t i, int32_t *bx, int32_t *by, int32_t *bz,
                   double u[3])
{
    const double L = pl->pk->L, ell = pl->ell;
    double a = pl->pk->x[i] - pl->shift[0];
    if (a < 0)
        a += L;
    int32_t ix = (int32_t)(a / ell);
    if (ix >= pl->nbx) /* a rounded up to L */
        ix = pl->nbx - 1;
    *bx = ix;
    u[0] = a - ix * ell;
    if (pl->pk->dim == 3) {
        double b = pl->pk->y[i] - pl->shift[1];
        if (b < 0)
            b += L;
        int32_t iy = (int32_t)(b / ell);
        if (iy >= pl->nbx)
            iy = pl->nbx - 1;
        *by = iy;
        u[1] = b - iy * ell;
    } else {
        *by = 0;
        u[1] = 0;
    }
    /* Knife planes at z = shift + k ell; slab 0 is the one below z = shift.
     * (floor inline: libm's is a call, and this runs twice per particle) */
    double c = pl->pk->z[i] - pl->shift[2];
    int32_t iz = (int32_t)fs_sdd_floor(c / ell);
    *bz = iz + 1;
    u[2] = c - iz * ell;
}


struct oscratch {
    uint32_t *idx;    /* particles of the box column, by slab */
    uint32_t *slab;   /* counts per slab */
    uint32_t *cell;   /* cell start offsets (the padded cells of ogrid_of, + 1) */
    uint32_t *incell; /* box-local particle numbers sorted by cell */
    uint32_t *cellof; /* cell of each box-local particle */
    uint32_t *parent;
    uint32_t *label; /* fragment number of each root */
    double *u;       /* local positions, 3 per box-local particle */
    uint32_t *adj;   /* contacts by particle: adj[adj0[q] ..] (adj0: k + 1) */
    uint32_t *adj0;
    size_t cap, slabcap;
    /* the contacts of a box as found, two per pair: owner, other, and the
     * order key of the other in the owner's scan (neighbour cell, place) */
    uint32_t *eown, *eoth;
    uint64_t *ekey, *akey; /* akey: the keys of adj, in its order */
    size_t ecap;
};

static int ogrow(struct oscratch *s, size_t n, size_t nslab, size_t ncell)
{
    if (ncell >= UINT32_MAX) /* cells are numbered in 32 bits */
        return -1;
    if (n > s->cap) {
        size_t c = 2 * n;
        free(s->idx), free(s->incell), free(s->cellof), free(s->parent), free(s->label), free(s->u);
        free(s->adj0);
        s->adj0 = malloc((c + 1) * sizeof *s->adj0);
        s->idx = malloc(c * sizeof *s->idx);
        s->incell = malloc(c * sizeof *s->incell);
        s->cellof = malloc(c * sizeof *s->cellof);
        s->parent = malloc(c * sizeof *s->parent);
        s->label = malloc(c * sizeof *s->label);
        s->u = malloc(3 * c * sizeof *s->u);
        /* the capacity counts only once every array is there */
        s->cap = s->idx && s->incell && s->cellof && s->parent && s->label && s->u && s->adj0 ? c
                                                                                              : 0;
        if (!s->cap)
            return -1;
    }
    if (nslab + 1 > s->slabcap) {
        free(s->slab);
        s->slab = malloc(2 * (nslab + 1) * sizeof *s->slab);
        s->slabcap = s->slab ? 2 * (nslab + 1) : 0;
        if (!s->slab)
            return -1;
    }
    if (!s->cell) {
        s->cell = malloc((ncell + 1) * sizeof *s->cell);
        if (!s->cell)
            return -1;
    }
    return 0;
}

static void ofree(struct oscratch *s)
{
    free(s->idx), free(s->slab), free(s->cell), free(s->incell), free(s->cellof), free(s->parent),
        free(s->label), free(s->u);
    free(s->adj0), free(s->adj), free(s->eown), free(s->eoth), free(s->ekey);
    free(s->akey);
}

/* p grown to bytes (realloc), or p as it was and *ok cleared. */
static void *oregrow(void *p, size_t bytes, int *ok)
{
    void *q = realloc(p, bytes);
    if (!q)
        *ok = 0;
    return q ? q : p;
}

/* Room for one more pair of contacts (two entries); 0 when there is none. */
static int oedge_room(struct oscratch *s, size_t ne)
{
    if (ne + 2 <= s->ecap)
        return 1;
    const size_t c = s->ecap ? 2 * s->ecap : 4096;
    int ok = 1;
    s->eown = oregrow(s->eown, c * sizeof *s->eown, &ok);
    s->eoth = oregrow(s->eoth, c * sizeof *s->eoth, &ok);
    s->ekey = oregrow(s->ekey, c * sizeof *s->ekey, &ok);
    s->adj = oregrow(s->adj, c * sizeof *s->adj, &ok);
    s->akey = oregrow(s->akey, c * sizeof *s->akey, &ok);
    if (ok) /* (the capacity counts only once every array has it) */
        s->ecap = c;
    return ok;
}

struct ojob {
    struct place pl;
    double eps_c;
    int32_t nc, ncy;        /* cells per box side (ncy = 1 in 2D) */
    const uint32_t *bcoff;  /* particle offsets of the box columns */
    const uint32_t *bysort; /* particle indices sorted by box column */
    const int32_t *slabof;  /* height slab of every particle (located once) */
    uint32_t *nf;
    fs_frags *fr;
};

/* The cell grid of a box, padded by one empty cell on every side that has
 * neighbours (x and z; y in 3D), so that the 9 or 27 cells about any cell are
 * at fixed offsets, none outside the grid. */
struct ogrid {
    int32_t px, py; /* padded cells along x and y (px along z too) */
    int32_t y0;     /* the padding below y: 1 in 3D, 0 in 2D */
    int nnb;        /* neighbour cells: 27 or 9 */
    int32_t nb[27]; /* their offsets, dz outermost, dx innermost */
    size_t ncell;   /* padded cells */
};

static struct ogrid ogrid_of(int32_t nc, int32_t ncy)
{
    struct ogrid g = {.px = nc + 2, .py = ncy > 1 ? ncy + 2 : 1, .y0 = ncy > 1 ? 1 : 0};
    g.ncell = (size_t)g.px * (size_t)g.py * (size_t)g.px;
    if (g.ncell >= UINT32_MAX)
        return g; /* (refused by ogrow; the offsets would not fit) */
    for (int32_t dz = -1; dz <= 1; dz++)
        for (int32_t dy = -g.y0; dy <= g.y0; dy++)
            for (int32_t dx = -1; dx <= 1; dx++)
                g.nb[g.nnb++] = dx + g.px * (dy + g.py * dz);
    return g;
}

/* The contacts of the k particles of a box (centre distance <= r, r2 = r r,
 * with a particle of the same or a neighbouring cell of the grid g) into
 * s->adj0, s->adj; -1 when memory ran out. */
static int ocontacts(struct oscratch *s, const struct ogrid *g, uint32_t k, double r2)
{
    /* Each pair is found once: from the lower of two cells (the neighbour
     * offsets after the cell's own), or from the earlier of two particles of
     * one cell.  Each particle's list is then put in the order in which a
     * scan of its own 9 or 27 cells (offsets in g->nb order, then places in
     * incell) meets them: the key (offset, place).  The difference of two
     * centres is the same number with either sign first, so the test is the
     * scan's own. */
    const int mid = g->nnb / 2; /* the offset 0 */
    /* The offsets after it, in g->nb order, are the cell to the right, then
     * rows of three neighbouring cells (dx = -1, 0, 1 innermost): cells
     * next to each other, whose places in incell follow each other too.  So
     * each row is one run of places, and a place's offset is the first of
     * its row plus its cell's distance from the row's first cell.  The same
     * pairs in the same order as a loop over the offsets one by one. */
    const int nrow = (g->nnb - mid - 2) / 3;
    size_t ne = 0;
    for (uint32_t i = 0; i < k; i++) {
        const uint32_t q = s->incell[i];
        const int32_t c = (int32_t)s->cellof[q];
        const double *p = s->u + 3 * q;
        for (int w = -1; w < nrow; w++) {
            /* w = -1: the cell's own (from the next place on) and the one to its right */
            const int t0 = w < 0 ? mid : mid + 2 + 3 * w;
            const int32_t c0 = c + g->nb[t0];
            const uint32_t jend = s->cell[c0 + (w < 0 ? 2 : 3)];
            for (uint32_t j = w < 0 ? i + 1 : s->cell[c0]; j < jend; j++) {
                const uint32_t o = s->incell[j];
                const double *r = s->u + 3 * o;
                double ex = r[0] - p[0], ey = r[1] - p[1], ez = r[2] - p[2];
                if (!(ex * ex + ey * ey + ez * ez <= r2)) /* (the scan's test, NaN too) */
                    continue;
                if (!oedge_room(s, ne))
                    return -1;
                const int t = t0 + (int)((int32_t)s->cellof[o] - c0);
                s->eown[ne] = q;
                s->eoth[ne] = o;
                s->ekey[ne++] = (uint64_t)t << 32 | j;
                s->eown[ne] = o;
                s->eoth[ne] = q;
                s->ekey[ne++] = (uint64_t)(g->nnb - 1 - t) << 32 | i;
            }
        }
    }
    for (uint32_t q = 0; q <= k; q++)
        s->adj0[q] = 0;
    for (size_t x = 0; x < ne; x++)
        s->adj0[s->eown[x] + 1]++;
    for (uint32_t q = 0; q < k; q++)
        s->adj0[q + 1] += s->adj0[q];
    /* (parent[] as the fill cursor; the keys sorted with the others: few) */
    for (uint32_t q = 0; q < k; q++)
        s->parent[q] = s->adj0[q];
    for (size_t x = 0; x < ne; x++) {
        const uint32_t q = s->eown[x];
        uint32_t at = s->parent[q]++;
        const uint64_t key = s->ekey[x];
        /* insert in key order among the entries of q filled so far */
        while (at > s->adj0[q] && s->akey[at - 1] > key) {
            s->adj[at] = s->adj[at - 1];
            s->akey[at] = s->akey[at - 1];
            at--;
        }
        s->adj[at] = s->eoth[x];
        s->akey[at] = key;
    }
    return 0;
}

/* The components of the k particles parts[] of one box into member[] and
 * sizes[] (*nfo of them); -1 when memory ran out. */
static int obox(const struct ojob *jb, struct oscratch *s, const uint32_t *parts, uint32_t k,
                uint32_t *member, uint32_t *sizes, uint32_t *nfo)
{
    const int32_t nc = jb->nc, ncy = jb->ncy;
    const double side = jb->pl.ell / nc, sidey = jb->pl.pk->dim == 3 ? jb->pl.ell / ncy : 1;
    const struct ogrid g = ogrid_of(nc, ncy);
    const uint32_t ncell = (uint32_t)g.ncell; /* (ogrow refused more) */
    const double r2 = (1 + jb->eps_c) * (1 + jb->eps_c);
    memset(s->cell, 0, (ncell + 1) * sizeof *s->cell);
    for (uint32_t q = 0; q < k; q++) {
        int32_t bx, by, bz;
        locate(&jb->pl, parts[q], &bx, &by, &bz, s->u + 3 * q);
        int32_t cx = (int32_t)(s->u[3 * q] / side), cy = (int32_t)(s->u[3 * q + 1] / sidey),
                cz = (int32_t)(s->u[3 * q + 2] / side);
        cx = cx < 0 ? 0 : cx >= nc ? nc - 1 : cx;
        cy = cy < 0 ? 0 : cy >= ncy ? ncy - 1 : cy;
        cz = cz < 0 ? 0 : cz >= nc ? nc - 1 : cz;
        s->cellof[q] = (uint32_t)((cx + 1) + g.px * ((cy + g.y0) + g.py * (cz + 1)));
        s->cell[s->cellof[q] + 1]++;
    }
    for (uint32_t c = 0; c < ncell; c++)
        s->cell[c + 1] += s->cell[c];
    for (uint32_t q = 0; q < k; q++)
        s->incell[s->cell[s->cellof[q]]++] = q;
    for (uint32_t c = ncell; c > 0; c--)
        s->cell[c] = s->cell[c - 1];
    s->cell[0] = 0;
    if (ocontacts(s, &g, k, r2))
        return -1;
    /* Breadth-first search over the contacts.  Fragments come in the order of
     * their smallest member, and the members of each in breadth-first order,
     * so every leading part of a fragment is connected (the dust-free variant
     * relies on it).  s->parent marks the particles found, s->label is the
     * queue. */
    uint32_t nf = 0, w = 0;
    for (uint32_t q = 0; q < k; q++)
        s->parent[q] = 0;
    for (uint32_t q0 = 0; q0 < k; q0++) {
        if (s->parent[q0])
            continue;
        const uint32_t first = w;
        s->parent[q0] = 1;
        s->label[w++] = q0;
        for (uint32_t head = first; head < w; head++) {
            const uint32_t q = s->label[head];
            for (uint32_t x = s->adj0[q]; x < s->adj0[q + 1]; x++) {
                const uint32_t o = s->adj[x];
                if (!s->parent[o]) {
                    s->parent[o] = 1;
                    s->label[w++] = o;
                }
            }
        }
        sizes[nf++] = w - first;
    }
    for (uint32_t i = 0; i < k; i++)
        member[i] = parts[s->label[i]];
    *nfo = nf;
    return 0;
}

static int ocolumn(const struct ojob *jb, struct oscratch *s, int32_t bc)
{
    const uint32_t a = jb->bcoff[bc], n = jb->bcoff[bc + 1] - a;
    jb->nf[bc] = 0;
    if (!n)
        return 0;
    /* Slabs of the box column. */
    int32_t bzmax = 0;
    for (uint32_t q = 0; q < n; q++)
        if (jb->slabof[jb->bysort[a + q]] > bzmax)
            bzmax = jb->slabof[jb->bysort[a + q]];
    if (ogrow(s, n, (size_t)bzmax + 1, ogrid_of(jb->nc, jb->ncy).ncell))
        return -1;
    memset(s->slab, 0, ((size_t)bzmax + 2) * sizeof *s->slab);
    for (uint32_t q = 0; q < n; q++)
        s->slab[jb->slabof[jb->bysort[a + q]] + 1]++;
    for (int32_t b = 0; b <= bzmax; b++)
        s->slab[b + 1] += s->slab[b];
    for (uint32_t q = 0; q < n; q++) {
        const uint32_t i = jb->bysort[a + q];
        s->idx[s->slab[jb->slabof[i]]++] = i;
    }
    /* s->slab[b] is now the end of slab b. */
    uint32_t first = 0, nf = 0;
    uint32_t *member = jb->fr->member + a, *sizes = jb->fr->sizebuf + a;
    for (int32_t b = 0; b <= bzmax; b++) {
        uint32_t k = s->slab[b] - first;
        uint32_t got = 0;
        if (k && obox(jb, s, s->idx + first, k, member + first, sizes + nf, &got))
            return -1;
        nf += got;
        first = s->slab[b];
    }
    jb->nf[bc] = nf;
    return 0;
}

fs_status fs_off_fragment(const fs_off *pk, double ell, const double shift[3], double eps_c,
                          int threads, fs_frags *fr, fs_error *e)
{
    const int32_t nbx = (int32_t)llround(pk->L / ell);
    const int32_t nby = pk->dim == 3 ? nbx : 1, nbc = nbx * nby;
    fs_status st = fs_frags_reserve(fr, pk->n, 2, e);
    if (st)
        return st;
    uint32_t *bcoff = calloc((size_t)nbc + 2, sizeof *bcoff);
    uint32_t *nf = calloc((size_t)nbc, sizeof *nf);
    uint32_t *bysort = fr->local; /* particle indices sorted by box column */
    if (!bcoff || !nf) {
        free(bcoff);
        free(nf);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    struct place pl = {pk, ell, {shift[0], shift[1], shift[2]}, nbx};
    /* Locate every particle once: its box column (kept in member[], which is
     * overwritten only later) and its slab. */
    int32_t *slabof = malloc((size_t)(pk->n ? pk->n : 1) * sizeof *slabof);
    if (!slabof) {
        free(bcoff);
        free(nf);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    uint32_t *bcof = fr->member;
    for (uint32_t i = 0; i < pk->n; i++) {
        int32_t bx, by, bz;
        double u[3];
        locate(&pl, i, &bx, &by, &bz, u);
        bcof[i] = (uint32_t)(bx + nbx * by);
        slabof[i] = bz;
        bcoff[bcof[i] + 1]++;
    }
    for (int32_t b = 0; b < nbc; b++)
        bcoff[b + 1] += bcoff[b];
    {
        uint32_t *cur = malloc(((size_t)nbc + 1) * sizeof *cur);
        if (!cur) {
            free(bcoff);
            free(nf);
            free(slabof);
            return fs_fail(e, FS_ENOMEM, "out of memory");
        }
        memcpy(cur, bcoff, ((size_t)nbc + 1) * sizeof *cur);
        for (uint32_t i = 0; i < pk->n; i++)
            bysort[cur[bcof[i]]++] = i;
        free(cur);
    }
    int32_t nc = (int32_t)floor(ell / (1 + eps_c));
    if (nc < 1)
        nc = 1;
    struct ojob jb = {pl, eps_c, nc, pk->dim == 3 ? nc : 1, bcoff, bysort, slabof, nf, fr};
    int failed = 0;
    (void)threads;
#ifdef FS_HAVE_OPENMP
#pragma omp parallel num_threads(threads) if (threads > 1)
#endif
    {
        struct oscratch s;
        memset(&s, 0, sizeof s);
#ifdef FS_HAVE_OPENMP
#pragma omp for schedule(dynamic, 1)
#endif
        for (int32_t bc = 0; bc < nbc; bc++)
            if (ocolumn(&jb, &s, bc)) {
#ifdef FS_HAVE_OPENMP
#pragma omp atomic write
#endif
                failed = 1;
            }
        ofree(&s);
    }
    free(slabof);
    if (failed) {
        free(bcoff);
        free(nf);
        return fs_fail(e, FS_ENOMEM, "out of memory for the fragmentation scratch");
    }
    fr->nfrag = fs_frag_offsets(nbc, bcoff, nf, fr->sizebuf, fr->start);
    free(bcoff);
    free(nf);
    return FS_OK;
}

void fs_off_local(const fs_off *pk, double ell, const double shift[3], uint32_t i, double u[3])
{
    struct place pl = {pk, ell, {shift[0], shift[1], shift[2]}, (int32_t)llround(pk->L / ell)};
    int32_t bx, by, bz;
    locate(&pl, i, &bx, &by, &bz, u);
}
