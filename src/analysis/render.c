/* render.c: extended XYZ in, shaded PNG out (`fragsed render`, and the
 * snapshots of `fragsed analyze`).
 *
 * One pass over the particles into a depth buffer: a sphere is a screen-space
 * impostor whose per-pixel depth and normal follow from the sphere equation,
 * so no meshes are built and the cost is O(N + covered pixels).  2D disks are
 * shaded like spheres seen face on; 2D lattice sites are filled squares (they
 * tile the plane like the chapter's lattice pictures); 3D lattice sites are
 * drawn as spheres of diameter 1, which shows the pores better than cubes. */
#include "render.h"
#include "internal.h"
#include "parse.h"
#include "xyz.h"

#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdlib.h>
#include <string.h>

void fs_rn_packing_free(fs_rn_packing *p)
{
    if (!p)
        return;
    free(p->x);
    free(p->y);
    free(p->z);
    free(p->prop);
    p->x = p->y = p->z = NULL;
    p->prop = NULL;
}

void fs_rn_options_default(fs_rn_options *o)
{
    memset(o, 0, sizeof *o);
    o->color = FS_RN_HEIGHT;
    o->view = FS_RN_SIDE;
    o->width = 800;
    o->max_height = 8192;
}

void fs_rn_image_free(fs_rn_image *img)
{
    if (!img)
        return;
    free(img->rgb);
    img->rgb = NULL;
}

/* ------------------------------------------------------------ reading */

/* The `params` file beside the packing (a run directory), through the one
 * params reader: 1 when there is a readable one.  fragsed run does not
 * repeat ell in the XYZ comment line; a missing, odd or unreadable file only
 * means no ell or model for the caption. */
static int params_beside(const char *xyz, fs_params *par)
{
    char p[FS_PATH_MAX];
    const char *slash = strrchr(xyz, '/');
    size_t dl = slash ? (size_t)(slash - xyz) : 0;
    if (dl + 8 >= sizeof p)
        return 0;
    if (slash) {
        memcpy(p, xyz, dl);
        strcpy(p + dl, "/params");
    } else {
        strcpy(p, "params");
    }
    char *text;
    size_t n;
    fs_error sub;
    if (fs_read_file(p, &text, &n, 1 << 20, &sub))
        return 0;
    fs_params_default(par);
    int ok = fs_params_parse_text(par, text, p, 0, &sub) == FS_OK;
    free(text);
    return ok;
}

/* Dimension and lattice of a packing read: the model table's for a named
 * model (an unknown name is an error), else guessed from the coordinates. */
static fs_status classify(const char *path, fs_rn_packing *p, double yspread, fs_error *e)
{
    if (p->model[0]) {
        fs_model_info mi;
        fs_error sub;
        if (fs_model_info_get(p->model, &mi, &sub))
            return fs_fail(e, FS_EINVAL, "%s line 2: %s", path, sub.msg);
        p->D = mi.dim;
        p->lattice = mi.lattice;
        return FS_OK;
    }
    p->D = (p->n == 0 || yspread < 1e-9) ? 2 : 3;
    /* No model key: call it a lattice when every coordinate is a site centre. */
    int lat = p->n > 0;
    for (size_t i = 0; i < p->n && i < 1000 && lat; i++)
        lat = fabs(p->x[i] - floor(p->x[i]) - 0.5) < 1e-9 &&
              fabs(p->z[i] - floor(p->z[i]) - 0.5) < 1e-9;
    p->lattice = lat;
    return FS_OK;
}

/* What the comment line and the positions tell: the model, ell, the
 * dimension, lattice or not, the cell (the particles' extent without Lattice=). */
