/* test_settle.c: landing of lattice fragments on hand-made sediments
 * (docs/model.md §6) and the support check, which must catch every violation. */
#include "testutil.h"
#include "internal.h"
#ifdef FS_HAVE_OPENMP
#include <omp.h>
#endif

static const int identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

static void lands_on_ground(void **st)
{
    (void)st;
    /* A 2x1x3 block on an empty floor: its lowest layer at z = 0. */
    uint32_t mem[6];
    int n = 0;
    for (uint32_t l = 0; l < 3; l++)
        for (uint32_t i = 0; i < 2; i++)
            mem[n++] = fs_lat_pack(i, 0, l + 2); /* box-local heights 2..4 */
    int32_t top[16] = {0};
    uint32_t col[6];
    int32_t z[6];
    int32_t off = fs_lat_land(mem, 6, identity, 1, 2, 4, 4, top, col, z);
    assert_int_equal(off, -2);
    for (int q = 0; q < 6; q++) {
        assert_int_equal(z[q], (int32_t)(mem[q] >> 20) - 2);
        assert_int_equal(col[q], (uint32_t)(1 + (mem[q] & FS_PACK_MASK)) + 4 * 2);
    }
    assert_int_equal(top[1 + 4 * 2], 3);
    assert_int_equal(top[2 + 4 * 2], 3);
    assert_int_equal(top[0], 0);
}

static void first_vertical_contact(void **st)
{
    (void)st;
    /* Sediment (2D, L = 8): column tops 0 3 1 7 0 0 0 0.  A horizontal bar of
     * 3 at x = 0..2 lands on the highest support under it: x = 1 (top 3), so
     * it sits at z = 3, overhanging x = 0 and x = 2. */
    int32_t top[8] = {0, 3, 1, 7, 0, 0, 0, 0};
    uint32_t bar[3] = {fs_lat_pack(0, 0, 0), fs_lat_pack(1, 0, 0), fs_lat_pack(2, 0, 0)};
    uint32_t col[3];
    int32_t z[3];
    fs_lat_land(bar, 3, identity, 0, 0, 8, 1, top, col, z);
    for (int q = 0; q < 3; q++)
        assert_int_equal(z[q], 3);
    assert_int_equal(top[0], 4);
    assert_int_equal(top[1], 4);
    assert_int_equal(top[2], 4);
    /* An L-shape: foot (0,0) and (1,0), post (1,1), (1,2).  Placed at x = 2:
     * foot over x = 2 (top 4) and 3 (top 7): the foot at x = 3 touches first,
     * at z = 7; it does not stick to the side of column 3 on the way down. */
    uint32_t ell[4] = {fs_lat_pack(0, 0, 0), fs_lat_pack(1, 0, 0), fs_lat_pack(1, 0, 1),
                       fs_lat_pack(1, 0, 2)};
    uint32_t c4[4];
    int32_t z4[4];
    fs_lat_land(ell, 4, identity, 2, 0, 8, 1, top, c4, z4);
    assert_int_equal(z4[0], 7);
    assert_int_equal(z4[1], 7);
    assert_int_equal(z4[3], 9);
    assert_int_equal(top[2], 8);
    assert_int_equal(top[3], 10);
    /* A bar falling past a tall column beside it: columns 5..7 empty, column
     * 4 empty too, column 3 now 10 high; a bar at x = 4..6 reaches the
     * ground, side contact with column 3 notwithstanding. */
    fs_lat_land(bar, 3, identity, 4, 0, 8, 1, top, col, z);
    for (int q = 0; q < 3; q++)
        assert_int_equal(z[q], 0);
}

static void periodic_translation(void **st)
{
    (void)st;
    /* A bar of 3 translated to x = 7 with L = 8 wraps to columns 7, 0, 1. */
    int32_t top[8] = {0, 5, 0, 0, 0, 0, 0, 0};
    uint32_t bar[3] = {fs_lat_pack(0, 0, 0), fs_lat_pack(1, 0, 0), fs_lat_pack(2, 0, 0)};
    uint32_t col[3];
    int32_t z[3];
    fs_lat_land(bar, 3, identity, 7, 0, 8, 1, top, col, z);
    assert_int_equal(col[0], 7);
    assert_int_equal(col[1], 0);
    assert_int_equal(col[2], 1);
    for (int q = 0; q < 3; q++)
        assert_int_equal(z[q], 5);
}

