/* rotation.c: the lattice rotation groups.
 *
 * 3D: the 24 proper rotations of the cube are the signed permutation matrices
 * with determinant +1.  2D: the 4 rotations of the square in the x-z plane
 * (rotations about the y axis by multiples of 90 degrees).  The tables are
 * built once, in a fixed order (identity first), by enumerating permutations
 * and sign patterns; tests check closure, determinant and uniform use.
 */
#include "internal.h"

#include <pthread.h>

static int rot3[24][9];
static int rot2[4][9];
static pthread_once_t once = PTHREAD_ONCE_INIT;

static int det3(const int *m)
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

static void build(void)
{
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                    {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    int n = 0;
    for (int p = 0; p < 6; p++)
        for (int s = 0; s < 8; s++) {
            int m[9] = {0};
            for (int r = 0; r < 3; r++)
                m[3 * r + perms[p][r]] = (s >> r) & 1 ? -1 : 1;
            if (det3(m) == 1) {
                for (int i = 0; i < 9; i++)
                    rot3[n][i] = m[i];
                n++;
            }
        }
    /* About y: (x, z) -> (x cos - z sin, x sin + z cos) for 0, 90, 180, 270 degrees. */
    static const int cs[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    for (int k = 0; k < 4; k++) {
        int c = cs[k][0], s = cs[k][1];
        int m[9] = {c, 0, -s, 0, 1, 0, s, 0, c};
        for (int i = 0; i < 9; i++)
            rot2[k][i] = m[i];
    }
}

int fs_rot_lattice_count(int dim) { return dim == 3 ? 24 : 4; }

const int *fs_rot_lattice(int dim, int k)
{
    pthread_once(&once, build);
    return dim == 3 ? rot3[k] : rot2[k];
}