static fs_status rn_describe(const fs_xyz *xf, const char *path, fs_rn_packing *p, fs_error *e)
{
    char val[1024];
    p->Lx = p->Ly = p->Lz = NAN;
    if (xf->has_cell) {
        p->Lx = xf->cell[0];
        p->Ly = xf->cell[4];
        p->Lz = xf->cell[8];
    }
    if (fs_xyz_comment_value(xf->comment, "model", val, sizeof val)) {
        size_t l = strlen(val) < sizeof p->model ? strlen(val) : sizeof p->model - 1;
        memcpy(p->model, val, l);
        p->model[l] = '\0';
    }
    if (fs_xyz_comment_value(xf->comment, "ell", val, sizeof val))
        (void)fs_parse_i64(val, INT64_MIN, INT64_MAX, "ell", &p->ell, NULL);
    p->cycle = -1;
    if (fs_xyz_comment_value(xf->comment, "cycle", val, sizeof val))
        (void)fs_parse_i64(val, 0, INT64_MAX, "cycle", &p->cycle, NULL);
    if (!fs_xyz_comment_value(xf->comment, "Properties", p->properties, sizeof p->properties))
        p->properties[0] = '\0';
    fs_params par;
    if ((p->ell == 0 || !p->model[0]) && params_beside(path, &par)) {
        if (p->ell == 0)
            p->ell = par.ell;
        if (!p->model[0])
            snprintf(p->model, sizeof p->model, "%s", par.model);
    }
    double ymin = INFINITY, ymax = -INFINITY;
    for (size_t i = 0; i < p->n; i++) {
        ymin = fmin(ymin, p->y[i]);
        ymax = fmax(ymax, p->y[i]);
    }
    fs_status st = classify(path, p, ymax - ymin, e);
    if (st)
        return st;
    /* Without a Lattice key: the extent of the particles. */
    if (!isfinite(p->Lx) || !isfinite(p->Ly)) {
        double xm = 0, ym = 0;
        for (size_t i = 0; i < p->n; i++) {
            xm = fmax(xm, p->x[i] + 0.5);
            ym = fmax(ym, p->y[i] + 0.5);
        }
        p->Lx = xm > 0 ? xm : 1;
        p->Ly = ym > 0 ? ym : 1;
    }
    return FS_OK;
}

fs_status fs_rn_read_xyz(const char *path, fs_rn_packing *p, fs_error *e)
{
    return fs_rn_read_xyz_column(path, "fragment", p, e);
}

fs_status fs_rn_read_xyz_column(const char *path, const char *column, fs_rn_packing *p, fs_error *e)
{
    memset(p, 0, sizeof *p);
    static const char *const fragment_names[] = {"fragment", "frag", NULL};
    static const char *const cluster_names[] = {"cluster", NULL};
    const char *const *names = NULL;
    if (column && !strcmp(column, "fragment"))
        names = fragment_names;
    else if (column && !strcmp(column, "cluster"))
        names = cluster_names;
    else if (column)
        return fs_fail(e, FS_EINVAL,
                       "--color: no per-particle column '%s' is known (fragment, "
                       "cluster)",
                       column);
    FILE *f = fs_open_regular(path, e); /* a FIFO or device is refused, never waited on */
    if (!f)
        return FS_EINVAL;
    const fs_xyz_rules rules = {0, (uint64_t)1 << 40, names};
    const char *base = strrchr(path, '/');
    snprintf(p->name, sizeof p->name, "%s", base ? base + 1 : path);
    if (column)
        snprintf(p->prop_name, sizeof p->prop_name, "%s", column);
    fs_xyz xf;
    fs_status st = fs_xyz_read(f, path, &rules, &xf, e);
    fclose(f);
    if (st)
        return st;
    p->n = (size_t)xf.n;
    p->x = malloc((p->n + 1) * sizeof(double));
    p->y = malloc((p->n + 1) * sizeof(double));
    p->z = malloc((p->n + 1) * sizeof(double));
    if (xf.prop) {
        p->prop = xf.prop; /* the packing owns the column from here */
        xf.prop = NULL;
    }
    if (!p->x || !p->y || !p->z) {
        fs_xyz_free(&xf);
        fs_rn_packing_free(p);
        return fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
    }
    for (size_t i = 0; i < p->n; i++) {
        p->x[i] = xf.pos[3 * i];
        p->y[i] = xf.pos[3 * i + 1];
        p->z[i] = xf.pos[3 * i + 2];
    }
    st = rn_describe(&xf, path, p, e);
    fs_xyz_free(&xf);
    if (st)
        fs_rn_packing_free(p);
    return st;
}

/* ---------------------------------------------------------- fragments */

static uint64_t mix64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

static size_t uf_find(size_t *par, size_t i)
{
    while (par[i] != i) {
        par[i] = par[par[i]];
        i = par[i];
    }
    return i;
}

struct cell_entry {
    uint64_t key;
    size_t start, count;
};

static uint64_t cell_key(int64_t cx, int64_t cy, int64_t cz)
{
    return ((uint64_t)(cx + (1 << 20)) & 0x1fffff) |
           (((uint64_t)(cy + (1 << 20)) & 0x1fffff) << 21) |
           (((uint64_t)(cz + 1) & 0x3fffff) << 42);
}

struct keyed {
    uint64_t key;
    size_t i;
};

static int cmp_keyed(const void *a, const void *b)
{
    const struct keyed *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return x->i < y->i ? -1 : x->i > y->i;
}

