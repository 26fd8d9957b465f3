/* sdd2.h: the 2D instance of the steepest-descent deposition core
 * (sdd_core.inc), docs/model.md §7 restricted to the x-z plane, on (x, z) pairs.  The
 * library reaches it through the dimension-free face of sdd.h.
 *
 * A sediment (fs_sdd2) holds fixed disks of diameter 1 in a periodic strip
 * [0, L) above the ground (centres at z >= 1/2).  fs_sdd2_drop releases one
 * rigid cluster of disks above everything below it and settles it by the 2D rules of
 * docs/model.md §7: fall M0, roll M1 about the centre of the one fixed disk it touches in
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

#include "sdd.h"

#define SDD_INST_T fs_sdd2
#define SDD_INST_FN(name) fs_sdd2_##name
#define SDD_INST_D 2
#include "sdd_inst.h"

/* Drop one rigid cluster of m disks: body[2*m] are its disk centres (x, z)
 * relative to its centre of mass, already rotated; x the horizontal position of
 * the centre of mass (fs_sdd_drop on (x, z) pairs). */
fs_status fs_sdd2_drop(fs_sdd2 *s, const fs_sdd_params *p, const double *body, int m, double x,
                       fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e);

#endif
