/* observe.c: observables of a lattice packing (docs/model.md §10): the sum of the
 * heights (for h), and the reference count of bonds (for the coordination):
 * column by column, vertical neighbours inside a column, and side neighbours
 * by a merge of the sorted heights of the column and its +x (and, in 3D, +y)
 * neighbour column, periodic.  O(N), no grid.  The cycle itself takes the
 * bond count from the fragmentation; tests compare the two.
 */
#include "internal.h"

static int64_t merge_count(const int32_t *a, uint32_t na, const int32_t *b, uint32_t nb)
{
    int64_t n = 0;
    uint32_t i = 0, j = 0;
    /* Branch-free merge: the comparisons are unpredictable. */
    while (i < na && j < nb) {
        int32_t x = a[i], y = b[j];
        n += x == y;
        i += x <= y;
        j += y <= x;
    }
    return n;
}

void fs_lat_observe(const fs_lat *pk, int threads, int64_t *sumz, int64_t *bonds)
{
    int64_t sz = 0, nb = 0;
    const uint32_t L = (uint32_t)pk->L, ny = (uint32_t)pk->ny;
    (void)threads;
#ifdef FS_HAVE_OPENMP
#pragma omp parallel for schedule(static) reduction(+ : sz, nb) num_threads(threads) \
    if (threads > 1)
#endif
    for (int64_t cc = 0; cc < (int64_t)pk->ncol; cc++) {
        const uint32_t c = (uint32_t)cc;
        const uint32_t a = pk->colstart[c], na = pk->colstart[c + 1] - a;
        const int32_t *z = pk->z + a;
        for (uint32_t i = 0; i < na; i++) {
            sz += z[i];
            if (i + 1 < na && z[i + 1] == z[i] + 1)
                nb++;
        }
        if (!na)
            continue;
        uint32_t x = c % L, y = c / L;
        if (L > 1) {
            uint32_t cx = (x + 1 == L ? 0 : x + 1) + L * y;
            nb += merge_count(z, na, pk->z + pk->colstart[cx],
                              pk->colstart[cx + 1] - pk->colstart[cx]);
        }
        if (ny > 1) {
            uint32_t cy = x + L * (y + 1 == ny ? 0 : y + 1);
            nb += merge_count(z, na, pk->z + pk->colstart[cy],
                              pk->colstart[cy + 1] - pk->colstart[cy]);
        }
    }
    *sumz = sz;
    *bonds = nb;
}

int64_t fs_lat_sum_heights(const fs_lat *pk)
{
    int64_t sz = 0;
    for (uint32_t i = 0; i < pk->n; i++)
        sz += pk->z[i];
    return sz;
}
