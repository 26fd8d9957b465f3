/* test_fragment.c: the fragmentation engine against hand-made packings with
 * known fragments, and against a brute-force reference on random packings
 * (knife boundaries, shifted knives with periodic wrap, 2D and 3D, threads),
 * and the bond count against the reference count. */
#include "testutil.h"
#include "internal.h"

static fs_lat make(int dim, int32_t L, uint32_t n, const int32_t *x, const int32_t *y,
                   const int32_t *z)
{
    fs_lat pk;
    fs_error e;
    assert_int_equal(fs_lat_alloc(&pk, dim, L, n, &e), FS_OK);
    assert_int_equal(fs_lat_from_sites(&pk, x, y, z, &e), FS_OK);
    return pk;
}

/* Fragment masses, sorted. */
static uint32_t *masses(const fs_frags *fr)
{
    uint32_t *m = malloc((fr->nfrag + 1) * sizeof *m);
    for (uint32_t f = 0; f < fr->nfrag; f++)
        m[f] = fr->start[f + 1] - fr->start[f];
    for (uint32_t i = 1; i < fr->nfrag; i++)
        for (uint32_t j = i; j > 0 && m[j - 1] > m[j]; j--) {
            uint32_t t = m[j];
            m[j] = m[j - 1];
            m[j - 1] = t;
        }
    return m;
}

static void line_cut_by_knife(void **st)
{
    (void)st;
    /* 8 sites along x at y = z = 0, L = 8, ell = 4: knives at x = 0 and 4. */
    int32_t x[8], y[8] = {0}, z[8] = {0};
    for (int i = 0; i < 8; i++)
        x[i] = i;
    fs_lat pk = make(3, 8, 8, x, y, z);
    fs_frags fr = {0};
    fs_error e;
    int32_t shift0[3] = {0, 0, 0};
    assert_int_equal(fs_lat_fragment(&pk, 4, shift0, 1, &fr, NULL, &e), FS_OK);
    assert_int_equal(fr.nfrag, 2);
    assert_int_equal(fr.start[1], 4);
    assert_int_equal(fr.start[2], 8);
    /* Members are box-local: x in 0..3 in each fragment. */
    for (uint32_t q = 0; q < 8; q++)
        assert_true((fr.member[q] & FS_PACK_MASK) < 4);
    /* Knives shifted by 2: boxes [2,6) and [6,10) = {6,7,0,1}: the second
     * fragment wraps around the periodic boundary and stays whole. */
    int32_t shift2[3] = {2, 0, 0};
    assert_int_equal(fs_lat_fragment(&pk, 4, shift2, 1, &fr, NULL, &e), FS_OK);
    assert_int_equal(fr.nfrag, 2);
    assert_int_equal(fr.start[1], 4);
    /* A shift by a whole period is no shift. */
    int32_t shift4[3] = {4, 0, 0};
    assert_int_equal(fs_lat_fragment(&pk, 4, shift4, 1, &fr, NULL, &e), FS_OK);
    assert_int_equal(fr.nfrag, 2);
    /* ell = L: one box per layer, but the bond across x = 0 is still cut. */
    assert_int_equal(fs_lat_fragment(&pk, 8, shift0, 1, &fr, NULL, &e), FS_OK);
    assert_int_equal(fr.nfrag, 1);
    assert_int_equal(fr.start[1], 8);
    fs_frags_free(&fr);
    fs_lat_free(&pk);
}

static void column_cut_in_height(void **st)
{
    (void)st;
    /* A column of 10 at (1,2): ell = 4 cuts it into 4 + 4 + 2; knives shifted
     * by 1 in z give 1 + 4 + 4 + 1. */
    int32_t x[10], y[10], z[10];
    for (int i = 0; i < 10; i++) {
        x[i] = 1;
        y[i] = 2;
        z[i] = i;
    }
    fs_lat pk = make(3, 4, 10, x, y, z);
    fs_frags fr = {0};
    fs_error e;
    int32_t s0[3] = {0, 0, 0}, s1[3] = {0, 0, 1};
    assert_int_equal(fs_lat_fragment(&pk, 4, s0, 1, &fr, NULL, &e), FS_OK);
    assert_int_equal(fr.nfrag, 3);
    uint32_t *m = masses(&fr);
    assert_int_equal(m[0], 2);
    assert_int_equal(m[1], 4);
    assert_int_equal(m[2], 4);
    free(m);
    assert_int_equal(fs_lat_fragment(&pk, 4, s1, 1, &fr, NULL, &e), FS_OK);
    assert_int_equal(fr.nfrag, 4);
    m = masses(&fr);
    assert_int_equal(m[0], 1);
    assert_int_equal(m[1], 1);
    assert_int_equal(m[2], 4);
    assert_int_equal(m[3], 4);
    free(m);
    fs_frags_free(&fr);
    fs_lat_free(&pk);
}

