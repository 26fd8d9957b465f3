/* fragment.c: the fragmentation engine (docs/model.md §4).
 *
 * Knives of period ell cut space into boxes; the fragments are the connected
 * components of the bond graph inside each box.  The work goes box column by
 * box column (an ell x ell stack of boxes), and inside it box by box, using a
 * scratch grid of ell^D cells per thread, so memory stays O(N) however tall
 * or porous the packing is.  A box column's particles occupy a range of the
 * member array known in advance (from the column counts), so threads write
 * their fragments in place and the canonical order does not depend on the
 * number of threads.
 */
#include "internal.h"

#include <stdlib.h>
#include <string.h>
#ifdef FS_HAVE_OPENMP
#include <omp.h>
#endif

void fs_frags_free(fs_frags *fr)
{
    free(fr->start);
    free(fr->member);
    free(fr->sizebuf);
    free(fr->local);
    memset(fr, 0, sizeof *fr);
}

fs_status fs_frags_reserve(fs_frags *fr, uint32_t n, int nscratch, fs_error *e)
{
    if (fr->cap >= n && fr->start && (nscratch < 1 || fr->sizebuf) && (nscratch < 2 || fr->local))
        return FS_OK;
    fs_frags_free(fr);
    size_t m = n ? n : 1;
    fr->start = malloc((m + 1) * sizeof *fr->start);
    fr->member = malloc(m * sizeof *fr->member);
    if (nscratch >= 1)
        fr->sizebuf = malloc(m * sizeof *fr->sizebuf);
    if (nscratch >= 2)
        fr->local = malloc(m * sizeof *fr->local);
    if (!fr->start || !fr->member || (nscratch >= 1 && !fr->sizebuf) ||
        (nscratch >= 2 && !fr->local)) {
        fs_frags_free(fr);
        return fs_fail(e, FS_ENOMEM, "out of memory for the fragment lists");
    }
    fr->cap = n;
    return FS_OK;
}

/* Per-thread scratch for one box. */
struct box_scratch {
    int32_t *grid; /* (ell+2) x (elly+2) x (ell+2) cells: local particle index or -1;
                          the border stays -1, so neighbour lookups need no bounds checks */
    uint32_t *loc; /* packed local site of each particle in the box */
    int32_t *site; /* its cell in grid */
    int32_t *stack;
    uint32_t *col_p, *col_end; /* non-empty columns of the box column */
    uint32_t *col_ij;
    uint32_t *slab;  /* particles per height slab of the box column */
    uint32_t *hslab; /* the same for its halo */
    uint32_t slabcap;
    uint32_t *halo; /* packed sites of the halo: the columns just past the
                                   +x and +y faces, for the bonds that cross them */
    uint32_t halocap;
    uint32_t *up; /* per column of the box column: 2 + the slab whose top
                                   layer is occupied there (bonds across slab faces) */
};

struct job {
    const fs_lat *pk;
    int32_t ell, elly, nbx;
    int32_t shift[3];
    const uint32_t *bcoff;
    uint32_t *nf;   /* fragments per box column */
    int64_t *bonds; /* bonds found per box column (each counted once) */
    fs_frags *fr;
};

static int scratch_init(struct box_scratch *s, int32_t ell, int32_t elly)
{
    size_t cells = (size_t)ell * (size_t)elly * (size_t)ell;
    size_t padded = (size_t)(ell + 2) * (size_t)(elly + 2) * (size_t)(ell + 2);
    size_t cols = (size_t)ell * (size_t)elly;
    size_t allcols = cols + (size_t)ell + (size_t)elly; /* with the halo */
    s->grid = malloc(padded * sizeof *s->grid);
    s->loc = malloc(cells * sizeof *s->loc);
    s->site = malloc(cells * sizeof *s->site);
    /* one slot per particle plus one per neighbour probe that finds nothing */
    s->stack = malloc((cells + 8) * sizeof *s->stack);
    s->col_p = malloc(allcols * sizeof *s->col_p);
    s->col_end = malloc(allcols * sizeof *s->col_end);
    s->col_ij = malloc(allcols * sizeof *s->col_ij);
    s->slab = s->hslab = s->halo = NULL;
    s->slabcap = s->halocap = 0;
    s->up = malloc(cols * sizeof *s->up);
    if (!s->grid || !s->loc || !s->site || !s->stack || !s->col_p || !s->col_end || !s->col_ij ||
        !s->up)
        return -1;
    for (size_t i = 0; i < padded; i++)
        s->grid[i] = -1;
    return 0;
}

