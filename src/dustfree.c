/* dustfree.c: the dust-free variant (docs/model.md §9) on a fragment list, and the
 * automatic dust threshold.  Works on any model's list (start offsets into a
 * member array of 32-bit entries: packed sites or particle indices), because
 * a duplicated chunk is just its members listed twice.
 *
 * Dust: fragments of mass < m*; chunks: mass >= m*.  The dust fragments are
 * taken in a random order (one keyed stream per cycle); repeatedly a chunk is
 * chosen uniformly among the cut's chunks and duplicated, and the same mass of
 * dust is removed from the front of that order, the last dust fragment partly
 * (from the end of its member list, so that its leading members stay: both
 * fragmentation engines list members depth- or breadth-first, which keeps a
 * leading part connected); this stops when the dust left weighs less than the
 * lightest chunk.  The dust left is sedimented with the chunks and their
 * duplicates.  Mass is conserved exactly.
 */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

fs_status fs_dustfree(const fs_frags *in, uint32_t mstar, fs_rng *rng, fs_dust_out *o, fs_error *e)
{
    const uint32_t nfrag = in->nfrag, *start = in->start, *member = in->member;
    const uint32_t n = start[nfrag];
    uint32_t nchunk = 0, ndust = 0, mmin = UINT32_MAX;
    uint64_t dust_mass = 0;
    for (uint32_t f = 0; f < nfrag; f++) {
        uint32_t m = start[f + 1] - start[f];
        if (m >= mstar) {
            nchunk++;
            mmin = m < mmin ? m : mmin;
        } else {
            ndust++;
            dust_mass += m;
        }
    }
    uint32_t *chunk = malloc((nchunk + 1) * sizeof *chunk),
             *dust = malloc((ndust + 1) * sizeof *dust);
    /* every fragment has a member and the mass is kept: at most n fragments */
    fs_error sub;
    if (!chunk || !dust || fs_frags_reserve(&o->fr, n, 0, &sub)) {
        free(chunk);
        free(dust);
        return fs_fail(e, FS_ENOMEM, "out of memory for the dust-free variant");
    }
    uint32_t *const ostart = o->fr.start, *const omember = o->fr.member;
    nchunk = ndust = 0;
    for (uint32_t f = 0; f < nfrag; f++) {
        if (start[f + 1] - start[f] >= mstar)
            chunk[nchunk++] = f;
        else
            dust[ndust++] = f;
    }
    for (uint32_t i = ndust; i > 1; i--) { /* random order of the dust */
        uint32_t j = (uint32_t)fs_rng_below(rng, i), t = dust[i - 1];
        dust[i - 1] = dust[j];
        dust[j] = t;
    }
    uint32_t nf = 0, w = 0;
#define EMIT(f, len)                                                                               \
    do {                                                                                           \
        ostart[nf++] = w;                                                                          \
        memcpy(omember + w, member + start[f], (size_t)(len) * sizeof *member);                    \
        w += (len);                                                                                \
    } while (0)
    for (uint32_t c = 0; c < nchunk; c++)
        EMIT(chunk[c], start[chunk[c] + 1] - start[chunk[c]]);
    /* d: next dust fragment; used: members of it already removed (from its end) */
    uint32_t d = 0, cut_from_last = 0;
    o->removed = 0;
    o->duplicated = 0;
    while (nchunk && dust_mass >= mmin) {
        uint32_t c = chunk[fs_rng_below(rng, nchunk)];
        uint32_t m = start[c + 1] - start[c];
        if (dust_mass < m)
            continue; /* this chunk is heavier than the dust left: choose again */
        EMIT(c, m);
        o->duplicated++;
        uint32_t need = m;
        while (need) {
            uint32_t left = start[dust[d] + 1] - start[dust[d]] - cut_from_last;
            if (left <= need) {
                need -= left;
                d++;
                cut_from_last = 0;
            } else {
                cut_from_last += need;
                need = 0;
            }
        }
        dust_mass -= m;
        o->removed += m;
    }
    /* The dust that is left; the partly removed fragment keeps its leading
     * members, which both engines list in an order (depth- or breadth-first
     * over the contacts) that makes every leading part connected. */
    for (uint32_t k = d; k < ndust; k++) {
        uint32_t len = start[dust[k] + 1] - start[dust[k]] - (k == d ? cut_from_last : 0);
        if (len)
            EMIT(dust[k], len);
    }
#undef EMIT
    ostart[nf] = w;
    o->fr.nfrag = nf;
    free(chunk);
    free(dust);
    if (w != n)
        return fs_fail(e, FS_ECHECK, "dust-free: mass not conserved (%u of %u)", w, n);
    return FS_OK;
}