static void rotated_landing(void **st)
{
    (void)st;
    /* 3D: a bar along x rotated to stand along z (the rotation taking x to z):
     * lands as a column of 3 on the ground. */
    int k = -1;
    for (int r = 0; r < 24 && k < 0; r++) {
        const int *R = fs_rot_lattice(3, r);
        if (R[6] == 1) /* z' = x */
            k = r;
    }
    assert_true(k >= 0);
    int32_t top[16] = {0};
    uint32_t bar[3] = {fs_lat_pack(0, 0, 0), fs_lat_pack(1, 0, 0), fs_lat_pack(2, 0, 0)};
    uint32_t col[3];
    int32_t z[3];
    fs_lat_land(bar, 3, fs_rot_lattice(3, k), 1, 1, 4, 4, top, col, z);
    assert_int_equal(col[0], col[1]);
    assert_int_equal(col[1], col[2]);
    assert_int_equal(z[0] + z[1] + z[2], 0 + 1 + 2);
    assert_int_equal(top[col[0]], 3);
}

/* The support check must reject each kind of violation. */
static void support_check_catches_violations(void **st)
{
    (void)st;
    fs_error e;
    /* Two fragments, 2D, L = 4: A = {(0,0),(1,0)} on the ground, B = {(1,1)} on A. */
    uint32_t col[3] = {0, 1, 1};
    int32_t z[3] = {0, 0, 1};
    uint32_t size[2] = {2, 1};
    assert_int_equal(fs_lat_check_support(2, 4, 3, col, z, size, 2, &e), FS_OK);
    /* B floating one step above A. */
    int32_t zf[3] = {0, 0, 2};
    assert_int_equal(fs_lat_check_support(2, 4, 3, col, zf, size, 2, &e), FS_ECHECK);
    assert_non_null(strstr(e.msg, "support"));
    /* B in A's site. */
    int32_t zd[3] = {0, 0, 0};
    assert_int_equal(fs_lat_check_support(2, 4, 3, col, zd, size, 2, &e), FS_ECHECK);
    assert_non_null(strstr(e.msg, "double occupancy"));
    /* B below A (dropped later, but passed through it): A at height 5..., B at 0. */
    int32_t zb[3] = {5, 5, 0};
    uint32_t cb[3] = {0, 1, 1};
    assert_int_equal(fs_lat_check_support(2, 4, 3, cb, zb, size, 2, &e), FS_ECHECK);
    /* A member below the ground. */
    int32_t zg[3] = {-1, 0, 1};
    assert_int_equal(fs_lat_check_support(2, 4, 3, col, zg, size, 2, &e), FS_ECHECK);
    /* Supported only by a fragment dropped after it: B first (floating), then A. */
    uint32_t cs[3] = {1, 0, 1};
    int32_t zs[3] = {1, 0, 0};
    uint32_t ss[2] = {1, 2};
    assert_int_equal(fs_lat_check_support(2, 4, 3, cs, zs, ss, 2, &e), FS_ECHECK);
    /* Mass: sizes that do not add up to n. */
    uint32_t sm[2] = {2, 2};
    assert_int_equal(fs_lat_check_support(2, 4, 3, col, z, sm, 2, &e), FS_ECHECK);
}

static void packing_check_catches_violations(void **st)
{
    (void)st;
    fs_lat pk;
    fs_error e;
    int32_t x[3] = {0, 0, 1}, y[3] = {0, 0, 0}, z[3] = {0, 1, 0};
    assert_int_equal(fs_lat_alloc(&pk, 3, 2, 3, &e), FS_OK);
    assert_int_equal(fs_lat_from_sites(&pk, x, y, z, &e), FS_OK);
    assert_int_equal(fs_lat_check_packing(&pk, 3, &e), FS_OK);
    assert_int_equal(fs_lat_check_packing(&pk, 4, &e), FS_ECHECK); /* mass */
    pk.z[1] = 0;                                                   /* double occupancy */
    assert_int_equal(fs_lat_check_packing(&pk, 3, &e), FS_ECHECK);
    assert_non_null(strstr(e.msg, "double occupancy"));
    fs_lat_free(&pk);
    /* from_sites refuses a doubly occupied site and one outside the cell. */
    int32_t zz[3] = {0, 0, 0};
    assert_int_equal(fs_lat_alloc(&pk, 3, 2, 3, &e), FS_OK);
    assert_int_not_equal(fs_lat_from_sites(&pk, x, y, zz, &e), FS_OK);
    int32_t xo[3] = {0, 0, 2};
    assert_int_equal(fs_lat_from_sites(&pk, xo, y, z, &e), FS_EINVAL);
    fs_lat_free(&pk);
}

