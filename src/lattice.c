/* lattice.c: the lattice packing in canonical column form (internal.h):
 * allocation, building from sites, the initial packings, and the packing
 * invariants (mass, no double occupancy).
 */
#include "internal.h"
#include "fs_assert.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef FS_HAVE_OPENMP
#include <omp.h>
#endif

fs_status fs_lat_alloc(fs_lat *pk, int dim, int32_t L, uint32_t n, fs_error *e)
{
    memset(pk, 0, sizeof *pk);
    pk->dim = dim;
    pk->L = L;
    pk->ny = dim == 3 ? L : 1;
    pk->ncol = (uint32_t)L * (uint32_t)pk->ny;
    pk->n = n;
    pk->colstart = calloc((size_t)pk->ncol + 1, sizeof *pk->colstart);
    pk->z = malloc((size_t)(n ? n : 1) * sizeof *pk->z);
    if (!pk->colstart || !pk->z) {
        fs_lat_free(pk);
        return fs_fail(e, FS_ENOMEM, "out of memory for a packing of %u particles", n);
    }
    return FS_OK;
}

void fs_lat_free(fs_lat *pk)
{
    free(pk->colstart);
    free(pk->z);
    pk->colstart = NULL;
    pk->z = NULL;
}

/* Insertion sort per column: deposition leaves the heights nearly sorted
 * (fragments land on top of each other). */
void fs_lat_sort_columns(fs_lat *pk, int threads)
{
    (void)threads;
#ifdef FS_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
#endif
    for (int64_t c = 0; c < (int64_t)pk->ncol; c++) {
        int32_t *z = pk->z + pk->colstart[c];
        uint32_t m = pk->colstart[c + 1] - pk->colstart[c];
        for (uint32_t i = 1; i < m; i++) {
            int32_t v = z[i];
            uint32_t j = i;
            while (j > 0 && z[j - 1] > v) {
                z[j] = z[j - 1];
                j--;
            }
            z[j] = v;
        }
    }
}

static void from_columns_one(fs_lat *pk, const uint32_t *col, const int32_t *z)
{
    uint32_t *cs = pk->colstart;
    memset(cs, 0, ((size_t)pk->ncol + 1) * sizeof *cs);
    for (uint32_t i = 0; i < pk->n; i++)
        cs[col[i] + 1]++;
    for (uint32_t c = 0; c < pk->ncol; c++)
        cs[c + 1] += cs[c];
    /* Scatter with a moving cursor per column, then restore the offsets. */
    for (uint32_t i = 0; i < pk->n; i++)
        pk->z[cs[col[i]]++] = z[i];
    for (uint32_t c = pk->ncol; c > 0; c--)
        cs[c] = cs[c - 1];
    cs[0] = 0;
}

#ifdef FS_HAVE_OPENMP
#define LAT_SORT_THREADS 16 /* most threads of the counting sort (a histogram each) */

/* The same stable counting sort on up to T threads: thread t of the team
 * counts the columns of its own contiguous part of the deposition order, the
 * cursors of column c start, thread by thread in that order, where the ones
 * before end, and each thread scatters its part.  So every column holds its
 * heights in deposition order, as with one thread.  The parts follow the team
 * the runtime gives (it may be smaller than asked).  Returns 0 when the
 * histograms cannot be had. */
static int from_columns_threads(fs_lat *pk, const uint32_t *col, const int32_t *z, int T)
{
    const uint32_t nc = pk->ncol, n = pk->n;
    if ((size_t)nc > SIZE_MAX / sizeof(uint32_t) / (size_t)T)
        return 0;
    uint32_t *h = calloc((size_t)T * nc, sizeof *h);
    if (!h)
        return 0;
    uint32_t *cs = pk->colstart;
#pragma omp parallel num_threads(T)
    {
        const int nt = omp_get_num_threads(), t = omp_get_thread_num();
        const uint32_t i0 = (uint32_t)((uint64_t)n * (uint64_t)t / (uint64_t)nt);
        const uint32_t i1 = (uint32_t)((uint64_t)n * (uint64_t)(t + 1) / (uint64_t)nt);
        uint32_t *ht = h + (size_t)t * nc;
        for (uint32_t i = i0; i < i1; i++)
            ht[col[i]]++;
#pragma omp barrier
#pragma omp single
        {
            uint32_t run = 0;
            for (uint32_t c = 0; c < nc; c++) {
                cs[c] = run;
                for (int u = 0; u < nt; u++) {
                    uint32_t k = h[(size_t)u * nc + c];
                    h[(size_t)u * nc + c] = run;
                    run += k;
                }
            }
            cs[nc] = run;
        }
        for (uint32_t i = i0; i < i1; i++)
            pk->z[ht[col[i]]++] = z[i];
    }
    free(h);
    return 1;
}
#endif