static void two_clusters_in_one_box(void **st)
{
    (void)st;
    /* In one 4^3 box: an L-shape (0,0,0)-(1,0,0)-(1,1,0)-(1,1,1) and a pair
     * (3,3,3)-(3,3,2), and a diagonal neighbour (2,2,0) of the L that is not
     * bonded to it (diagonals are not contacts): fragments 4, 2 and 1. */
    int32_t x[] = {0, 1, 1, 1, 3, 3, 2}, y[] = {0, 0, 1, 1, 3, 3, 2}, z[] = {0, 0, 0, 1, 3, 2, 0};
    fs_lat pk = make(3, 4, 7, x, y, z);
    fs_frags fr = {0};
    fs_error e;
    int32_t s0[3] = {0, 0, 0};
    int64_t side;
    assert_int_equal(fs_lat_fragment(&pk, 4, s0, 1, &fr, &side, &e), FS_OK);
    assert_int_equal(fr.nfrag, 3);
    uint32_t *m = masses(&fr);
    assert_int_equal(m[0], 1);
    assert_int_equal(m[1], 2);
    assert_int_equal(m[2], 4);
    free(m);
    /* Bonds: (0,0,0)-(1,0,0), (1,0,0)-(1,1,0), (1,1,0)-(1,1,1), (3,3,2)-(3,3,3). */
    assert_int_equal(side, 4);
    fs_frags_free(&fr);
    fs_lat_free(&pk);
}

static void two_dimensions(void **st)
{
    (void)st;
    /* 2D, L = 8, ell = 4: a row of 8 at z = 0 and a column of 5 at x = 5
     * standing on it.  Boxes: x in [0,4) and [4,8), z in [0,4) and [4,8). */
    int32_t x[13], z[13];
    for (int i = 0; i < 8; i++) {
        x[i] = i;
        z[i] = 0;
    }
    for (int i = 0; i < 5; i++) {
        x[8 + i] = 5;
        z[8 + i] = 1 + i;
    }
    fs_lat pk = make(2, 8, 13, x, NULL, z);
    fs_frags fr = {0};
    fs_error e;
    int32_t s0[3] = {0, 0, 0};
    assert_int_equal(fs_lat_fragment(&pk, 4, s0, 1, &fr, NULL, &e), FS_OK);
    /* [0,4)x[0,4): 4 in a row; [4,8)x[0,4): row of 4 plus column z=1..3 -> 7;
     * [4,8)x[4,8): column z = 4, 5 -> 2. */
    assert_int_equal(fr.nfrag, 3);
    uint32_t *m = masses(&fr);
    assert_int_equal(m[0], 2);
    assert_int_equal(m[1], 4);
    assert_int_equal(m[2], 7);
    free(m);
    fs_frags_free(&fr);
    fs_lat_free(&pk);
}

/* ---- brute force reference on random packings ---- */

struct ref {
    int32_t L, ny, H;
    int8_t *occ; /* L x ny x H */
};

