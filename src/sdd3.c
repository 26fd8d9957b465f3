/* sdd3.c: the 3D steepest-descent deposition engine of docs/model.md §7 (spheres), the
 * instance D = 3 of the core sdd_core.inc with the geometry of sdd_geom3.h. */
#include "sdd3.h"
#include "sdd_geom3.h"

#include <math.h>
#include <string.h>

#define SDD_T fs_sdd3
#define SDD_FN(name) fs_sdd3_##name
#include "sdd_core.inc"

fs_status fs_sdd3_drop(fs_sdd3 *s, const fs_sdd_params *p, const double *body, int m, double x,
                       double y, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e)
{
    double h[2] = {x, y};
    return drop(s, p, body, m, h, rng, out, st, e);
}