/* Rebuilding the columns on several threads (a histogram per thread over its
 * part of the deposition order) gives the packing of one thread, in both
 * dimensions, over cycles of a real fragmentation and landing (many
 * fragments, from single sites to whole boxes), and every landing is a valid
 * sediment. */
static void columns_threads_identical(void **st)
{
    (void)st;
    for (int dim = 2; dim <= 3; dim++) {
        const int32_t L = dim == 3 ? 24 : 256, ell = dim == 3 ? 4 : 8;
        const uint32_t n = dim == 3 ? 6001 : 9001; /* odd: parts of unequal size */
        fs_lat pk, p1;
        fs_frags fr = {0};
        fs_error e;
        assert_int_equal(fs_lat_alloc(&pk, dim, L, n, &e), FS_OK);
        assert_int_equal(fs_lat_alloc(&p1, dim, L, n, &e), FS_OK);
        fs_lat_dense(&pk);
        size_t ncol = (size_t)pk.ncol;
        int32_t *top = malloc(ncol * sizeof *top), *z = malloc(n * sizeof *z);
        uint32_t *c = malloc(n * sizeof *c), *o = malloc(n * sizeof *o);
        uint32_t *size = malloc(n * sizeof *size);
        assert_true(top && z && c && o && size);
        for (int64_t cyc = 0; cyc < 6; cyc++) {
            int32_t shift[3] = {(int32_t)cyc, (int32_t)(2 * cyc), (int32_t)(3 * cyc)};
            int64_t bonds;
            assert_int_equal(fs_lat_fragment(&pk, ell, shift, 1, &fr, &bonds, &e), FS_OK);
            assert_true(fr.nfrag > 100);
            fs_lat_sediment(&fr, dim, L, 11, cyc, top, o, c, z);
            for (uint32_t r = 0; r < fr.nfrag; r++)
                size[r] = fr.start[o[r] + 1] - fr.start[o[r]];
            assert_int_equal(fs_lat_check_support(dim, L, n, c, z, size, fr.nfrag, &e), FS_OK);
            fs_lat_from_columns(&p1, c, z, 1);
            /* thread counts that do and do not divide n, and the most used */
            const int tc[3] = {3, 4, 16};
            for (int k = 0; k < 3; k++) {
                fs_lat_from_columns(&pk, c, z, tc[k]);
                assert_memory_equal(p1.colstart, pk.colstart, (ncol + 1) * sizeof *pk.colstart);
                assert_memory_equal(p1.z, pk.z, n * sizeof *pk.z);
            }
#ifdef FS_HAVE_OPENMP
            /* inside a parallel region (no nesting) the runtime gives a team of
             * one thread however many are asked for: the same packing */
            omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
            {
#pragma omp single
                fs_lat_from_columns(&pk, c, z, 4);
            }
            assert_memory_equal(p1.colstart, pk.colstart, (ncol + 1) * sizeof *pk.colstart);
            assert_memory_equal(p1.z, pk.z, n * sizeof *pk.z);
#endif
            fs_lat_sort_columns(&pk, 1); /* the canonical form the check asks for */
            assert_int_equal(fs_lat_check_packing(&pk, n, &e), FS_OK);
        }
        fs_frags_free(&fr);
        fs_lat_free(&pk);
        fs_lat_free(&p1);
        free(top), free(z), free(c), free(o), free(size);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lands_on_ground),
        cmocka_unit_test(first_vertical_contact),
        cmocka_unit_test(periodic_translation),
        cmocka_unit_test(rotated_landing),
        cmocka_unit_test(support_check_catches_violations),
        cmocka_unit_test(packing_check_catches_violations),
        cmocka_unit_test(columns_threads_identical),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