void fs_lat_from_columns(fs_lat *pk, const uint32_t *col, const int32_t *z, int threads)
{
#ifdef FS_HAVE_OPENMP
    /* at most one histogram of ncol per ncol particles: a thin packing on a
     * wide floor sorts faster (and with less memory) on one thread */
    uint32_t fit = pk->n / pk->ncol;
    int T = threads < LAT_SORT_THREADS ? threads : LAT_SORT_THREADS;
    if ((uint32_t)T > fit)
        T = (int)fit;
    if (!(T > 1 && from_columns_threads(pk, col, z, T)))
        from_columns_one(pk, col, z);
#else
    (void)threads;
    from_columns_one(pk, col, z);
#endif
    FS_ASSERT(pk->colstart[pk->ncol] == pk->n); /* the columns hold every particle */
}

fs_status fs_lat_from_sites(fs_lat *pk, const int32_t *x, const int32_t *y, const int32_t *z,
                            fs_error *e)
{
    uint32_t *col = malloc((size_t)(pk->n ? pk->n : 1) * sizeof *col);
    if (!col)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    for (uint32_t i = 0; i < pk->n; i++) {
        int32_t yy = y ? y[i] : 0;
        if (x[i] < 0 || x[i] >= pk->L || yy < 0 || yy >= pk->ny || z[i] < 0) {
            free(col);
            return fs_fail(e, FS_EINVAL,
                           "site %u at (%d, %d, %d) is outside the cell [0,%d) x [0,%d) x "
                           "[0,inf)",
                           i + 1, x[i], yy, z[i], pk->L, pk->ny);
        }
        col[i] = (uint32_t)x[i] + (uint32_t)pk->L * (uint32_t)yy;
    }
    fs_lat_from_columns(pk, col, z, 1);
    fs_lat_sort_columns(pk, 1);
    free(col);
    return fs_lat_check_packing(pk, pk->n, e);
}

void fs_lat_dense(fs_lat *pk)
{
    /* Site i of the fill order is column i mod ncol, layer i / ncol; so column
     * c holds layers 0 .. (its count - 1). */
    uint32_t layers = pk->n / pk->ncol, rest = pk->n % pk->ncol;
    uint32_t k = 0;
    for (uint32_t c = 0; c < pk->ncol; c++) {
        pk->colstart[c] = k;
        uint32_t m = layers + (c < rest ? 1 : 0);
        for (uint32_t j = 0; j < m; j++)
            pk->z[k++] = (int32_t)j;
    }
    pk->colstart[pk->ncol] = k;
}

void fs_lat_needle(fs_lat *pk)
{
    for (uint32_t i = 0; i < pk->n; i++)
        pk->z[i] = (int32_t)i;
    pk->colstart[0] = 0;
    for (uint32_t c = 1; c <= pk->ncol; c++)
        pk->colstart[c] = pk->n;
}

fs_status fs_lat_check_packing(const fs_lat *pk, uint32_t n_expected, fs_error *e)
{
    if (pk->colstart[0] != 0 || pk->colstart[pk->ncol] != n_expected || pk->n != n_expected)
        return fs_fail(e, FS_ECHECK, "mass not conserved: %u particles, expected %u",
                       pk->colstart[pk->ncol], n_expected);
    for (uint32_t c = 0; c < pk->ncol; c++) {
        uint32_t a = pk->colstart[c], b = pk->colstart[c + 1];
        if (b < a)
            return fs_fail(e, FS_ECHECK, "corrupt column offsets at column %u", c);
        for (uint32_t i = a; i < b; i++) {
            int32_t x = (int32_t)(c % (uint32_t)pk->L), y = (int32_t)(c / (uint32_t)pk->L);
            if (pk->z[i] < 0)
                return fs_fail(e, FS_ECHECK, "site (%d, %d, %d) is below the ground", x, y,
                               pk->z[i]);
            if (i > a && pk->z[i] <= pk->z[i - 1])
                return fs_fail(e, FS_ECHECK, "double occupancy of site (%d, %d, %d)", x, y,
                               pk->z[i]);
        }
    }
    return FS_OK;
}
