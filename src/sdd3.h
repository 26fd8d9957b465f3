/* sdd3.h: the 3D instance of the steepest-descent deposition core
 * (sdd_core.inc): a sediment of fixed spheres of diameter 1 in a periodic
 * L x L cell above a hard ground (centres at z >= 1/2).  Internal: the library
 * and the tests reach it through the dimension-free face of sdd.h.
 *
 * Guarantees: no two spheres overlap by more than 1e-9; a cluster moves by one
 * accumulated rigid transform (unit quaternion plus translation) applied to its
 * body-frame coordinates, so its internal distances are kept to rounding;
 * results depend only on the inputs and the rng stream (no globals, no
 * dependence on threads).  Functions never print and never exit.
 */
#ifndef FS_SDD3_H
#define FS_SDD3_H

#include "sdd.h"

typedef struct fs_sdd3 fs_sdd3;

/* An empty sediment of period L (2 <= L <= 1e6) with room for capacity spheres
 * (it grows as needed). */
fs_status fs_sdd3_create(double L, size_t capacity, fs_sdd3 **out, fs_error *e);
void fs_sdd3_destroy(fs_sdd3 *s);
/* Back to the empty floor (keeps the memory). */
void fs_sdd3_clear(fs_sdd3 *s);
size_t fs_sdd3_count(const fs_sdd3 *s);
double fs_sdd3_period(const fs_sdd3 *s);
/* Centre of fixed sphere i, x and y in [0, L). */
void fs_sdd3_position(const fs_sdd3 *s, size_t i, double p[3]);
/* Add one fixed sphere (x, y wrapped into [0, L); z >= 1/2).  No overlap check. */
fs_status fs_sdd3_add_fixed(fs_sdd3 *s, const double p[3], fs_error *e);

/* Drop one rigid cluster of m spheres: body[3*m] are its sphere centres relative
 * to its centre of mass, already rotated; (x, y) the horizontal position of the
 * centre of mass.  Releases it above everything, settles it, adds its spheres to
 * the sediment (indices count .. count+m-1, in body order) and writes their final
 * centres (x, y wrapped into [0, L)) into out[3*m].  rng serves tie-breaking
 * tilts and re-drops (a re-drop takes a new random position and rotation).
 * st (may be NULL) accumulates the counters. */
fs_status fs_sdd3_drop(fs_sdd3 *s, const fs_sdd_params *p, const double *body, int m,
                       double x, double y, fs_rng *rng, double *out, fs_sdd_stats *st,
                       fs_error *e);

/* The stability rule of sdd.md section 2 for a cluster whose sphere centres are
 * pos[3*m] (any periodic images), against the fixed spheres with index < n_below
 * only: *stable = 1 when it touches the ground or no admissible descending
 * motion exists. */
fs_status fs_sdd3_check_rest(fs_sdd3 *s, const fs_sdd_params *p, const double *pos, int m,
                             size_t n_below, int *stable, fs_error *e);

/* Number of contacts (centre distance <= 1 + eps_c, ground excluded) of every
 * fixed sphere into count[fs_sdd3_count(s)]. */
fs_status fs_sdd3_contacts(fs_sdd3 *s, double eps_c, int *count, fs_error *e);
/* Smallest centre distance between two fixed spheres (periodic), or +inf. */
fs_status fs_sdd3_min_distance(fs_sdd3 *s, double *dmin, fs_error *e);

#endif
