/* settle_lattice.c: sedimentation of lattice fragments (docs/model.md §5, §6)
 * and the independent check that every fragment rests on a vertical support.
 *
 * Landing needs only the top of every column: a fragment site at relative
 * height z_k in column c_k lands at offset max_k (top(c_k) - z_k), which is
 * also >= -min z_k, the ground.
 */
#include "internal.h"
#include "fs_assert.h"

#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

int32_t fs_lat_land(const uint32_t *restrict member, uint32_t m, const int *R, int32_t tx,
                    int32_t ty, int32_t L, int32_t ny, int32_t *restrict top,
                    uint32_t *restrict col, int32_t *restrict z)
{
    /* The matrix in registers: the stores below may not alias it. */
    const int r0 = R[0], r1 = R[1], r2 = R[2], r3 = R[3], r4 = R[4], r5 = R[5], r6 = R[6],
              r7 = R[7], r8 = R[8];
    int32_t off = INT32_MIN;
    /* Pass 1: rotate, translate, and find the landing offset. */
    for (uint32_t q = 0; q < m; q++) {
        uint32_t pv = member[q];
        int32_t i = (int32_t)(pv & FS_PACK_MASK);
        int32_t j = (int32_t)((pv >> FS_PACK_BITS) & FS_PACK_MASK);
        int32_t l = (int32_t)(pv >> (2 * FS_PACK_BITS));
        int32_t x = r0 * i + r1 * j + r2 * l + tx;
        int32_t y = r3 * i + r4 * j + r5 * l + ty;
        int32_t h = r6 * i + r7 * j + r8 * l;
        x = x < 0 ? x + L : (x >= L ? x - L : x);
        y = y < 0 ? y + ny : (y >= ny ? y - ny : y);
        uint32_t c = (uint32_t)x + (uint32_t)L * (uint32_t)y;
        col[q] = c;
        z[q] = h;
        int32_t need = top[c] - h;
        if (need > off)
            off = need;
    }
    /* Pass 2: place it and raise the column tops. */
    for (uint32_t q = 0; q < m; q++) {
        int32_t h = z[q] + off;
        z[q] = h;
        if (h + 1 > top[col[q]])
            top[col[q]] = h + 1;
    }
    return off;
}

