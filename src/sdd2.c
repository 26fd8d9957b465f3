/* sdd2.c: the 2D steepest-descent deposition engine of docs/model.md §7 (disks in the
 * x-z plane), the instance D = 2 of the core sdd_core.inc with the geometry of
 * sdd_geom2.h. */
#include "sdd2.h"
#include "sdd_geom2.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SDD_T fs_sdd2
#define SDD_FN(name) fs_sdd2_##name
#include "sdd_core.inc"

fs_status fs_sdd2_drop(fs_sdd2 *s, const fs_sdd_params *p, const double *body, int m, double x,
                       fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e)
{
    double h[1] = {x};
    return drop(s, p, body, m, h, rng, out, st, e);
}
