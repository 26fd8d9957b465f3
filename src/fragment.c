/* fragment.c: the fragmentation engine (MODEL.md §3.1).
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
    memset(fr, 0, sizeof *fr);
}

static fs_status frags_reserve(fs_frags *fr, uint32_t n, fs_error *e)
{
    if (fr->cap >= n && fr->start)
        return FS_OK;
    fs_frags_free(fr);
    size_t m = n ? n : 1;
    fr->start = malloc((m + 1) * sizeof *fr->start);
    fr->member = malloc(m * sizeof *fr->member);
    fr->sizebuf = malloc(m * sizeof *fr->sizebuf);
    if (!fr->start || !fr->member || !fr->sizebuf) {
        fs_frags_free(fr);
        return fs_fail(e, FS_ENOMEM, "out of memory for the fragment lists");
    }
    fr->cap = n;
    return FS_OK;
}

/* Per-thread scratch for one box. */
struct box_scratch {
    int32_t *grid;     /* (ell+2) x (elly+2) x (ell+2) cells: local particle index or -1;
                          the border stays -1, so neighbour lookups need no bounds checks */
    uint32_t *loc;     /* packed local site of each particle in the box */
    int32_t *site;     /* its cell in grid */
    int32_t *stack;
    uint32_t *col_p, *col_end;  /* active columns of the box column */
    uint32_t *col_ij;
};

struct job {
    const fs_lat *pk;
    int32_t ell, elly, nbx;
    int32_t shift[3];
    const uint32_t *bcoff;
    uint32_t *nf;          /* fragments per box column */
    int64_t *side;         /* bonds along x and y found per box column */
    fs_frags *fr;
};

static int64_t merge_count(const int32_t *a, uint32_t na, const int32_t *b, uint32_t nb)
{
    /* Branch-free merge of two sorted height lists: the comparisons are unpredictable. */
    int64_t n = 0;
    uint32_t i = 0, j = 0;
    while (i < na && j < nb) {
        int32_t x = a[i], y = b[j];
        n += x == y;
        i += x <= y;
        j += y <= x;
    }
    return n;
}

/* Bonds from column c to its +x (dir 0) or +y (dir 1) neighbour column, periodic. */
static int64_t face_bonds(const fs_lat *pk, uint32_t c, int dir)
{
    const uint32_t L = (uint32_t)pk->L, x = c % L, y = c / L;
    uint32_t d;
    if (dir == 0) {
        if (L < 2)
            return 0;
        d = (x + 1 == L ? 0 : x + 1) + L * y;
    } else {
        if (pk->ny < 2)
            return 0;
        d = x + L * (y + 1 == (uint32_t)pk->ny ? 0 : y + 1);
    }
    return merge_count(pk->z + pk->colstart[c], pk->colstart[c + 1] - pk->colstart[c],
                       pk->z + pk->colstart[d], pk->colstart[d + 1] - pk->colstart[d]);
}