void fs_lat_sediment(const fs_frags *fr, int dim, int32_t L, uint64_t seed, int64_t cycle,
                     int32_t *top, uint32_t *order, uint32_t *dep_col, int32_t *dep_z)
{
    const uint32_t nf = fr->nfrag;
    const int32_t ny = dim == 3 ? L : 1;
    const int nrot = fs_rot_lattice_count(dim);
    memset(top, 0, (size_t)L * (size_t)ny * sizeof *top);

    fs_frag_drop_order(seed, cycle, nf, order);

    uint32_t w = 0;
    for (uint32_t r = 0; r < nf; r++) {
        const uint32_t f = order[r];
        /* The fragments are visited in random order: fetch ahead. */
        if (r + 16 < nf)
            __builtin_prefetch(&fr->start[order[r + 16]]);
        if (r + 4 < nf) {
            const uint32_t *mp = fr->member + fr->start[order[r + 4]];
            __builtin_prefetch(mp);
            __builtin_prefetch(mp + 16);
        }
        /* The placement of fragment f depends only on (seed, cycle, f). */
        fs_rng rp = fs_rng_key(seed, (uint64_t)cycle, FS_RNG_PLACE, f);
        const int *R = fs_rot_lattice(dim, (int)fs_rng_below(&rp, (uint64_t)nrot));
        const int32_t tx = (int32_t)fs_rng_below(&rp, (uint64_t)L);
        const int32_t ty = dim == 3 ? (int32_t)fs_rng_below(&rp, (uint64_t)L) : 0;
        const uint32_t a = fr->start[f], b = fr->start[f + 1];
        FS_ASSERT(b > a && b <= fr->start[nf]); /* fragments are non-empty ranges */
        fs_lat_land(fr->member + a, b - a, R, tx, ty, L, ny, top, dep_col + w, dep_z + w);
        w += b - a;
    }
    FS_ASSERT(w == fr->start[nf]); /* every particle landed exactly once */
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

fs_status fs_lat_check_support(int dim, int32_t L, uint32_t n, const uint32_t *dep_col,
                               const int32_t *dep_z, const uint32_t *dep_size, uint32_t nfrag,
                               fs_error *e)
{
    (void)dim;
    (void)L;
    /* Sites as (column, height) keys with the fragment's drop rank attached. */
    typedef struct {
        uint64_t site;
        uint32_t rank;
    } entry;
    entry *s = malloc((size_t)(n ? n : 1) * sizeof *s);
    if (!s)
        return fs_fail(e, FS_ENOMEM, "out of memory for the support check");
    uint64_t total = 0;
    for (uint32_t r = 0; r < nfrag; r++)
        total += dep_size[r];
    if (total != n) {
        free(s);
        return fs_fail(e, FS_ECHECK,
                       "mass not conserved: %" PRIu64 " particles deposited, expected %u", total,
                       n);
    }
    uint32_t w = 0;
    for (uint32_t r = 0; r < nfrag; r++)
        for (uint32_t q = 0; q < dep_size[r]; q++, w++) {
            if (dep_z[w] < 0) {
                free(s);
                return fs_fail(e, FS_ECHECK, "fragment %u (dropped %u-th) went below the ground", r,
                               r + 1);
            }
            s[w].site = (uint64_t)dep_col[w] << 32 | (uint32_t)dep_z[w];
            s[w].rank = r;
        }
    qsort(s, n, sizeof *s, cmp_u64);
    for (uint32_t i = 1; i < n; i++)
        if (s[i].site == s[i - 1].site) {
            uint64_t site = s[i].site;
            free(s);
            return fs_fail(e, FS_ECHECK, "double occupancy of column %u, height %u",
                           (uint32_t)(site >> 32), (uint32_t)site);
        }
    /* Falling from above, a fragment cannot pass another: in every column the
     * drop rank never decreases with height. */
    for (uint32_t i = 1; i < n; i++)
        if (s[i].site >> 32 == s[i - 1].site >> 32 && s[i].rank < s[i - 1].rank) {
            uint32_t upper = s[i].rank, lower = s[i - 1].rank;
            uint32_t col = (uint32_t)(s[i].site >> 32);
            free(s);
            return fs_fail(e, FS_ECHECK,
                           "fragment dropped %u-th lies below fragment dropped %u-th in column "
                           "%u: it passed through it",
                           lower + 1, upper + 1, col);
        }
    /* Each fragment needs one member on the ground or directly above a site of
     * an earlier fragment.  Walk the deposition order again. */
    w = 0;
    for (uint32_t r = 0; r < nfrag; r++) {
        int supported = 0;
        for (uint32_t q = 0; q < dep_size[r] && !supported; q++) {
            uint32_t k = w + q;
            if (dep_z[k] == 0) {
                supported = 1;
                break;
            }
            uint64_t below = (uint64_t)dep_col[k] << 32 | (uint32_t)(dep_z[k] - 1);
            uint32_t lo = 0, hi = n;
            while (lo < hi) {
                uint32_t mid = lo + (hi - lo) / 2;
                if (s[mid].site < below)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            if (lo < n && s[lo].site == below && s[lo].rank < r)
                supported = 1;
        }
        if (!supported) {
            free(s);
            return fs_fail(e, FS_ECHECK,
                           "fragment dropped %u-th (mass %u) does not rest on a vertical "
                           "support (no member on the ground or above an earlier fragment)",
                           r + 1, dep_size[r]);
        }
        w += dep_size[r];
    }
    free(s);
    return FS_OK;
}
