/* fuzz_xyz.c: the extended-XYZ reader (src/xyz.c) behind every packing file
 * (--init, render, analyze) and cluster file, on the input as a file.  What
 * it accepts must survive the writer: written and read again, the same
 * positions bit for bit (the writer's %.17g is exact), else abort. */
#include "fuzz.h"
#include "xyz.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Write x's positions with the module's writer and read them back. */
static void round_trip(const fs_xyz *x)
{
    const char *path = fs_fuzz_file("again.xyz", NULL, 0);
    FILE *f = fopen(path, "w");
    if (!f)
        abort();
    const fs_xyz_header h = {x->n, 3, {1, 1, 1}, 0, NULL, 0, NULL};
    if (fs_xyz_write(f, &h, x->pos) != FS_OK || fclose(f) != 0)
        abort();
    const fs_xyz_rules rules = {x->n, x->n, NULL};
    fs_xyz y;
    fs_error e;
    if (!(f = fopen(path, "r")))
        abort();
    if (fs_xyz_read(f, path, &rules, &y, &e) != FS_OK) {
        fprintf(stderr, "fuzz_xyz: the writer's file is refused: %s\n", e.msg);
        abort();
    }
    fclose(f);
    if (y.n != x->n || (x->n && memcmp(x->pos, y.pos, 3 * x->n * sizeof(double)) != 0)) {
        fprintf(stderr, "fuzz_xyz: positions differ after a round trip\n");
        abort();
    }
    fs_xyz_free(&y);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fs_fuzz_file("packing.xyz", data, size);
    FILE *f = fopen(path, "r");
    if (!f)
        abort();
    /* render's rules: any count, an integer column that colours by fragment */
    static const char *const prop_names[] = {"fragment", "cluster", "frag", NULL};
    const fs_xyz_rules rules = {0, (uint64_t)1 << 40, prop_names};
    fs_xyz x;
    fs_error e;
    fs_status st = fs_xyz_read(f, "packing.xyz", &rules, &x, &e);
    rewind(f);
    uint64_t n;
    fs_xyz_read_count(f, "packing.xyz", 1, 1000000000, &n, &e);
    fclose(f);
    if (st != FS_OK)
        return 0;
    char v[64];
    fs_xyz_comment_value(x.comment, "model", v, sizeof v);
    fs_xyz_comment_value(x.comment, "Properties", v, sizeof v);
    round_trip(&x);
    fs_xyz_free(&x);
    return 0;
}