static void scratch_free(struct box_scratch *s)
{
    free(s->grid);
    free(s->loc);
    free(s->stack);
    free(s->site);
    free(s->col_p);
    free(s->col_end);
    free(s->col_ij);
    free(s->slab);
    free(s->hslab);
    free(s->halo);
    free(s->up);
}

/* Components of the k particles of one box (packed sites in s->loc, cells in
 * s->site, indices in s->grid) by depth-first search.  A particle is taken out
 * of the grid when it is found, so the search needs no visited flags and
 * leaves the grid empty; the probes are branch-free (an empty cell pushes -1,
 * which the stack pointer does not keep). */
static uint32_t box_components(struct box_scratch *s, uint32_t k, int32_t ell, int32_t elly,
                               uint32_t *restrict member, uint32_t *restrict sizes)
{
    const int32_t dy = ell + 2, dz = (ell + 2) * (elly + 2);
    int32_t *restrict grid = s->grid, *restrict stack = s->stack;
    const int32_t *restrict site = s->site;
    const uint32_t *restrict loc = s->loc;
    uint32_t nfrag = 0, w = 0;
#define FS_PROBE(o)                                                                                \
    do {                                                                                           \
        int32_t u_ = grid[c + (o)];                                                                \
        grid[c + (o)] = -1;                                                                        \
        stack[top] = u_;                                                                           \
        top += u_ >= 0;                                                                            \
    } while (0)
    for (uint32_t q = 0; q < k; q++) {
        if (grid[site[q]] < 0)
            continue; /* already in an earlier fragment */
        uint32_t first = w;
        int32_t top = 0;
        stack[top++] = (int32_t)q;
        grid[site[q]] = -1;
        while (top) {
            const int32_t v = stack[--top];
            member[w++] = loc[v];
            const int32_t c = site[v];
            FS_PROBE(1);
            FS_PROBE(-1);
            FS_PROBE(dy);
            FS_PROBE(-dy);
            FS_PROBE(dz);
            FS_PROBE(-dz);
        }
        sizes[nfrag++] = w - first;
    }
#undef FS_PROBE
    return nfrag;
}

/* *p to exactly cap entries (keeps the old block when that fails). */
static int grow_to(uint32_t **p, uint32_t cap)
{
    uint32_t *q = realloc(*p, (size_t)cap * sizeof *q);
    if (!q)
        return -1;
    *p = q;
    return 0;
}

static int grow(uint32_t **p, uint32_t *cap, uint32_t need)
{
    if (need <= *cap)
        return 0;
    uint32_t c = 2 * need;
    uint32_t *q = realloc(*p, (size_t)c * sizeof *q);
    if (!q)
        return -1;
    *p = q;
    *cap = c;
    return 0;
}

/* What the steps of one box column share. */
struct bcol {
    int32_t ell, elly, zoff;
    uint32_t ncols;      /* columns of the box column: the halo's slots start here */
    uint32_t nact, nhal; /* non-empty columns inside it and in its halo */
    uint32_t nslab;      /* height slabs (boxes) up to the highest particle */
    uint64_t M;          /* division by ell as a multiplication (see slab_of) */
    uint32_t *member;    /* the box column's part of the member array */
};

/* The slab of height v.  Division by ell as a multiplication (Lemire, Kaser &
 * Kurz 2019: exact for every 32-bit dividend); a branch per slab change would
 * mispredict. */
static inline uint32_t slab_of(const struct bcol *w, int32_t v)
{
    return w->ell > 1 ? (uint32_t)(((fs_u128)w->M * (uint32_t)(v + w->zoff)) >> 64)
                      : (uint32_t)(v + w->zoff);
}

/* The packed box-local site of a particle at height v in slab slab of column
 * ij: its layer inside the slab goes in the top bits. */
static inline uint32_t slab_site(const struct bcol *w, uint32_t ij, int32_t v, uint32_t slab)
{
    const uint32_t l = (uint32_t)(v + w->zoff) - slab * (uint32_t)w->ell;
    return ij | (l << (2 * FS_PACK_BITS));
}

/* The cell in the scratch grid of a packed site (the grid has a border of one). */
static inline int32_t grid_cell(uint32_t pv, int32_t sy, int32_t sz)
{
    return (int32_t)(pv & FS_PACK_MASK) + 1 +
           ((int32_t)((pv >> FS_PACK_BITS) & FS_PACK_MASK) + 1) * sy +
           ((int32_t)(pv >> (2 * FS_PACK_BITS)) + 1) * sz;
}