static int scratch_init(struct box_scratch *s, int32_t ell, int32_t elly)
{
    size_t cells = (size_t)ell * (size_t)elly * (size_t)ell;
    size_t padded = (size_t)(ell + 2) * (size_t)(elly + 2) * (size_t)(ell + 2);
    size_t cols = (size_t)ell * (size_t)elly;
    s->grid = malloc(padded * sizeof *s->grid);
    s->loc = malloc(cells * sizeof *s->loc);
    s->site = malloc(cells * sizeof *s->site);
    /* one slot per particle plus one per neighbour probe that finds nothing */
    s->stack = malloc((cells + 8) * sizeof *s->stack);
    s->col_p = malloc(cols * sizeof *s->col_p);
    s->col_end = malloc(cols * sizeof *s->col_end);
    s->col_ij = malloc(cols * sizeof *s->col_ij);
    if (!s->grid || !s->loc || !s->site || !s->stack || !s->col_p || !s->col_end || !s->col_ij)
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
#define FS_PROBE(o)                                                                          \
    do {                                                                                     \
        int32_t u_ = grid[c + (o)];                                                          \
        grid[c + (o)] = -1;                                                                  \
        stack[top] = u_;                                                                     \
        top += u_ >= 0;                                                                      \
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

static void box_column(const struct job *jb, struct box_scratch *s, int32_t bc)
{
    const fs_lat *pk = jb->pk;
    const int32_t ell = jb->ell, elly = jb->elly, L = pk->L;
    const int32_t bx = bc % jb->nbx, by = bc / jb->nbx;
    uint32_t nact = 0;
    int64_t side = 0;
    for (int32_t j = 0; j < elly; j++)
        for (int32_t i = 0; i < ell; i++) {
            int32_t x = (bx * ell + i + jb->shift[0]) % L;
            int32_t y = pk->dim == 3 ? (by * ell + j + jb->shift[1]) % L : 0;
            uint32_t c = (uint32_t)x + (uint32_t)L * (uint32_t)y;
            /* Bonds that leave the box column through its +x and +y faces. */
            if (i == ell - 1)
                side += face_bonds(pk, c, 0);
            if (j == elly - 1 && pk->dim == 3)
                side += face_bonds(pk, c, 1);
            if (pk->colstart[c] < pk->colstart[c + 1]) {
                s->col_p[nact] = pk->colstart[c];
                s->col_end[nact] = pk->colstart[c + 1];
                s->col_ij[nact] = fs_lat_pack((uint32_t)i, (uint32_t)j, 0);
                nact++;
            }
        }
    const int32_t zoff = (ell - jb->shift[2] % ell) % ell;
    const int32_t sy = ell + 2, sz = (ell + 2) * (elly + 2);
    uint32_t w = jb->bcoff[bc];
    uint32_t *sizes = jb->fr->sizebuf + jb->bcoff[bc];
    uint32_t nf = 0;
    while (nact) {
        /* The lowest non-empty box of this box column. */
        int32_t bz = INT32_MAX;
        for (uint32_t a = 0; a < nact; a++) {
            int32_t b = (pk->z[s->col_p[a]] + zoff) / ell;
            if (b < bz)
                bz = b;
        }
        const int32_t z0 = bz * ell - zoff;
        uint32_t k = 0;
        for (uint32_t a = 0; a < nact;) {
            uint32_t p = s->col_p[a], end = s->col_end[a];
            uint32_t ij = s->col_ij[a];
            int32_t site0 = (int32_t)(ij & FS_PACK_MASK) + 1 +
                            ((int32_t)((ij >> FS_PACK_BITS) & FS_PACK_MASK) + 1) * sy + sz;
            while (p < end && pk->z[p] - z0 < ell) {
                int32_t l = pk->z[p] - z0;
                s->loc[k] = ij | ((uint32_t)l << (2 * FS_PACK_BITS));
                s->site[k] = site0 + l * sz;
                s->grid[site0 + l * sz] = (int32_t)k;
                k++;
                p++;
            }
            if (p == end) {
                /* Column exhausted: the last active column takes its place (and
                 * is visited next, at the same a).  Deterministic, O(1). */
                nact--;
                s->col_p[a] = s->col_p[nact];
                s->col_end[a] = s->col_end[nact];
                s->col_ij[a] = s->col_ij[nact];
            } else {
                s->col_p[a] = p;
                a++;
            }
        }
        /* Bonds inside the box along +x and +y (the border cells are empty). */
        for (uint32_t q = 0; q < k; q++) {
            const int32_t c = s->site[q];
            side += (s->grid[c + 1] >= 0) + (s->grid[c + sy] >= 0);
        }
        uint32_t got = box_components(s, k, ell, elly, jb->fr->member + w, sizes + nf);
        nf += got;
        w += k;
    }
    jb->nf[bc] = nf;
    jb->side[bc] = side;
}

fs_status fs_lat_fragment(const fs_lat *pk, int32_t ell, const int32_t shift[3], int threads,
                          fs_frags *fr, int64_t *side_bonds, fs_error *e)
{
    const int32_t L = pk->L;
    const int32_t nbx = L / ell, nby = pk->dim == 3 ? L / ell : 1;
    const int32_t nbc = nbx * nby;
    const int32_t elly = pk->dim == 3 ? ell : 1;
    fs_status st = frags_reserve(fr, pk->n, e);
    if (st)
        return st;
    uint32_t *bcoff = calloc((size_t)nbc + 1, sizeof *bcoff);
    uint32_t *nf = calloc((size_t)nbc, sizeof *nf);
    int64_t *side = calloc((size_t)nbc, sizeof *side);
    if (!bcoff || !nf || !side) {
        free(bcoff);
        free(nf);
        free(side);
        return fs_fail(e, FS_ENOMEM, "out of memory");
    }
    for (uint32_t c = 0; c < pk->ncol; c++) {
        int32_t x = (int32_t)(c % (uint32_t)L), y = (int32_t)(c / (uint32_t)L);
        int32_t bx = ((x - shift[0] % ell + L) % L) / ell;
        int32_t by = pk->dim == 3 ? ((y - shift[1] % ell + L) % L) / ell : 0;
        bcoff[bx + nbx * by + 1] += pk->colstart[c + 1] - pk->colstart[c];
    }
    for (int32_t b = 0; b < nbc; b++)
        bcoff[b + 1] += bcoff[b];

    struct job jb = {pk, ell, elly, nbx, {shift[0] % ell, shift[1] % ell, shift[2] % ell},
                     bcoff, nf, side, fr};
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
    if (failed) {
        free(bcoff);
        free(nf);
        free(side);
        return fs_fail(e, FS_ENOMEM, "out of memory for the fragmentation scratch");
    }
    /* Compact the per-box-column sizes into offsets, in canonical order. */
    uint32_t f = 0, off = 0;
    for (int32_t bc = 0; bc < nbc; bc++) {
        const uint32_t *sz = fr->sizebuf + bcoff[bc];
        for (uint32_t q = 0; q < nf[bc]; q++) {
            fr->start[f++] = off;
            off += sz[q];
        }
    }
    fr->start[f] = off;
    fr->nfrag = f;
    int64_t sb = 0;
    for (int32_t bc = 0; bc < nbc; bc++)
        sb += side[bc];
    if (side_bonds)
        *side_bonds = sb;
    free(bcoff);
    free(nf);
    free(side);
    return FS_OK;
}