static int ref_find(int *parent, int a)
{
    while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
    return a;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

/* Canonical text of a fragment list: each fragment as its sorted local
 * sites, fragments sorted. */
static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static char **canon(uint32_t nfrag, const uint32_t *start, const uint32_t *member)
{
    char **out = malloc(nfrag * sizeof *out);
    for (uint32_t f = 0; f < nfrag; f++) {
        uint32_t m = start[f + 1] - start[f];
        uint32_t *v = malloc(m * sizeof *v);
        memcpy(v, member + start[f], m * sizeof *v);
        qsort(v, m, sizeof *v, cmp_u32);
        out[f] = malloc(12 * m + 1);
        char *p = out[f];
        for (uint32_t q = 0; q < m; q++)
            p += sprintf(p, "%u,", v[q]);
        free(v);
    }
    qsort(out, nfrag, sizeof *out, cmp_str);
    return out;
}

/* fs_lat_fragment_ids on the sorted packing pk: particles share an id exactly
 * when they share a reference fragment (site index id[], union-find parent[],
 * root numbers rootidx[]), nf ids in all, numbered by first appearance. */
static void ids_against_reference(const fs_lat *pk, int32_t ell, const int32_t shift[3],
                                  const int *site, int *parent, const int *rootidx, uint32_t nf)
{
    int32_t *ids = malloc((pk->n + 1) * sizeof *ids);
    int32_t *of_ref = malloc((nf + 1) * sizeof *of_ref);
    fs_lat_fragment_ids(pk, ell, shift, ids);
    for (uint32_t f = 0; f < nf; f++)
        of_ref[f] = -1;
    int32_t next = 0;
    for (uint32_t c = 0; c < pk->ncol; c++)
        for (uint32_t q = pk->colstart[c]; q < pk->colstart[c + 1]; q++) {
            int32_t i = (int32_t)(c % (uint32_t)pk->L), j = (int32_t)(c / (uint32_t)pk->L);
            int a = site[i + pk->L * (j + pk->ny * pk->z[q])];
            int f = rootidx[ref_find(parent, a)];
            if (of_ref[f] < 0) {
                assert_int_equal(ids[q], next); /* a new fragment takes the next id */
                of_ref[f] = next++;
            }
            assert_int_equal(ids[q], of_ref[f]);
        }
    assert_int_equal(next, (int32_t)nf);
    free(ids);
    free(of_ref);
}

static void random_against_reference(int dim, int32_t L, int32_t ell, int32_t H, double p,
                                     uint64_t seed, int shifted)
{
    const int32_t ny = dim == 3 ? L : 1;
    fs_rng r = fs_rng_key(seed, 0, FS_RNG_TEST, 0);
    int32_t *x = malloc((size_t)L * ny * H * sizeof *x), *y = malloc((size_t)L * ny * H * 4),
            *z = malloc((size_t)L * ny * H * 4);
    int *id = malloc((size_t)L * ny * H * sizeof *id);
    uint32_t n = 0;
    for (int32_t k = 0; k < H; k++)
        for (int32_t j = 0; j < ny; j++)
            for (int32_t i = 0; i < L; i++) {
                int idx = i + L * (j + ny * k);
                id[idx] = -1;
                if (fs_rng_uniform(&r) < p) {
                    x[n] = i;
                    y[n] = j;
                    z[n] = k;
                    id[idx] = (int)n++;
                }
            }
    int32_t shift[3] = {0, 0, 0};
    if (shifted) {
        shift[0] = (int32_t)fs_rng_below(&r, (uint64_t)ell);
        shift[1] = dim == 3 ? (int32_t)fs_rng_below(&r, (uint64_t)ell) : 0;
        shift[2] = (int32_t)fs_rng_below(&r, (uint64_t)ell);
    }
    /* Reference: union every bonded pair (periodic neighbours) in the same box. */
    int *parent = malloc(n * sizeof *parent);
    for (uint32_t a = 0; a < n; a++)
        parent[a] = (int)a;
    int64_t bonds = 0;
#define BOX(c, s) (((c) - (s) + 1000 * ell) / ell)
    for (uint32_t a = 0; a < n; a++) {
        const int32_t d[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (int t = 0; t < 3; t++) {
            if (dim == 2 && t == 1)
                continue;
            int32_t i = x[a] + d[t][0], j = y[a] + d[t][1], k = z[a] + d[t][2];
            if (k >= H)
                continue;
            int32_t iw = (i + L) % L, jw = (j + ny) % ny;
            if ((t == 0 && L < 2) || (t == 1 && ny < 2))
                continue;
            int b = id[iw + L * (jw + ny * k)];
            if (b < 0)
                continue;
            bonds++;
            /* The bond is inside a box unless it crosses a knife plane; use the
             * unwrapped neighbour coordinate (the planes are periodic, since
             * ell divides L, and they cut even when L = ell). */
            int same = BOX(x[a], shift[0]) == BOX(i, shift[0]) &&
                       (dim == 2 || BOX(y[a], shift[1]) == BOX(j, shift[1])) &&
                       BOX(z[a], shift[2]) == BOX(k, shift[2]);
            if (same)
                parent[ref_find(parent, (int)a)] = ref_find(parent, b);
        }
    }
    /* Group by root into the reference fragment list (local coordinates). */
    uint32_t *rstart = calloc(n + 1, sizeof *rstart), *rmember = malloc(n * sizeof *rmember);
    int *rootidx = malloc(n * sizeof *rootidx);
    uint32_t nf = 0;
    for (uint32_t a = 0; a < n; a++)
        rootidx[a] = -1;
    for (uint32_t a = 0; a < n; a++) {
        int rt = ref_find(parent, (int)a);
        if (rootidx[rt] < 0)
            rootidx[rt] = (int)nf++;
    }
    uint32_t *cnt = calloc(nf + 1, sizeof *cnt);
    for (uint32_t a = 0; a < n; a++)
        cnt[rootidx[ref_find(parent, (int)a)] + 1]++;
    for (uint32_t f = 0; f < nf; f++)
        cnt[f + 1] += cnt[f];
    memcpy(rstart, cnt, (nf + 1) * sizeof *rstart);
    for (uint32_t a = 0; a < n; a++) {
        uint32_t f = (uint32_t)rootidx[ref_find(parent, (int)a)];
        uint32_t li = (uint32_t)(((x[a] - shift[0]) % ell + ell) % ell);
        uint32_t lj = dim == 3 ? (uint32_t)(((y[a] - shift[1]) % ell + ell) % ell) : 0;
        uint32_t lk = (uint32_t)(((z[a] - shift[2]) % ell + ell) % ell);
        rmember[cnt[f]++] = fs_lat_pack(li, lj, lk);
    }
    fs_lat pk = make(dim, L, n, x, y, z);
    fs_frags fr1 = {0}, fr2 = {0};
    fs_error e;
    int64_t side1, side2, refsum, refbonds;
    fs_lat_observe(&pk, 1, &refsum, &refbonds); /* needs sorted columns */
    ids_against_reference(&pk, ell, shift, id, parent, rootidx, nf);
    /* During a run the heights of a column are in deposition order, not
     * sorted: shuffle them before cutting. */
    for (uint32_t c = 0; c < pk.ncol; c++)
        for (uint32_t i = pk.colstart[c + 1]; i > pk.colstart[c] + 1; i--) {
            uint32_t j = pk.colstart[c] + (uint32_t)fs_rng_below(&r, i - pk.colstart[c]);
            int32_t tz = pk.z[i - 1];
            pk.z[i - 1] = pk.z[j];
            pk.z[j] = tz;
        }
    assert_int_equal(fs_lat_fragment(&pk, ell, shift, 1, &fr1, &side1, &e), FS_OK);
    assert_int_equal(fs_lat_fragment(&pk, ell, shift, 2, &fr2, &side2, &e), FS_OK);
    /* 1 and 2 threads: identical arrays, not just equivalent fragments. */
    assert_int_equal(fr1.nfrag, fr2.nfrag);
    assert_memory_equal(fr1.start, fr2.start, (fr1.nfrag + 1) * sizeof *fr1.start);
    assert_memory_equal(fr1.member, fr2.member, n * sizeof *fr1.member);
    assert_true(side1 == side2);
    /* Against the reference. */
    assert_int_equal(fr1.nfrag, nf);
    char **a = canon(fr1.nfrag, fr1.start, fr1.member), **b = canon(nf, rstart, rmember);
    for (uint32_t f = 0; f < nf; f++) {
        assert_string_equal(a[f], b[f]);
        free(a[f]);
        free(b[f]);
    }
    free(a);
    free(b);
    /* Bonds: the fragmentation's count = the column-merge reference = brute force. */
    assert_true(fs_lat_sum_heights(&pk) == refsum);
    assert_true(side1 == refbonds);
    assert_true(refbonds == bonds);
    fs_frags_free(&fr1);
    fs_frags_free(&fr2);
    fs_lat_free(&pk);
    free(x);
    free(y);
    free(z);
    free(id);
    free(parent);
    free(rstart);
    free(rmember);
    free(rootidx);
    free(cnt);
}

static void random_3d(void **st)
{
    (void)st;
    for (uint64_t seed = 1; seed <= 4; seed++) {
        random_against_reference(3, 12, 4, 14, 0.45, seed, 0);
        random_against_reference(3, 12, 4, 14, 0.45, seed, 1);
        random_against_reference(3, 8, 8, 20, 0.35, seed, 1);
        random_against_reference(3, 6, 2, 9, 0.6, seed, 1);
    }
}

static void random_2d(void **st)
{
    (void)st;
    for (uint64_t seed = 1; seed <= 4; seed++) {
        random_against_reference(2, 48, 8, 40, 0.5, seed, 0);
        random_against_reference(2, 48, 8, 40, 0.5, seed, 1);
        random_against_reference(2, 16, 16, 50, 0.6, seed, 1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(line_cut_by_knife),
        cmocka_unit_test(column_cut_in_height),
        cmocka_unit_test(two_clusters_in_one_box),
        cmocka_unit_test(two_dimensions),
        cmocka_unit_test(random_3d),
        cmocka_unit_test(random_2d),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