/* The column of the box column under packed site pv. */
static inline uint32_t site_column(uint32_t pv, int32_t ell)
{
    return (pv & FS_PACK_MASK) + (uint32_t)ell * ((pv >> FS_PACK_BITS) & FS_PACK_MASK);
}

/* Columns of the box column (local i, j < ell) and of its halo (i = ell or
 * j = ell) that hold particles, into s->col_*; returns the largest height
 * inside the box column (-1: it is empty). */
static int32_t box_columns(const struct job *jb, struct box_scratch *s, int32_t bc, struct bcol *w)
{
    const fs_lat *pk = jb->pk;
    const int32_t ell = jb->ell, elly = jb->elly, L = pk->L;
    const int32_t bx = bc % jb->nbx, by = bc / jb->nbx;
    const int32_t *z = pk->z;
    int32_t zmax = -1;
    const int xhalo = L > 1, yhalo = pk->dim == 3 && L > 1;
    w->nact = w->nhal = 0;
    for (int32_t j = 0; j < elly + yhalo; j++)
        for (int32_t i = 0; i < ell + xhalo; i++) {
            int inside = i < ell && j < elly;
            if (!inside && (i == ell) == (j == elly))
                continue; /* the corner is not needed */
            /* < L + ell: one subtraction wraps it (no division in this loop) */
            int32_t x = bx * ell + i + jb->shift[0];
            x = x >= L ? x - L : x;
            int32_t y = pk->dim == 3 ? by * ell + j + jb->shift[1] : 0;
            y = y >= L ? y - L : y;
            uint32_t c = (uint32_t)x + (uint32_t)L * (uint32_t)y;
            if (pk->colstart[c] == pk->colstart[c + 1])
                continue;
            uint32_t at = inside ? w->nact++ : w->ncols + w->nhal++;
            s->col_p[at] = pk->colstart[c];
            s->col_end[at] = pk->colstart[c + 1];
            s->col_ij[at] = fs_lat_pack((uint32_t)i, (uint32_t)j, 0);
            if (inside)
                for (uint32_t p = pk->colstart[c]; p < pk->colstart[c + 1]; p++)
                    zmax = z[p] > zmax ? z[p] : zmax;
        }
    return zmax;
}

/* Bucket the particles of the box column by slab into w->member, and those of
 * its halo into s->halo (halo particles above the top slab bond with nothing
 * and are dropped).  Afterwards s->slab[b] and s->hslab[b] are the ends of
 * slab b.  -1: out of memory. */
static int bucket_slabs(const int32_t *z, struct box_scratch *s, const struct bcol *wp)
{
    /* A copy the stores into the member array cannot alias, so that the
     * constants stay in registers in the loops. */
    const struct bcol wc = *wp, *w = &wc;
    const uint32_t nslab = w->nslab, ncols = w->ncols, nhal = w->nhal;
    uint32_t hcap = s->slabcap;
    if (grow(&s->slab, &s->slabcap, nslab + 1) ||
        (s->slabcap != hcap || !s->hslab ? grow_to(&s->hslab, s->slabcap) : 0))
        return -1;
    uint32_t *cnt = s->slab, *hcnt = s->hslab;
    memset(cnt, 0, (nslab + 1) * sizeof *cnt);
    memset(hcnt, 0, (nslab + 1) * sizeof *hcnt);
    /* Pass 1: count the particles of every slab. */
    for (uint32_t a = 0; a < w->nact; a++)
        for (uint32_t p = s->col_p[a]; p < s->col_end[a]; p++)
            cnt[slab_of(w, z[p]) + 1]++;
    uint32_t nh = 0;
    for (uint32_t a = ncols; a < ncols + nhal; a++)
        for (uint32_t p = s->col_p[a]; p < s->col_end[a]; p++) {
            uint32_t b = slab_of(w, z[p]);
            if (b < nslab) {
                hcnt[b + 1]++;
                nh++;
            }
        }
    for (uint32_t b = 0; b < nslab; b++) {
        cnt[b + 1] += cnt[b];
        hcnt[b + 1] += hcnt[b];
    }
    if (grow(&s->halo, &s->halocap, nh + 1))
        return -1;
    /* Pass 2: packed box-local sites into the member array (halo: its buffer), by slab. */
    for (uint32_t a = 0; a < w->nact; a++) {
        const uint32_t end = s->col_end[a], ij = s->col_ij[a];
        for (uint32_t p = s->col_p[a]; p < end; p++) {
            const uint32_t slab = slab_of(w, z[p]);
            w->member[cnt[slab]++] = slab_site(w, ij, z[p], slab);
        }
    }
    for (uint32_t a = ncols; a < ncols + nhal; a++) {
        const uint32_t end = s->col_end[a], ij = s->col_ij[a];
        for (uint32_t p = s->col_p[a]; p < end; p++) {
            const uint32_t slab = slab_of(w, z[p]);
            if (slab >= nslab)
                continue;
            s->halo[hcnt[slab]++] = slab_site(w, ij, z[p], slab);
        }
    }
    return 0;
}

