/* sdd3.h: the 3D instance of the steepest-descent deposition core
 * (sdd_core.inc, geometry sdd_geom3.h): a sediment of fixed spheres of
 * diameter 1 in a periodic L x L cell.  Internal: the library reaches it
 * through the face of sdd.h, whose fs_sdd_* calls for dimension 3 these are
 * (same arguments, same guarantees). */
#ifndef FS_SDD3_H
#define FS_SDD3_H

#include "sdd.h"

typedef struct fs_sdd3 fs_sdd3;

fs_status fs_sdd3_create(double L, size_t capacity, fs_sdd3 **out, fs_error *e);
void fs_sdd3_destroy(fs_sdd3 *s);
void fs_sdd3_clear(fs_sdd3 *s);
size_t fs_sdd3_count(const fs_sdd3 *s);
double fs_sdd3_period(const fs_sdd3 *s);
void fs_sdd3_position(const fs_sdd3 *s, size_t i, double p[3]);
fs_status fs_sdd3_add_fixed(fs_sdd3 *s, const double p[3], fs_error *e);
fs_status fs_sdd3_drop(fs_sdd3 *s, const fs_sdd_params *p, const double *body, int m, double x,
                       double y, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e);
fs_status fs_sdd3_check_rest(fs_sdd3 *s, const fs_sdd_params *p, const double *pos, int m,
                             size_t n_below, int *stable, fs_error *e);
fs_status fs_sdd3_contacts(fs_sdd3 *s, double eps_c, int *count, fs_error *e);
fs_status fs_sdd3_min_distance(fs_sdd3 *s, double *dmin, fs_error *e);

#endif
