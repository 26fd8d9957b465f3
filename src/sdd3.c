/* sdd3.c: the 3D steepest-descent deposition engine of sdd.md (spheres), the
 * instance D = 3 of the core sdd_core.inc with the geometry of sdd_geom3.h, and
 * the parameters and counters that both instances share (sdd.h). */
#include "sdd.h"
#include "sdd_geom3.h"

#include <math.h>
#include <string.h>

void fs_sdd_params_default(fs_sdd_params *p)
{
    p->eps_c = 1e-8;
    p->eps_open = 1e-6;
    p->eps_g = 1e-12;
    p->dphi = 0.01;
    p->max_events = 1000000;
    p->crawl_window = 10000;
    p->crawl_descent = 0.01;
}

fs_status fs_sdd_params_check(const fs_sdd_params *p, fs_error *e)
{
    if (!(p->eps_c >= 1e-14 && p->eps_c <= 1e-3))
        return fs_fail(e, FS_EINVAL, "eps_c = %g: allowed range [1e-14, 1e-3]", p->eps_c);
    if (!(p->eps_open >= 1e-12 && p->eps_open <= 1e-2))
        return fs_fail(e, FS_EINVAL, "eps_open = %g: allowed range [1e-12, 1e-2]",
                       p->eps_open);
    if (!(p->eps_g >= 0 && p->eps_g <= 1e-3))
        return fs_fail(e, FS_EINVAL, "eps_g = %g: allowed range [0, 1e-3]", p->eps_g);
    if (!(p->dphi >= 1e-6 && p->dphi <= 1))
        return fs_fail(e, FS_EINVAL, "dphi = %g: allowed range [1e-6, 1]", p->dphi);
    if (p->max_events < 1)
        return fs_fail(e, FS_EINVAL, "max_events = %lld: must be >= 1",
                       (long long)p->max_events);
    if (p->crawl_window < 0)
        return fs_fail(e, FS_EINVAL, "crawl_window = %lld: must be >= 0 (0: off)",
                       (long long)p->crawl_window);
    if (!(p->crawl_descent >= 0 && p->crawl_descent <= 1))
        return fs_fail(e, FS_EINVAL, "crawl_descent = %g: allowed range [0, 1]",
                       p->crawl_descent);
    return FS_OK;
}

void fs_sdd_stats_init(fs_sdd_stats *st)
{
    memset(st, 0, sizeof *st);
    st->min_dist = INFINITY;
}
#define SDD_T fs_sdd
#define SDD_FN(name) fs_sdd_##name
#include "sdd_core.inc"

fs_status fs_sdd_drop(fs_sdd *s, const fs_sdd_params *p, const double *body, int m,
                      double x, double y, fs_rng *rng, double *out, fs_sdd_stats *st,
                      fs_error *e)
{
    double h[2] = {x, y};
    return drop(s, p, body, m, h, rng, out, st, e);
}