/* The bonds of the k particles of box (slab) b, loaded into the grid with its
 * hk halo particles: towards +x, +y (into the box or the halo) and +z (inside
 * the box); and from the slab below, whose top layer is in s->up.  Then
 * records this box's top layer in s->up for the slab above. */
static int64_t box_bonds(struct box_scratch *s, const struct bcol *w, uint32_t k, uint32_t b)
{
    const int32_t ell = w->ell, sy = ell + 2, sz = (ell + 2) * (w->elly + 2);
    int64_t bonds = 0;
    for (uint32_t q = 0; q < k; q++) {
        const int32_t c = s->site[q];
        bonds += (s->grid[c + 1] != -1) + (s->grid[c + sy] != -1) + (s->grid[c + sz] >= 0);
        const uint32_t pv = s->loc[q], l = pv >> (2 * FS_PACK_BITS);
        bonds += l == 0 && s->up[site_column(pv, ell)] == b + 1; /* slab b - 1's top layer */
    }
    for (uint32_t q = 0; q < k; q++) {
        const uint32_t pv = s->loc[q];
        if (pv >> (2 * FS_PACK_BITS) == (uint32_t)ell - 1)
            s->up[site_column(pv, ell)] = b + 2;
    }
    return bonds;
}

/* Box by box (slab by slab) of a bucketed box column: count the bonds and find
 * the fragments, whose sizes go to sizes; returns their number. */
static uint32_t slab_fragments(struct box_scratch *s, const struct bcol *w, uint32_t *sizes,
                               int64_t *bonds)
{
    const int32_t ell = w->ell, elly = w->elly, sy = ell + 2, sz = (ell + 2) * (elly + 2);
    const uint32_t *cnt = s->slab, *hcnt = s->hslab;
    uint32_t *const member = w->member;
    uint32_t nf = 0, first = 0, hfirst = 0;
    memset(s->up, 0, (size_t)w->ncols * sizeof *s->up);
    for (uint32_t b = 0; b < w->nslab; b++) {
        const uint32_t k = cnt[b] - first, hk = hcnt[b] - hfirst;
        if (k) {
            for (uint32_t q = 0; q < k; q++) {
                const uint32_t pv = member[first + q];
                const int32_t site = grid_cell(pv, sy, sz);
                s->loc[q] = pv;
                s->site[q] = site;
                s->grid[site] = (int32_t)q;
            }
            for (uint32_t q = 0; q < hk; q++)
                s->grid[grid_cell(s->halo[hfirst + q], sy, sz)] = -2; /* bonds, not members */
            *bonds += box_bonds(s, w, k, b);
            for (uint32_t q = 0; q < hk; q++)
                s->grid[grid_cell(s->halo[hfirst + q], sy, sz)] = -1;
            nf += box_components(s, k, ell, elly, member + first, sizes + nf);
        }
        first = cnt[b];
        hfirst = hcnt[b];
    }
    return nf;
}

/* One box column: bucket its particles by box (height slab) into their part of
 * the member array, and the particles of its halo columns into a buffer; then,
 * box by box, count the bonds (each once: towards +x, +y, +z) and find the
 * fragments.  Heights need not be sorted within a column. */
static void box_column(const struct job *jb, struct box_scratch *s, int32_t bc)
{
    const int32_t ell = jb->ell;
    struct bcol w = {
        .ell = ell,
        .elly = jb->elly,
        .zoff = (ell - jb->shift[2] % ell) % ell,
        .ncols = (uint32_t)(ell * jb->elly),
        .M = ell > 1 ? UINT64_MAX / (uint64_t)ell + 1 : 0,
        .member = jb->fr->member + jb->bcoff[bc],
    };
    const int32_t zmax = box_columns(jb, s, bc, &w);
    jb->bonds[bc] = 0;
    jb->nf[bc] = 0;
    if (!w.nact)
        return;
    w.nslab = (uint32_t)((zmax + w.zoff) / ell) + 1;
    if (bucket_slabs(jb->pk->z, s, &w)) {
        jb->nf[bc] = UINT32_MAX; /* out of memory: reported by the caller */
        return;
    }
    int64_t bonds = 0;
    jb->nf[bc] = slab_fragments(s, &w, jb->fr->sizebuf + jb->bcoff[bc], &bonds);
    jb->bonds[bc] = bonds;
}