fs_status fs_rn_fragments(const fs_rn_packing *p, int64_t ell, int64_t *id, fs_error *e)
{
    if (ell < 1)
        return fs_fail(e, FS_EINVAL, "--ell: the knife period must be >= 1 to colour by fragment");
    size_t n = p->n;
    /* Cells slightly larger than the contact distance 1 + 1e-8: every
     * contact joins particles in the same or adjacent cells. */
    const double cs = 1.0 + 1e-6, reach2 = (1.0 + 1e-8) * (1.0 + 1e-8);
    struct keyed *k = malloc((n + 1) * sizeof *k);
    size_t *par = malloc((n + 1) * sizeof *par);
    size_t hcap = 16;
    while (hcap < 2 * n + 2)
        hcap *= 2;
    struct cell_entry *tab = calloc(hcap, sizeof *tab);
    if (!k || !par || !tab) {
        free(k);
        free(par);
        free(tab);
        return fs_fail(e, FS_ENOMEM, "out of memory finding fragments");
    }
    for (size_t i = 0; i < n; i++) {
        k[i].key = cell_key((int64_t)floor(p->x[i] / cs), (int64_t)floor(p->y[i] / cs),
                            (int64_t)floor(p->z[i] / cs));
        k[i].i = i;
        par[i] = i;
    }
    qsort(k, n, sizeof *k, cmp_keyed);
    /* Hash table cell key -> run of particles in the sorted array.  Slots
     * with count 0 are empty (every stored cell holds at least one). */
    for (size_t a = 0; a < n;) {
        size_t b = a;
        while (b < n && k[b].key == k[a].key)
            b++;
        size_t h = mix64(k[a].key) & (hcap - 1);
        while (tab[h].count)
            h = (h + 1) & (hcap - 1);
        tab[h].key = k[a].key;
        tab[h].start = a;
        tab[h].count = b - a;
        a = b;
    }
    for (size_t i = 0; i < n; i++) {
        int64_t cx = (int64_t)floor(p->x[i] / cs), cy = (int64_t)floor(p->y[i] / cs),
                cz = (int64_t)floor(p->z[i] / cs);
        int64_t bx = (int64_t)floor(p->x[i] / (double)ell),
                by = (int64_t)floor(p->y[i] / (double)ell),
                bz = (int64_t)floor(p->z[i] / (double)ell);
        for (int dz = -1; dz <= 1; dz++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    if (cz + dz < -1)
                        continue;
                    uint64_t key = cell_key(cx + dx, cy + dy, cz + dz);
                    size_t h = mix64(key) & (hcap - 1);
                    while (tab[h].count && tab[h].key != key)
                        h = (h + 1) & (hcap - 1);
                    if (!tab[h].count)
                        continue;
                    for (size_t q = tab[h].start; q < tab[h].start + tab[h].count; q++) {
                        size_t j = k[q].i;
                        if (j <= i)
                            continue;
                        double ddx = p->x[j] - p->x[i], ddy = p->y[j] - p->y[i],
                               ddz = p->z[j] - p->z[i];
                        if (ddx * ddx + ddy * ddy + ddz * ddz > reach2)
                            continue;
                        /* Bonds between boxes are cut by the knives. */
                        if ((int64_t)floor(p->x[j] / (double)ell) != bx ||
                            (int64_t)floor(p->y[j] / (double)ell) != by ||
                            (int64_t)floor(p->z[j] / (double)ell) != bz)
                            continue;
                        size_t ri = uf_find(par, i), rj = uf_find(par, j);
                        if (ri < rj)
                            par[rj] = ri;
                        else if (rj < ri)
                            par[ri] = rj;
                    }
                }
    }
    for (size_t i = 0; i < n; i++)
        id[i] = (int64_t)uf_find(par, i);
    free(k);
    free(par);
    free(tab);
    return FS_OK;
}

/* ------------------------------------------------------------ drawing */

