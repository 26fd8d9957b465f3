/* test_rotation.c: the lattice rotation groups, and that sedimentation uses
 * every rotation equally often. */
#include "testutil.h"
#include "internal.h"

static void mul(const int *a, const int *b, int *c)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            c[3 * i + j] = 0;
            for (int k = 0; k < 3; k++)
                c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
        }
}

static int find(int dim, const int *m)
{
    for (int k = 0; k < fs_rot_lattice_count(dim); k++)
        if (!memcmp(fs_rot_lattice(dim, k), m, 9 * sizeof(int)))
            return k;
    return -1;
}

static int det3(const int *m)
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

static void group(int dim)
{
    int n = fs_rot_lattice_count(dim);
    assert_int_equal(n, dim == 3 ? 24 : 4);
    const int id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    assert_int_equal(find(dim, id), 0);
    for (int a = 0; a < n; a++) {
        const int *A = fs_rot_lattice(dim, a);
        assert_int_equal(det3(A), 1);
        int t[9], p[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                t[3 * i + j] = A[3 * j + i];
        mul(A, t, p); /* orthogonal: A A^T = 1 */
        assert_memory_equal(p, id, sizeof id);
        if (dim == 2) /* y is fixed: rotations in the x-z plane */
            assert_true(A[4] == 1 && A[1] == 0 && A[3] == 0 && A[5] == 0 && A[7] == 0);
        for (int b = 0; b < n; b++) {
            if (b != a)
                assert_memory_not_equal(A, fs_rot_lattice(dim, b), 9 * sizeof(int));
            int c[9];
            mul(A, fs_rot_lattice(dim, b), c);
            assert_true(find(dim, c) >= 0); /* closure */
        }
    }
}

static void cube_group(void **st)
{
    (void)st;
    group(3);
}

static void square_group(void **st)
{
    (void)st;
    group(2);
}

/* Drop one chiral fragment per cycle onto an empty floor and recover which
 * rotation was used from the shape it landed with. */
static void used_uniformly(int dim)
{
    /* Sites (0,0,0), (1,0,0), (0,2,0), (0,0,3) in 3D; (0,0,0), (1,0,0), (0,0,2) in 2D:
     * no two rotations map the shape to the same set of offsets. */
    uint32_t member3[4] = {fs_lat_pack(0, 0, 0), fs_lat_pack(1, 0, 0), fs_lat_pack(0, 2, 0),
                           fs_lat_pack(0, 0, 3)};
    uint32_t member2[3] = {fs_lat_pack(0, 0, 0), fs_lat_pack(1, 0, 0), fs_lat_pack(0, 0, 2)};
    uint32_t *member = dim == 3 ? member3 : member2;
    uint32_t m = dim == 3 ? 4 : 3;
    uint32_t start[2] = {0, m};
    fs_frags fr = {.nfrag = 1, .cap = m, .start = start, .member = member};
    const int32_t L = 16, ny = dim == 3 ? L : 1;
    int n = fs_rot_lattice_count(dim);
    int32_t top[256];
    uint32_t order[1], col[4];
    int32_t z[4];
    long count[24] = {0};
    const int draws = 2400 * (dim == 3 ? 10 : 1);
    for (int cyc = 0; cyc < draws; cyc++) {
        fs_lat_sediment(&fr, dim, L, 5, cyc, top, order, col, z);
        /* Offsets of members 1.. relative to member 0, unwrapped. */
        int found = -1;
        for (int k = 0; k < n && found < 0; k++) {
            const int *R = fs_rot_lattice(dim, k);
            int ok = 1;
            for (uint32_t q = 1; q < m && ok; q++) {
                int32_t i = (int32_t)(member[q] & FS_PACK_MASK);
                int32_t j = (int32_t)((member[q] >> FS_PACK_BITS) & FS_PACK_MASK);
                int32_t l = (int32_t)(member[q] >> (2 * FS_PACK_BITS));
                int32_t dx = R[0] * i + R[1] * j + R[2] * l;
                int32_t dy = R[3] * i + R[4] * j + R[5] * l;
                int32_t dz = R[6] * i + R[7] * j + R[8] * l;
                int32_t ox = (int32_t)(col[q] % (uint32_t)L) - (int32_t)(col[0] % (uint32_t)L);
                int32_t oy = (int32_t)(col[q] / (uint32_t)L) - (int32_t)(col[0] / (uint32_t)L);
                ox = ((ox - dx) % L + L) % L;
                oy = ((oy - dy) % ny + ny) % ny;
                ok = ox == 0 && oy == 0 && z[q] - z[0] == dz;
            }
            if (ok)
                found = k;
        }
        assert_true(found >= 0);
        count[found]++;
    }
    /* Chi-square with n-1 degrees of freedom: 0.999 quantiles 49.7 (23), 16.3 (3). */
    double chi = 0, e = (double)draws / n;
    for (int k = 0; k < n; k++)
        chi += (count[k] - e) * (count[k] - e) / e;
    assert_true(chi < (dim == 3 ? 49.7 : 16.3));
}

static void cube_rotations_used_uniformly(void **st)
{
    (void)st;
    used_uniformly(3);
}

static void square_rotations_used_uniformly(void **st)
{
    (void)st;
    used_uniformly(2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cube_group),
        cmocka_unit_test(square_group),
        cmocka_unit_test(cube_rotations_used_uniformly),
        cmocka_unit_test(square_rotations_used_uniformly),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
