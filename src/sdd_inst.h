/* sdd_inst.h: the calls of one instance of the steepest-descent deposition
 * core (sdd_core.inc), declared once for both dimensions, as the core defines
 * them once.  The fs_sdd_* calls of sdd.h for one dimension, on SDD_INST_D
 * coordinates per particle ((x, z) in 2D, (x, y, z) in 3D): sdd.h says what
 * each does.
 *
 * The including header (sdd2.h, sdd3.h) defines SDD_INST_T (the sediment
 * type), SDD_INST_FN(name) (the name of its call `name`) and SDD_INST_D, then
 * includes this file, which undefines them.  No include guard: it is
 * included once per instance. */
#include "sdd.h"

#include <stddef.h>

typedef struct SDD_INST_T SDD_INST_T;

fs_status SDD_INST_FN(create)(double L, size_t capacity, SDD_INST_T **out, fs_error *e);
void SDD_INST_FN(destroy)(SDD_INST_T *s);
void SDD_INST_FN(clear)(SDD_INST_T *s);
size_t SDD_INST_FN(count)(const SDD_INST_T *s);
double SDD_INST_FN(period)(const SDD_INST_T *s);
void SDD_INST_FN(position)(const SDD_INST_T *s, size_t i, double p[SDD_INST_D]);
fs_status SDD_INST_FN(add_fixed)(SDD_INST_T *s, const double p[SDD_INST_D], fs_error *e);
fs_status SDD_INST_FN(check_rest)(SDD_INST_T *s, const fs_sdd_params *p, const double *pos, int m,
                                  size_t n_below, int *stable, fs_error *e);
fs_status SDD_INST_FN(contacts)(SDD_INST_T *s, double eps_c, int *count, fs_error *e);
fs_status SDD_INST_FN(min_distance)(SDD_INST_T *s, double *dmin, fs_error *e);
void SDD_INST_FN(set_threads)(SDD_INST_T *s, int threads);
fs_status SDD_INST_FN(view_create)(const SDD_INST_T *s, SDD_INST_T **out, fs_error *e);
void SDD_INST_FN(view_destroy)(SDD_INST_T *v);
fs_status SDD_INST_FN(view_settle)(SDD_INST_T *v, const SDD_INST_T *s, const fs_sdd_params *p,
                                   const double *body, int m, const double h[SDD_INST_D - 1],
                                   fs_rng *rng, double *out, fs_sdd_stats *st, fs_sdd_reads *rd,
                                   fs_error *e);
fs_status SDD_INST_FN(add_cluster)(SDD_INST_T *s, const double *pos, int m, fs_error *e);
size_t SDD_INST_FN(column)(const SDD_INST_T *s, const double *pos);
size_t SDD_INST_FN(columns)(const SDD_INST_T *s);
double SDD_INST_FN(top)(const SDD_INST_T *s);
void SDD_INST_FN(share)(SDD_INST_T *s, int on);
void SDD_INST_FN(retire_tag)(SDD_INST_T *s, uint64_t tag);
void SDD_INST_FN(versions)(SDD_INST_T *s, uint64_t *ver);
void SDD_INST_FN(reclaim)(SDD_INST_T *s, uint64_t safe);
void SDD_INST_FN(view_limit)(SDD_INST_T *v, size_t n);

#undef SDD_INST_T
#undef SDD_INST_FN
#undef SDD_INST_D