/* A viridis-like ramp: dark blue-violet at the ground, yellow at the top. */
static void ramp(double t, double rgb[3])
{
    static const double stop[5][3] = {
        {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    if (!(t > 0))
        t = 0;
    if (t > 1)
        t = 1;
    double u = t * 4;
    int k = (int)u;
    if (k > 3)
        k = 3;
    double w = u - k;
    for (int c = 0; c < 3; c++)
        rgb[c] = ((1 - w) * stop[k][c] + w * stop[k + 1][c]) / 255.0;
}

/* Distinct colours for fragment ids: golden-ratio hue steps of a hash. */
static void id_color(int64_t id, double rgb[3])
{
    uint64_t h = mix64((uint64_t)id);
    double hue = fmod((double)(h >> 11) * (1.0 / 9007199254740992.0) * 7.0 * 0.618033988749895,
                      1.0) *
                 6.0;
    double s = 0.55 + 0.35 * (double)((h >> 3) & 0xff) / 255.0, v = 0.95;
    int i = (int)hue;
    double f = hue - i, pp = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    double r, g, b;
    switch (i % 6) {
    case 0:
        r = v;
        g = t;
        b = pp;
        break;
    case 1:
        r = q;
        g = v;
        b = pp;
        break;
    case 2:
        r = pp;
        g = v;
        b = t;
        break;
    case 3:
        r = pp;
        g = q;
        b = v;
        break;
    case 4:
        r = t;
        g = pp;
        b = v;
        break;
    default:
        r = v;
        g = pp;
        b = q;
        break;
    }
    rgb[0] = r;
    rgb[1] = g;
    rgb[2] = b;
}

struct camera {
    fs_rn_view view;
    double s;      /* pixels per unit (orthographic) or focal length */
    double u0, v1; /* world coordinates of the left and top image edges */
    double cam[3], fw[3], rt[3], up[3];
    int w, h;
};

/* Screen position (pixels), depth (smaller is nearer) and pixel radius of a
 * particle of radius 1/2 at (x, y, z). */
static int project(const struct camera *c, double x, double y, double z, double *px, double *py,
                   double *depth, double *rad)
{
    switch (c->view) {
    case FS_RN_SIDE:
        *px = (x - c->u0) * c->s;
        *py = (c->v1 - z) * c->s;
        *depth = y;
        *rad = 0.5 * c->s;
        return 1;
    case FS_RN_TOP:
        *px = (x - c->u0) * c->s;
        *py = (c->v1 - y) * c->s;
        *depth = -z;
        *rad = 0.5 * c->s;
        return 1;
    default: {
        double q[3] = {x - c->cam[0], y - c->cam[1], z - c->cam[2]};
        double zc = q[0] * c->fw[0] + q[1] * c->fw[1] + q[2] * c->fw[2];
        if (zc < 1.0)
            return 0;
        double xc = q[0] * c->rt[0] + q[1] * c->rt[1] + q[2] * c->rt[2];
        double yc = q[0] * c->up[0] + q[1] * c->up[1] + q[2] * c->up[2];
        *px = (xc / zc - c->u0) * c->s;
        *py = (c->v1 - yc / zc) * c->s;
        *depth = zc;
        *rad = 0.5 * c->s / zc;
        return 1;
    }
    }
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double a[3])
{
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    a[0] /= n;
    a[1] /= n;
    a[2] /= n;
}

/* The options this packing can be drawn with. */
static fs_status check_options(const fs_rn_packing *p, const fs_rn_options *o, fs_error *e)
{
    if (o->width < 16 || o->width > 32768)
        return fs_fail(e, FS_EINVAL, "--width must be in 16..32768, got %d", o->width);
    if (p->D == 2 && o->view != FS_RN_SIDE)
        return fs_fail(e, FS_EINVAL, "--view: a 2D packing can only be drawn with --view side");
    if (o->slab && !(o->slab1 > o->slab0))
        return fs_fail(e, FS_EINVAL, "--slab Z0:Z1 needs Z0 < Z1, got %g:%g", o->slab0, o->slab1);
    if (o->zrange && !(o->zhi > o->zlo))
        return fs_fail(e, FS_EINVAL, "--zrange LO:HI needs LO < HI, got %g:%g", o->zlo, o->zhi);
    if (!(o->scale_bar >= 0 && o->scale_bar <= 1e9))
        return fs_fail(e, FS_EINVAL, "--scale-bar must be 0 (none) or a length in (0, 1e9] d");
    if (o->scale_bar > 0 && o->view == FS_RN_PERSPECTIVE)
        return fs_fail(e, FS_EINVAL,
                       "--scale-bar: a perspective view has no single scale; use --view side "
                       "or top");
    /* a column that the colouring needs and the file lacks is this file's
     * fault, whatever the other options are */
    if (o->color == FS_RN_CLUSTER && (!p->prop || strcmp(p->prop_name, "cluster")))
        return fs_fail(e, FS_EINVAL,
                       "--color cluster: %s has no per-particle integer column 'cluster' "
                       "(its Properties are %s; expected one like "
                       "species:S:1:pos:R:3:cluster:I:1)",
                       p->name[0] ? p->name : "the packing",
                       p->properties[0] ? p->properties : "not given");
    if (o->color == FS_RN_FRAGMENT && !p->prop && (o->ell > 0 ? o->ell : p->ell) < 1)
        return fs_fail(e, FS_EINVAL,
                       "--color fragment: %s has no per-particle integer column 'fragment' "
                       "(its Properties are %s) and tells no ell (no ell= in its comment "
                       "line, no params beside it) to cut its fragments again; give --ell",
                       p->name[0] ? p->name : "the packing",
                       p->properties[0] ? p->properties : "not given");
    return FS_OK;
}

/* Side or top view, orthographic: the cell's width across width pixels,
 * unless its other extent would then be more than maxh pixels. */
static void camera_flat(struct camera *c, int width, int maxh, double lx, double ly, double zmax)
{
    double vext = c->view == FS_RN_SIDE ? zmax : ly;
    c->s = (double)width / lx;
    if (vext * c->s > maxh)
        c->s = maxh / vext;
    c->u0 = 0;
    c->v1 = vext;
    c->w = (int)ceil(lx * c->s - 1e-9);
    c->h = (int)ceil(vext * c->s - 1e-9);
}

/* Perspective view of the box [0,Lx]x[0,Ly]x[0,zmax] from in front (-y), to the
 * left (-x) and above, looking at its centre; the projected corners of the box
 * fit into width pixels (and maxh pixels high). */
static void camera_perspective(struct camera *c, int width, int maxh, double lx, double ly,
                               double zmax)
{
    double ctr[3] = {lx / 2, ly / 2, zmax / 2};
    double rad = sqrt(lx * lx + ly * ly + zmax * zmax) / 2;
    double az = 30 * 3.14159265358979323846 / 180, el = 25 * 3.14159265358979323846 / 180;
    double dvec[3] = {-sin(az) * cos(el), -cos(az) * cos(el), sin(el)};
    double dist = 3.0 * rad;
    for (int k = 0; k < 3; k++) {
        c->cam[k] = ctr[k] + dist * dvec[k];
        c->fw[k] = -dvec[k];
    }
    double zup[3] = {0, 0, 1};
    cross(c->fw, zup, c->rt);
    normalize(c->rt);
    cross(c->rt, c->fw, c->up);
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY;
    c->s = 1;
    c->u0 = 0;
    c->v1 = 0;
    for (int k = 0; k < 8; k++) {
        double px, py, d, r;
        project(c, (k & 1) ? lx : 0, (k & 2) ? ly : 0, (k & 4) ? zmax : 0, &px, &py, &d, &r);
        /* with s = 1, u0 = v1 = 0: px = u, py = -v */
        umin = fmin(umin, px);
        umax = fmax(umax, px);
        vmin = fmin(vmin, -py);
        vmax = fmax(vmax, -py);
    }
    double pad = 0.03 * (umax - umin);
    umin -= pad;
    umax += pad;
    vmin -= pad;
    vmax += pad;
    c->s = width / (umax - umin);
    if ((vmax - vmin) * c->s > maxh)
        c->s = maxh / (vmax - vmin);
    c->u0 = umin;
    c->v1 = vmax;
    c->w = (int)ceil((umax - umin) * c->s);
    c->h = (int)ceil((vmax - vmin) * c->s);
}

/* How particles are shaded: the light L and the half vector H (camera
 * coordinates: x right, y up, z toward the viewer); squares: 2D lattice sites. */
struct shading {
    double L[3], H[3];
    int squares;
    double flat; /* the shade of a sphere too small to show its shading */
};

/* The shade of pixel offset (dx, dy) (in particle radii) from the centre of a
 * particle at depth depth, and its depth there; 0: the pixel is outside it. */
static int shade_at(const struct shading *sh, double dx, double dy, double depth, double *shade,
                    double *d)
{
    if (sh->squares) {
        if (fabs(dx) > 1 || fabs(dy) > 1)
            return 0;
        /* a faint bevel so that neighbouring sites stay visible */
        double m = fmax(fabs(dx), fabs(dy));
        *shade = m > 0.8 ? 0.78 : 1.0;
        *d = depth;
        return 1;
    }
    double q = dx * dx + dy * dy;
    if (q > 1)
        return 0;
    double nz = sqrt(1 - q);
    double diff = dx * sh->L[0] + dy * sh->L[1] + nz * sh->L[2];
    double spec = dx * sh->H[0] + dy * sh->H[1] + nz * sh->H[2];
    *shade = 0.28 + 0.72 * (diff > 0 ? diff : 0);
    if (spec > 0)
        *shade += 0.25 * pow(spec, 24);
    *d = depth - 0.5 * nz; /* world radius 1/2 */
    return 1;
}

/* One particle seen at pixel (px, py), depth depth, pixel radius r, in colour
 * col: the pixels it covers where it is nearer than the depth buffer zb. */
static void draw_particle(fs_rn_image *img, float *zb, const struct shading *sh, double px,
                          double py, double depth, double r, const double col[3])
{
    int x0 = (int)floor(px - r), x1 = (int)ceil(px + r), y0 = (int)floor(py - r),
        y1 = (int)ceil(py + r);
    /* Below 1.5 pixels a sphere is one or a few pixels: sampling its disk and
     * shading there would alias, on a regular packing, into a moire of false
     * large spheres (and of gaps where pixel centres fall between disks); it
     * is drawn as its square of pixels, in one shade. */
    const int flat = !sh->squares && r < 1.5;
    if (x0 < 0)
        x0 = 0;
    if (y0 < 0)
        y0 = 0;
    if (x1 > img->w - 1)
        x1 = img->w - 1;
    if (y1 > img->h - 1)
        y1 = img->h - 1;
    for (int yy = y0; yy <= y1; yy++)
        for (int xx = x0; xx <= x1; xx++) {
            double dx = (xx + 0.5 - px) / r, dy = (py - (yy + 0.5)) / r;
            double shade, d;
            if (flat) {
                if (fabs(dx) > 1 || fabs(dy) > 1)
                    continue;
                shade = sh->flat;
                d = depth - 0.5;
            } else if (!shade_at(sh, dx, dy, depth, &shade, &d)) {
                continue;
            }
            size_t pix = (size_t)yy * (size_t)img->w + (size_t)xx;
            if (!(d < zb[pix]))
                continue;
            zb[pix] = (float)d;
            for (int k = 0; k < 3; k++) {
                double v = col[k] * shade;
                if (v > 1)
                    v = 1;
                img->rgb[3 * pix + (size_t)k] = (unsigned char)(v * 255 + 0.5);
            }
        }
}

/* All particles (of the slab, if one is asked for) into the image, nearest in
 * front; ids: fragment ids when colouring by fragment without a property;
 * heights coloured over [zlo, zhi].  Returns the number of particles drawn. */
static size_t draw_packing(const fs_rn_packing *p, const fs_rn_options *o, const struct camera *c,
                           double zlo, double zhi, const int64_t *ids, fs_rn_image *img, float *zb)
{
    size_t drawn = 0;
    /* Light from the upper left, in front. */
    struct shading sh = {.L = {-0.45, 0.6, 0.66}, .squares = p->lattice && p->D == 2};
    normalize(sh.L);
    sh.H[0] = sh.L[0];
    sh.H[1] = sh.L[1];
    sh.H[2] = sh.L[2] + 1;
    normalize(sh.H);
    double d0;
    shade_at(&sh, 0, 0, 0, &sh.flat, &d0); /* the shade at the centre */
    for (size_t i = 0; i < p->n; i++) {
        if (o->slab) {
            double dc = o->view == FS_RN_TOP ? p->z[i] : p->y[i];
            if (dc < o->slab0 || dc > o->slab1)
                continue;
        }
        double px, py, depth, r;
        if (!project(c, p->x[i], p->y[i], p->z[i], &px, &py, &depth, &r))
            continue;
        /* Below half a pixel a particle could miss every pixel centre: give
         * it at least the pixel it falls in, so thin structures stay visible. */
        if (r < 0.5)
            r = 0.5;
        double col[3];
        if (o->color != FS_RN_HEIGHT)
            id_color(p->prop ? p->prop[i] : ids[i], col);
        else
            ramp((p->z[i] - zlo) / (zhi - zlo), col);
        draw_particle(img, zb, &sh, px, py, depth, r, col);
        drawn++;
    }
    return drawn;
}

/* The top of a packing: the highest particle's top (at least 1/2). */
static double packing_top(const fs_rn_packing *p)
{
    double top = 0.5;
    for (size_t i = 0; i < p->n; i++)
        if (p->z[i] + 0.5 > top)
            top = p->z[i] + 0.5;
    return top;
}

void fs_rn_caption(const fs_rn_packing *p, const char *tmpl, char *out, size_t n)
{
    size_t used = 0;
    out[0] = '\0';
    for (const char *s = tmpl; *s && used + 1 < n;) {
        char val[320];
        const char *key = NULL;
        static const char *const keys[] = {"{model}", "{ell}", "{t}", "{file}"};
        for (size_t k = 0; k < 4 && !key; k++)
            if (!strncmp(s, keys[k], strlen(keys[k])))
                key = keys[k];
        if (!key) {
            out[used++] = *s++;
            out[used] = '\0';
            continue;
        }
        s += strlen(key);
        if (key[1] == 'm')
            snprintf(val, sizeof val, "%s", p->model[0] ? p->model : "?");
        else if (key[1] == 'e' && p->ell > 0)
            snprintf(val, sizeof val, "%lld", (long long)p->ell);
        else if (key[1] == 't' && p->cycle >= 0)
            snprintf(val, sizeof val, "%lld", (long long)p->cycle);
        else if (key[1] == 'f')
            snprintf(val, sizeof val, "%s", p->name);
        else
            snprintf(val, sizeof val, "?");
        int w = snprintf(out + used, n - used, "%s", val);
        used = w < 0 ? used : (size_t)w >= n - used ? n - 1 : used + (size_t)w;
    }
}

/* The caption and scale bar in a white strip below the picture: text at
 * magnification k = 1 + width / 300, the bar 2k pixels thick in black with
 * its length ("32 d") to its right. */
static fs_status decorate(const fs_rn_packing *p, const fs_rn_options *o, fs_rn_image *img,
                          fs_error *e)
{
    img->picture_h = img->h;
    if (!o->caption && !(o->scale_bar > 0))
        return FS_OK;
    const int k = 1 + img->w / 300, pad = 3 * k, th = fs_rn_text_height(k);
    /* the length in pixels as a double until it is known to fit in an int */
    const double barpx = o->scale_bar > 0 ? round(o->scale_bar * img->scale) : 0;
    char label[64];
    snprintf(label, sizeof label, "%g d", o->scale_bar);
    if (o->scale_bar > 0 && (barpx < 1 || barpx + pad > img->w))
        return fs_fail(e, FS_EINVAL,
                       "--scale-bar %g: %.0f pixels at this scale (%.3g pixels per d); it must "
                       "fit in the picture's %d pixels",
                       o->scale_bar, barpx, img->scale, img->w);
    const int bar = (int)barpx;
    int h = img->h + pad + (o->caption ? th + pad : 0) + (bar ? th + pad : 0);
    unsigned char *rgb = realloc(img->rgb, (size_t)img->w * (size_t)h * 3);
    if (!rgb)
        return fs_fail(e, FS_ENOMEM, "out of memory for a %dx%d image", img->w, h);
    img->rgb = rgb;
    memset(rgb + (size_t)img->w * (size_t)img->h * 3, 255,
           (size_t)img->w * (size_t)(h - img->h) * 3);
    int y = img->h + pad;
    img->h = h;
    static const unsigned char black[3] = {0, 0, 0};
    if (o->caption) {
        char text[1024];
        fs_rn_caption(p, o->caption, text, sizeof text);
        fs_rn_text(img, pad, y, k, text, black);
        y += th + pad;
    }
    if (bar) {
        for (int yy = y + th / 2 - k; yy < y + th / 2 + k; yy++)
            memset(img->rgb + 3 * ((size_t)yy * (size_t)img->w + (size_t)pad), 0, 3 * (size_t)bar);
        fs_rn_text(img, pad + bar + 2 * k, y, k, label, black);
    }
    return FS_OK;
}

/* The camera of a packing whose frame reaches up to top. */
static void camera_for(const fs_rn_packing *p, const fs_rn_options *o, double top, struct camera *c)
{
    int maxh = o->max_height > 0 ? o->max_height : 8192;
    memset(c, 0, sizeof *c);
    c->view = o->view;
    double lx = p->Lx > 0 ? p->Lx : 1, ly = p->Ly > 0 ? p->Ly : 1;
    if (o->view == FS_RN_SIDE || o->view == FS_RN_TOP)
        camera_flat(c, o->width, maxh, lx, ly, top);
    else
        camera_perspective(c, o->width, maxh, lx, ly, top);
    if (c->w < 1)
        c->w = 1;
    if (c->h < 1)
        c->h = 1;
}

fs_status fs_rn_render(const fs_rn_packing *p, const fs_rn_options *o, fs_rn_image *img,
                       fs_error *e)
{
    memset(img, 0, sizeof *img);
    fs_status st = check_options(p, o, e);
    if (st)
        return st;
    const double top = packing_top(p);
    struct camera c;
    camera_for(p, o, o->frame_top > top ? o->frame_top : top, &c);
    img->w = c.w;
    img->h = c.h;
    img->scale = o->view == FS_RN_PERSPECTIVE ? 0 : c.s;
    size_t npix = (size_t)c.w * (size_t)c.h;
    img->rgb = malloc(npix * 3);
    float *zb = malloc(npix * sizeof *zb);
    int64_t *ids = NULL;
    if (o->color == FS_RN_FRAGMENT && !p->prop)
        ids = malloc((p->n + 1) * sizeof *ids);
    if (!img->rgb || !zb || (o->color == FS_RN_FRAGMENT && !p->prop && !ids)) {
        free(zb);
        free(ids);
        fs_rn_image_free(img);
        return fs_fail(e, FS_ENOMEM, "out of memory for a %dx%d image", c.w, c.h);
    }
    if (ids && (st = fs_rn_fragments(p, o->ell > 0 ? o->ell : p->ell, ids, e))) {
        free(zb);
        free(ids);
        fs_rn_image_free(img);
        return st;
    }
    memset(img->rgb, 255, npix * 3);
    for (size_t i = 0; i < npix; i++)
        zb[i] = INFINITY;
    img->drawn = draw_packing(p, o, &c, o->zrange ? o->zlo : 0, o->zrange ? o->zhi : top, ids, img,
                              zb);
    free(zb);
    free(ids);
    if ((st = decorate(p, o, img, e)))
        fs_rn_image_free(img);
    return st;
}

fs_status fs_rn_render_panels(const fs_rn_packing *p, size_t n, const fs_rn_options *o, int cols,
                              fs_rn_image *img, fs_error *e)
{
    memset(img, 0, sizeof *img);
    if (n == 0)
        return fs_fail(e, FS_EINVAL, "panels: no packing to draw");
    if (cols < 0)
        return fs_fail(e, FS_EINVAL, "--columns must be >= 1, got %d", cols);
    size_t nc = cols == 0 || (size_t)cols > n ? n : (size_t)cols, nr = (n + nc - 1) / nc;
    fs_rn_options po = *o;
    for (size_t i = 0; i < n; i++)
        po.frame_top = fmax(po.frame_top, packing_top(&p[i]));
    if (!o->zrange) {
        po.zrange = 1;
        po.zlo = 0;
        po.zhi = po.frame_top;
    }
    fs_rn_image *part = calloc(n, sizeof *part);
    if (!part)
        return fs_fail(e, FS_ENOMEM, "out of memory for %zu panels", n);
    fs_status st = FS_OK;
    int cw = 0, ch = 0;
    for (size_t i = 0; i < n && !st; i++) {
        if ((st = fs_rn_render(&p[i], &po, &part[i], e)))
            break;
        cw = part[i].w > cw ? part[i].w : cw;
        ch = part[i].h > ch ? part[i].h : ch;
    }
    const int gap = 8;
    if (!st) {
        img->w = (int)nc * cw + ((int)nc - 1) * gap;
        img->h = (int)nr * ch + ((int)nr - 1) * gap;
        img->scale = part[0].scale;
        img->picture_h = part[0].picture_h;
        img->rgb = malloc((size_t)img->w * (size_t)img->h * 3);
        if (!img->rgb)
            st = fs_fail(e, FS_ENOMEM, "out of memory for a %dx%d image", img->w, img->h);
    }
    if (!st) {
        memset(img->rgb, 255, (size_t)img->w * (size_t)img->h * 3);
        for (size_t i = 0; i < n; i++) {
            int x0 = (int)(i % nc) * (cw + gap), y0 = (int)(i / nc) * (ch + gap);
            for (int y = 0; y < part[i].h; y++)
                memcpy(img->rgb + 3 * ((size_t)(y0 + y) * (size_t)img->w + (size_t)x0),
                       part[i].rgb + 3 * (size_t)y * (size_t)part[i].w, 3 * (size_t)part[i].w);
            img->drawn += part[i].drawn;
        }
    }
    for (size_t i = 0; i < n; i++)
        fs_rn_image_free(&part[i]);
    free(part);
    if (st)
        fs_rn_image_free(img);
    return st;
}

fs_status fs_rn_write_png(const fs_rn_image *img, const char *path, fs_error *e)
{
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = (png_uint_32)img->w;
    pi.height = (png_uint_32)img->h;
    pi.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&pi, path, 0, img->rgb, 0, NULL)) {
        fs_status st = fs_fail(e, FS_EIO, "cannot write %s: %s", path, pi.message);
        png_image_free(&pi);
        return st;
    }
    return FS_OK;
}

fs_status fs_rn_render_file(const char *xyz, const char *png, const fs_rn_options *o, fs_error *e)
{
    fs_rn_packing p;
    fs_status st = fs_rn_read_xyz(xyz, &p, e);
    if (st)
        return st;
    fs_rn_image img;
    st = fs_rn_render(&p, o, &img, e);
    fs_rn_packing_free(&p);
    if (st)
        return st;
    st = fs_rn_write_png(&img, png, e);
    fs_rn_image_free(&img);
    return st;
}