fs_status fs_dustfree_in_place(fs_frags *fr, uint32_t mstar, fs_rng *rng, fs_dust_out *o,
                               fs_error *e)
{
    const uint32_t n = fr->start[fr->nfrag];
    fs_status st = fs_dustfree(fr, mstar, rng, o, e);
    if (st)
        return st;
    memcpy(fr->start, o->fr.start, ((size_t)o->fr.nfrag + 1) * sizeof *fr->start);
    memcpy(fr->member, o->fr.member, (size_t)n * sizeof *fr->member);
    fr->nfrag = o->fr.nfrag;
    return FS_OK;
}

void fs_dust_out_free(fs_dust_out *o)
{
    fs_frags_free(&o->fr);
    memset(o, 0, sizeof *o);
}

uint32_t fs_dust_threshold(const uint64_t *hist, size_t nhist)
{
    /* Logarithmic bins, 10 per decade, density per unit mass. */
    enum { PER_DECADE = 10, MAXB = 128 };
    double dens[MAXB] = {0}, lo[MAXB];
    int nb = 0;
    for (int b = 0; b < MAXB; b++) {
        double a = b == 0 ? 1 : lo[b - 1] * 1.2589254117941673; /* 10^(1/10) */
        lo[b] = b == 0 ? 1 : a;
    }
    for (size_t m = 1; m < nhist; m++) {
        if (!hist[m])
            continue;
        int b = 0;
        while (b + 1 < MAXB && lo[b + 1] <= (double)m)
            b++;
        dens[b] += (double)hist[m];
        nb = b + 1 > nb ? b + 1 : nb;
    }
    if (nb < 3)
        return 2;
    /* Width of a bin in integer masses. */
    for (int b = 0; b < nb; b++) {
        long first = (long)lo[b] + ((double)(long)lo[b] < lo[b] ? 1 : 0);
        long last = b + 1 < MAXB ? (long)lo[b + 1] - ((double)(long)lo[b + 1] == lo[b + 1] ? 1 : 0)
                                 : first;
        long width = last >= first ? last - first + 1 : 0;
        dens[b] = width > 0 ? dens[b] / (double)width : 0;
    }
    (void)PER_DECADE;
    /* The chunk peak: the bin that holds the most mass (largest m^2 f(m), m the
     * bin's geometric centre); the threshold: the bin of smallest f(m) between
     * the first bin and that peak (where f falls all the way to the peak, the
     * bin just below it). */
    int peak = 0;
    double best = -1;
    for (int b = 0; b < nb; b++) {
        double mc = b + 1 < MAXB ? sqrt(lo[b] * lo[b + 1]) : lo[b];
        if (dens[b] * mc * mc > best) {
            best = dens[b] * mc * mc;
            peak = b;
        }
    }
    if (peak < 2)
        return 2;
    int minb = 1;
    for (int b = 1; b < peak; b++)
        if (dens[b] > 0 && (dens[minb] == 0 || dens[b] <= dens[minb]))
            minb = b;
    uint32_t m = (uint32_t)(lo[minb] + 0.999999);
    return m < 2 ? 2 : m;
}