void fs_frag_drop_order(uint64_t seed, int64_t cycle, uint32_t n, uint32_t *order)
{
    fs_rng ro = fs_rng_key(seed, (uint64_t)cycle, FS_RNG_ORDER, 0);
    for (uint32_t i = 0; i < n; i++)
        order[i] = i;
    for (uint32_t i = n; i > 1; i--) {
        uint32_t j = (uint32_t)fs_rng_below(&ro, i), t = order[i - 1];
        order[i - 1] = order[j];
        order[j] = t;
    }
}

uint32_t fs_frag_offsets(int32_t nbc, const uint32_t *bcoff, const uint32_t *nf,
                         const uint32_t *sizebuf, uint32_t *start)
{
    uint32_t f = 0, off = 0;
    for (int32_t bc = 0; bc < nbc; bc++) {
        const uint32_t *sz = sizebuf + bcoff[bc];
        for (uint32_t q = 0; q < nf[bc]; q++) {
            start[f++] = off;
            off += sz[q];
        }
    }
    start[f] = off;
    return f;
}

fs_status fs_lat_fragment(const fs_lat *pk, int32_t ell, const int32_t shift[3], int threads,
                          fs_frags *fr, int64_t *bonds_out, fs_error *e)
{
    const int32_t L = pk->L;
    const int32_t nbx = L / ell, nby = pk->dim == 3 ? L / ell : 1;
    const int32_t nbc = nbx * nby;
    const int32_t elly = pk->dim == 3 ? ell : 1;
    fs_status st = fs_frags_reserve(fr, pk->n, 1, e);
    if (st)
        return st;
    uint32_t *bcoff = calloc((size_t)nbc + 1, sizeof *bcoff);
    uint32_t *nf = calloc((size_t)nbc, sizeof *nf);
    int64_t *bonds = calloc((size_t)nbc, sizeof *bonds);
    if (!bcoff || !nf || !bonds) {
        free(bcoff);
        free(nf);
        free(bonds);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    /* The box column of every column, from per-axis tables (the divisions
     * stay out of the loop over the L^2 columns). */
    int32_t *bxof = malloc((size_t)L * sizeof *bxof);
    if (!bxof) {
        free(bcoff);
        free(nf);
        free(bonds);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    for (int32_t x = 0; x < L; x++)
        bxof[x] = ((x - shift[0] % ell + L) % L) / ell;
    for (int32_t y = 0, c = 0; y < pk->ny; y++) {
        const int32_t rowbase = pk->dim == 3 ? nbx * (((y - shift[1] % ell + L) % L) / ell) + 1 : 1;
        for (int32_t x = 0; x < L; x++, c++)
            bcoff[bxof[x] + rowbase] += pk->colstart[c + 1] - pk->colstart[c];
    }
    free(bxof);
    for (int32_t b = 0; b < nbc; b++)
        bcoff[b + 1] += bcoff[b];

    struct job jb = {pk,    ell, elly,  nbx, {shift[0] % ell, shift[1] % ell, shift[2] % ell},
                     bcoff, nf,  bonds, fr};
    int failed = 0;
    (void)threads;
#ifdef FS_HAVE_OPENMP
#pragma omp parallel num_threads(threads) if (threads > 1)
#endif
    {
        struct box_scratch s;
        int ok = scratch_init(&s, ell, elly) == 0;
        if (!ok) {
#ifdef FS_HAVE_OPENMP
#pragma omp atomic write
#endif
            failed = 1;
        }
#ifdef FS_HAVE_OPENMP
#pragma omp for schedule(dynamic, 1)
#endif
        for (int32_t bc = 0; bc < nbc; bc++)
            if (ok)
                box_column(&jb, &s, bc);
        scratch_free(&s);
    }
    for (int32_t bc = 0; bc < nbc; bc++)
        if (nf[bc] == UINT32_MAX)
            failed = 1;
    if (failed) {
        free(bcoff);
        free(nf);
        free(bonds);
        return fs_fail(e, FS_ENOMEM, "out of memory for the fragmentation scratch");
    }
    fr->nfrag = fs_frag_offsets(nbc, bcoff, nf, fr->sizebuf, fr->start);
    int64_t nb = 0;
    for (int32_t bc = 0; bc < nbc; bc++)
        nb += bonds[bc];
    if (bonds_out)
        *bonds_out = nb;
    free(bcoff);
    free(nf);
    free(bonds);
    return FS_OK;
}

/* ------------------------------------------- fragment ids of a packing */

/* Union-find whose root is always the smallest index of its set, so that
 * p[i] <= i everywhere (path halving keeps it). */
static uint32_t uf_find(int32_t *p, uint32_t i)
{
    while ((uint32_t)p[i] != i) {
        p[i] = p[p[i]];
        i = (uint32_t)p[i];
    }
    return i;
}

static void uf_join(int32_t *p, uint32_t a, uint32_t b)
{
    a = uf_find(p, a);
    b = uf_find(p, b);
    if (a < b)
        p[b] = (int32_t)a;
    else if (b < a)
        p[a] = (int32_t)b;
}

/* Parents (p[i] <= i, roots p[i] = i) into labels 0, 1, ... in the order of
 * first appearance: going up, a root takes the next label and any other
 * index the label its parent, a smaller index, already holds. */
static void uf_label(int32_t *p, uint32_t n)
{
    int32_t next = 0;
    for (uint32_t i = 0; i < n; i++)
        p[i] = (uint32_t)p[i] == i ? next++ : p[p[i]];
}

/* Join the equal heights of two sorted columns. */
static void join_columns(int32_t *p, const fs_lat *pk, uint32_t c, uint32_t d)
{
    uint32_t i = pk->colstart[c], j = pk->colstart[d];
    const uint32_t ie = pk->colstart[c + 1], je = pk->colstart[d + 1];
    while (i < ie && j < je) {
        if (pk->z[i] == pk->z[j])
            uf_join(p, i, j);
        const int32_t a = pk->z[i], b = pk->z[j];
        i += a <= b;
        j += b <= a;
    }
}

void fs_lat_fragment_ids(const fs_lat *pk, int32_t ell, const int32_t shift[3], int32_t *id)
{
    const uint32_t L = (uint32_t)pk->L, ny = (uint32_t)pk->ny, E = (uint32_t)ell;
    const uint32_t s0 = (uint32_t)(shift[0] % ell), s1 = (uint32_t)(shift[1] % ell);
    const uint32_t zoff = (E - (uint32_t)(shift[2] % ell)) % E;
    for (uint32_t i = 0; i < pk->n; i++)
        id[i] = (int32_t)i;
    for (uint32_t c = 0; c < pk->ncol; c++) {
        const uint32_t x = c % L, y = c / L;
        for (uint32_t i = pk->colstart[c]; i + 1 < pk->colstart[c + 1]; i++)
            if (pk->z[i + 1] == pk->z[i] + 1 && ((uint32_t)pk->z[i] + 1 + zoff) % E != 0)
                uf_join(id, i, i + 1);
        /* a knife plane lies between x and x + 1 when x + 1 - s0 is a multiple of ell */
        if (L > 1 && (x + 1 + E - s0) % E != 0)
            join_columns(id, pk, c, (x + 1 == L ? 0 : x + 1) + L * y);
        if (ny > 1 && (y + 1 + E - s1) % E != 0)
            join_columns(id, pk, c, x + L * (y + 1 == ny ? 0 : y + 1));
    }
    uf_label(id, pk->n);
}

fs_status fs_frags_ids(const fs_frags *fr, uint32_t n, int32_t *id, fs_error *e)
{
    int32_t *lab = malloc((size_t)(fr->nfrag ? fr->nfrag : 1) * sizeof *lab);
    if (!lab)
        return fs_fail(e, FS_ENOMEM, "out of memory for the fragment ids");
    for (uint32_t i = 0; i < n; i++)
        id[i] = -1;
    for (uint32_t f = 0; f < fr->nfrag; f++) {
        lab[f] = -1;
        for (uint32_t k = fr->start[f]; k < fr->start[f + 1]; k++)
            id[fr->member[k]] = (int32_t)f;
    }
    int32_t next = 0;
    for (uint32_t i = 0; i < n; i++)
        if (id[i] >= 0)
            id[i] = lab[id[i]] >= 0 ? lab[id[i]] : (lab[id[i]] = next++);
    free(lab);
    return FS_OK;
}
