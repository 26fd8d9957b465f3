/* model.c: the table of models and its public lookup.  A model is one entry;
 * adding a model adds an entry and touches nothing else (the run, the
 * checkpoint, params, analysis and the commands work through the entry). */
#include "internal.h"
#include "options.h"
#include "xyz.h"

#include <stdlib.h>
#include <string.h>

static const fs_model *const models[] = {
    &fs_model_lattice3d,
    &fs_model_lattice2d,
    &fs_model_offlattice3d,
    &fs_model_offlattice2d,
};
#define NMODELS (sizeof models / sizeof models[0])

const fs_model *fs_model_find(const char *name)
{
    for (size_t i = 0; i < NMODELS; i++)
        if (strcmp(models[i]->info.name, name) == 0)
            return models[i];
    return NULL;
}

void fs_model_names(char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = 0;
    for (size_t i = 0; i < NMODELS && used < n; i++)
        used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", models[i]->info.name);
}

size_t fs_model_count(void) { return NMODELS; }

const fs_model_info *fs_model_info_at(size_t i) { return i < NMODELS ? &models[i]->info : NULL; }

fs_status fs_model_info_get(const char *name, fs_model_info *out, fs_error *e)
{
    const fs_model *m = fs_model_find(name);
    if (!m) {
        char names[256];
        fs_model_names(names, sizeof names);
        return fs_fail(e, FS_EINVAL, "unknown model '%s'; the models are: %s", name, names);
    }
    *out = m->info;
    return FS_OK;
}

/* The shortest %g text of v that reads back to v, with the exponent written
 * without a plus sign or leading zeros (1e-08 -> 1e-8), as docs/model.md writes it. */
static void shortest(double v, char *out, size_t n)
{
    char txt[40];
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(txt, sizeof txt, "%.*g", prec, v);
        if (strtod(txt, NULL) == v)
            break;
    }
    char *x = strchr(txt, 'e');
    if (x) {
        char *d = x + 1; /* where the digits go: after a minus sign, over a plus */
        if (*d == '-')
            d++;
        char *s = *d == '+' ? d + 1 : d;
        while (*s == '0' && s[1])
            s++;
        memmove(d, s, strlen(s) + 1);
    }
    snprintf(out, n, "%s", txt);
}

size_t fs_model_contact_rule(const fs_model_info *m, const fs_params *p, char *buf, size_t n)
{
    static const char mark[] = "{eps-c}";
    const char *at = strstr(m->contact, mark);
    if (!at)
        return (size_t)snprintf(buf, n, "%s", m->contact);
    char eps[40];
    shortest(p->eps_c, eps, sizeof eps);
    return (size_t)snprintf(buf, n, "%.*s%s%s", (int)(at - m->contact), m->contact, eps,
                            at + sizeof mark - 1);
}

double fs_model_h0(const fs_model_info *m, double N, double L)
{
    double area = m->dim == 3 ? L * L : L;
    return N * m->particle_volume / area;
}

const char *const fs_packing_int_names[FS_PACKING_INTS] = {"fragment", "cycle"};

fs_status fs_packing_write_run(fs_packing_out *o, const int32_t *ids, int64_t t, FILE *xyz,
                               FILE *vtk)
{
    o->h.nint = FS_PACKING_INTS;
    o->h.int_names = fs_packing_int_names;
    o->ints[0] = ids;
    o->ints[1] = NULL;
    o->fill[1] = t > 0 ? t : -1;
    fs_status st = fs_xyz_write_packing(xyz, o);
    if (!st && vtk)
        st = fs_vtk_write_packing(vtk, o);
    return st;
}

FILE *fs_init_open(const char *path, fs_error *e)
{
    fs_error sub;
    FILE *f = fs_open_regular(path, &sub); /* a FIFO or device is refused, never waited on */
    if (f)
        return f;
    static const char *const words[] = {"dense", "needle"};
    const char *sg = fs_opt_suggest(path, words, 2);
    fs_fail(e, FS_EINVAL,
            "init must be dense|needle|FILE (an extended XYZ file); got '%s'%s%s%s: %s", path,
            sg ? " (did you mean '" : "", sg ? sg : "", sg ? "'?)" : "", sub.msg);
    return NULL;
}
