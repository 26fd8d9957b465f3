/* sdd3.h: the 3D instance of the steepest-descent deposition core
 * (sdd_core.inc, geometry sdd_geom3.h): a sediment of fixed spheres of
 * diameter 1 in a periodic L x L cell.  Internal: the library reaches it
 * through the face of sdd.h, whose fs_sdd_* calls for dimension 3 these are
 * (same arguments, same guarantees). */
#ifndef FS_SDD3_H
#define FS_SDD3_H

#include "sdd.h"

#define SDD_INST_T fs_sdd3
#define SDD_INST_FN(name) fs_sdd3_##name
#define SDD_INST_D 3
#include "sdd_inst.h"

fs_status fs_sdd3_drop(fs_sdd3 *s, const fs_sdd_params *p, const double *body, int m, double x,
                       double y, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e);

#endif
