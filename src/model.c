/* model.c: the table of models.  A model is one entry; adding a model adds an
 * entry and touches nothing else (the run, the checkpoint and the command
 * work through the entry's functions). */
#include "internal.h"

#include <string.h>

static const fs_model *const models[] = {
    &fs_model_lattice3d,
    &fs_model_lattice2d,
    &fs_model_offlattice3d,
    &fs_model_offlattice2d,
};

const fs_model *fs_model_find(const char *name)
{
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
        if (strcmp(models[i]->name, name) == 0)
            return models[i];
    return NULL;
}

void fs_model_names(char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = 0;
    for (size_t i = 0; i < sizeof models / sizeof models[0] && used < n; i++)
        used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", models[i]->name);
}
