/* sdd2.h: the 2D instance of the steepest-descent deposition core
 * (sdd_core.inc), sdd.md restricted to the x-z plane, on (x, z) pairs.  The
 * library reaches it through the dimension-free face of sdd.h.
 *
 * A sediment (fs_sdd2) holds fixed disks of diameter 1 in a periodic strip
 * [0, L) above the ground (centres at z >= 1/2).  fs_sdd2_drop releases one
 * rigid cluster of disks above everything and settles it by the 2D rules of
 * sdd.md: fall M0, roll M1 about the centre of the one fixed disk it touches in
 * the sense that lowers the centre of mass (no M2); events E1 (new contact), E2
 * (ground), E3 (lowest point), E4 (level: the supporting disk reaches the height
 * of its pivot); steepest admissible motion; frustrated steps, tilts, stalls,
 * re-drops and freezes counted in fs_sdd_stats (rolls2 stays 0).  Rest on two
 * supports whose centres lie on either side, or on the ground (sticky).
 *
 * Guarantees: no two disks overlap by more than 1e-9; a cluster moves by one
 * accumulated rigid transform (one rotation angle plus a translation) applied to
 * its body-frame coordinates, so its internal distances are kept to rounding;
 * results depend only on the inputs and the rng stream.  Functions never print
 * and never exit.
 */
#ifndef FS_SDD2_H
#define FS_SDD2_H

#include "fragsed.h"
#include "rng.h"
#include "sdd.h"

#include <stddef.h>

typedef struct fs_sdd2 fs_sdd2;

/* An empty strip of period L (2 <= L <= 1e6) with room for capacity disks
 * (it grows as needed). */
fs_status fs_sdd2_create(double L, size_t capacity, fs_sdd2 **out, fs_error *e);
void fs_sdd2_destroy(fs_sdd2 *s);
/* Back to the empty floor (keeps the memory). */
void fs_sdd2_clear(fs_sdd2 *s);
size_t fs_sdd2_count(const fs_sdd2 *s);
double fs_sdd2_period(const fs_sdd2 *s);
/* Centre of fixed disk i: (x in [0, L), z). */
void fs_sdd2_position(const fs_sdd2 *s, size_t i, double p[2]);
/* Add one fixed disk (x wrapped into [0, L); z >= 1/2).  No overlap check. */
fs_status fs_sdd2_add_fixed(fs_sdd2 *s, const double p[2], fs_error *e);

/* Drop one rigid cluster of m disks: body[2*m] are its disk centres (x, z)
 * relative to its centre of mass, already rotated; x the horizontal position of
 * the centre of mass.  Releases it above everything, settles it, adds its disks
 * to the sediment (indices count .. count+m-1, in body order) and writes their
 * final centres (x wrapped into [0, L)) into out[2*m].  rng serves tie-breaking
 * tilts and re-drops (a re-drop takes a new random position and angle).  st (may
 * be NULL) accumulates the counters. */
fs_status fs_sdd2_drop(fs_sdd2 *s, const fs_sdd_params *p, const double *body, int m,
                       double x, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e);

/* The stability rule of sdd.md section 2 (2D) for a cluster whose disk centres
 * are pos[2*m] (any periodic images), against the fixed disks with index <
 * n_below only: *stable = 1 when it touches the ground or no admissible
 * descending motion exists. */
fs_status fs_sdd2_check_rest(fs_sdd2 *s, const fs_sdd_params *p, const double *pos, int m,
                             size_t n_below, int *stable, fs_error *e);

/* Number of contacts (centre distance <= 1 + eps_c, ground excluded) of every
 * fixed disk into count[fs_sdd2_count(s)]. */
fs_status fs_sdd2_contacts(fs_sdd2 *s, double eps_c, int *count, fs_error *e);
/* Smallest centre distance between two fixed disks (periodic), or +inf. */
fs_status fs_sdd2_min_distance(fs_sdd2 *s, double *dmin, fs_error *e);

#endif
