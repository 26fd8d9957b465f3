/* xyz.c: extended XYZ (OVITO, ASE) for lattice packings: site centres
 * (x + 1/2, y + 1/2, z + 1/2), y = 0 in 2D.  Writing formats integers by hand,
 * since printf dominates the cost of a 10^7-particle file.
 */
#include "internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static char *put_half(char *p, int32_t v)
{
    /* v + 0.5 for v >= 0 */
    char tmp[16];
    int n = 0;
    uint32_t u = (uint32_t)v;
    do {
        tmp[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    while (n)
        *p++ = tmp[--n];
    *p++ = '.';
    *p++ = '5';
    return p;
}

fs_status fs_lat_write_xyz(const fs_lat *pk, FILE *f, const char *comment)
{
    int32_t hmax = 0;
    for (uint32_t c = 0; c < pk->ncol; c++)
        if (pk->colstart[c + 1] > pk->colstart[c] && pk->z[pk->colstart[c + 1] - 1] + 1 > hmax)
            hmax = pk->z[pk->colstart[c + 1] - 1] + 1;
    fprintf(f, "%u\n", pk->n);
    fprintf(f,
            "Lattice=\"%d 0 0 0 %d 0 0 0 %d\" Properties=species:S:1:pos:R:3 pbc=\"%s\" %s\n",
            pk->L, pk->ny, hmax > 0 ? hmax : 1, pk->dim == 3 ? "T T F" : "T F F",
            comment ? comment : "");
    char buf[1 << 16];
    size_t used = 0;
    for (uint32_t c = 0; c < pk->ncol; c++) {
        int32_t x = (int32_t)(c % (uint32_t)pk->L), y = (int32_t)(c / (uint32_t)pk->L);
        for (uint32_t i = pk->colstart[c]; i < pk->colstart[c + 1]; i++) {
            if (used > sizeof buf - 64) {
                if (fwrite(buf, 1, used, f) != used)
                    return FS_EIO;
                used = 0;
            }
            char *p = buf + used;
            *p++ = 'X';
            *p++ = ' ';
            p = put_half(p, x);
            *p++ = ' ';
            if (pk->dim == 3)
                p = put_half(p, y);
            else
                *p++ = '0';
            *p++ = ' ';
            p = put_half(p, pk->z[i]);
            *p++ = '\n';
            used = (size_t)(p - buf);
        }
    }
    if (used && fwrite(buf, 1, used, f) != used)
        return FS_EIO;
    return ferror(f) ? FS_EIO : FS_OK;
}

/* A coordinate of a site centre: must be an integer plus one half. */
static int site_of(double v, int32_t *out)
{
    double s = v - 0.5;
    double r = (double)(int64_t)(s < 0 ? s - 0.5 : s + 0.5);
    if (s < -1e9 || s > 2e9 || (s - r) > 1e-6 || (r - s) > 1e-6)
        return -1;
    *out = (int32_t)r;
    return 0;
}

fs_status fs_lat_read_xyz(const char *path, int dim, int32_t L, fs_lat *pk, fs_error *e)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL, "init: cannot read %s: %s", path, strerror(errno));
    char line[4096];
    long long n = -1;
    fs_status st = FS_OK;
    int32_t *x = NULL, *y = NULL, *z = NULL;
    if (!fgets(line, sizeof line, f) || sscanf(line, "%lld", &n) != 1 || n < 1 ||
        n > 1000000000) {
        st = fs_fail(e, FS_EINVAL,
                     "init: %s:1: expected the number of particles (1 .. 1e9)", path);
        goto done;
    }
    if (!fgets(line, sizeof line, f)) {
        st = fs_fail(e, FS_EINVAL, "init: %s:2: missing comment line", path);
        goto done;
    }
    x = malloc((size_t)n * sizeof *x);
    y = malloc((size_t)n * sizeof *y);
    z = malloc((size_t)n * sizeof *z);
    if (!x || !y || !z) {
        st = fs_fail(e, FS_ENOMEM, "init: out of memory for %lld particles", n);
        goto done;
    }
    for (long long i = 0; i < n; i++) {
        char sp[32];
        double a, b, c;
        if (!fgets(line, sizeof line, f) ||
            sscanf(line, "%31s %lf %lf %lf", sp, &a, &b, &c) != 4) {
            st = fs_fail(e, FS_EINVAL, "init: %s:%lld: expected 'species x y z' (%lld of %lld)",
                         path, i + 3, i + 1, n);
            goto done;
        }
        if (dim == 2)
            b = 0.5; /* the 2D plane: y is ignored */
        if (site_of(a, &x[i]) || site_of(b, &y[i]) || site_of(c, &z[i])) {
            st = fs_fail(e, FS_EINVAL,
                         "init: %s:%lld: a lattice site centre has coordinates integer + 0.5, "
                         "got (%g, %g, %g)", path, i + 3, a, b, c);
            goto done;
        }
        if (z[i] >= (int32_t)n + 1024) {
            st = fs_fail(e, FS_EINVAL,
                         "init: %s:%lld: height %d above N + 1024 = %lld: a packing of N "
                         "particles is never that tall (the model's packings stay below N)",
                         path, i + 3, z[i], n + 1024);
            goto done;
        }
    }
    st = fs_lat_alloc(pk, dim, L, (uint32_t)n, e);
    if (st)
        goto done;
    {
        fs_error sub;
        st = fs_lat_from_sites(pk, x, y, z, &sub);
        if (st) {
            fs_lat_free(pk);
            st = fs_fail(e, FS_EINVAL, "init: %s: %s", path, sub.msg);
        }
    }
done:
    free(x);
    free(y);
    free(z);
    fclose(f);
    return st;
}
