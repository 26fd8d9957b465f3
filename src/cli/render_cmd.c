/* render_cmd.c: `fragsed render PACKING --out FILE.png`, the front end of
 * render.c: options, timing, error messages and exit status (2: bad input). */
#include "cli.h"
#include "analysis/render.h"
#include "internal.h"
#include "options.h"
#include "parse.h"

#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fs_cmd_render(int argc, char **argv);

/* The enum options store an int: the index of the word. */
_Static_assert(sizeof(fs_rn_color) == sizeof(int) && sizeof(fs_rn_view) == sizeof(int),
               "fs_rn_color and fs_rn_view are stored as int");
static const char *const colors[] = {"height", "fragment", NULL};        /* fs_rn_color order */
static const char *const views[] = {"side", "top", "perspective", NULL}; /* fs_rn_view order */

static fs_status set_slab(void *base, const char *v, const char *what, fs_error *e)
{
    fs_rn_options *o = base;
    const char *colon = strchr(v, ':');
    char z0s[128];
    double z0, z1;
    if (!colon || (size_t)(colon - v) >= sizeof z0s)
        return fs_fail(e, FS_EINVAL, "%s: expected Z0:Z1 with Z0 < Z1, got '%s'", what, v);
    memcpy(z0s, v, (size_t)(colon - v));
    z0s[colon - v] = 0;
    if (fs_parse_f64(z0s, -DBL_MAX, DBL_MAX, what, &z0, NULL) ||
        fs_parse_f64(colon + 1, -DBL_MAX, DBL_MAX, what, &z1, NULL) || !(z1 > z0))
        return fs_fail(e, FS_EINVAL, "%s: expected Z0:Z1 with Z0 < Z1, got '%s'", what, v);
    o->slab = 1;
    o->slab0 = z0;
    o->slab1 = z1;
    return FS_OK;
}

#define RO(f) offsetof(fs_rn_options, f)
static const fs_opt rn_table[] = {
    {.name = "color",
     .kind = FS_OPT_ENUM,
     .offset = RO(color),
     .words = colors,
     .metavar = "C",
     .help = "colour by height or by fragment: the per-particle\n"
             "column fragment/cluster/frag when the file has one,\n"
             "else the fragments the knife mesh of period ell (--ell,\n"
             "or ell= in the file) would cut"},
    {.name = "view",
     .kind = FS_OPT_ENUM,
     .offset = RO(view),
     .words = views,
     .metavar = "V",
     .help = "side: looking along +y; top: looking down;\n"
             "perspective: from the front, left and above\n"
             "(top and perspective need a 3D packing)"},
    {.name = "slab",
     .kind = FS_OPT_FUNC,
     .set = set_slab,
     .metavar = "Z0:Z1",
     .def = "all",
     .allowed = "Z0 < Z1",
     .help = "keep particles whose depth coordinate lies in [Z0, Z1]:\n"
             "y for side and perspective, z for top"},
    {.name = "width",
     .kind = FS_OPT_INT,
     .offset = RO(width),
     .lo = 16,
     .hi = 32768,
     .metavar = "W",
     .help = "image width in pixels"},
    {.name = "max-height",
     .kind = FS_OPT_INT,
     .offset = RO(max_height),
     .lo = 16,
     .hi = 65536,
     .metavar = "H",
     .help = "cap on the height; the scale shrinks to fit"},
    {.name = "ell",
     .kind = FS_OPT_I64,
     .offset = RO(ell),
     .lo = 1,
     .hi = 1000000000000000,
     .def = "ell= in the file",
     .allowed = "integer >= 1",
     .metavar = "L",
     .help = "knife period for --color fragment"},
};
#define RN_NOPTS (sizeof rn_table / sizeof rn_table[0])

/* The option of the command itself. */
struct rn_cmd {
    const char *out;
};
static const fs_opt cmd_table[] = {
    {.name = "out",
     .kind = FS_OPT_STR,
     .offset = offsetof(struct rn_cmd, out),
     .metavar = "FILE.png",
     .help = "output image (required)"},
};

size_t fs_render_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.opt = cmd_table, .n = 1};
    t[1] = (fs_opt_table){.opt = rn_table, .n = RN_NOPTS};
    return 2;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: fragsed render PACKING.xyz --out FILE.png [options]\n"
               "\n"
               "Draw a packing (extended XYZ as written by fragsed run) as a shaded image:\n"
               "spheres (3D), disks (2D off-lattice), squares (2D lattice sites).\n"
               "\n"
               "options:\n");
    fs_rn_options d;
    fs_rn_options_default(&d);
    fs_opt_table t[2] = {{.opt = cmd_table, .n = 1}, {.opt = rn_table, .n = RN_NOPTS, .base = &d}};
    fs_opt_help_all(f, t, 2);
}

/* Read the command line into o, *in and *out.  -1: go on; else the exit
 * status (help printed, or the message). */
static int parse_args(int argc, char **argv, fs_rn_options *o, const char **in, const char **out)
{
    struct rn_cmd c = {NULL};
    const char *pos[2] = {NULL, NULL};
    fs_opt_table t[2] = {{.opt = cmd_table, .n = 1, .base = &c},
                         {.opt = rn_table, .n = RN_NOPTS, .base = o}};
    fs_opt_args a = {.tables = t, .ntables = 2, .pos = pos, .maxpos = 2};
    int rc = fs_cli_parse(&a, argc, argv, "render", usage);
    if (rc >= 0)
        return rc;
    if (a.npos > 1) {
        fprintf(stderr, "fragsed render: one PACKING only (got '%s' and '%s')\n", pos[0], pos[1]);
        return 2;
    }
    if (!pos[0] || !c.out) {
        fprintf(stderr, "fragsed render: usage: fragsed render PACKING.xyz --out FILE.png "
                        "[options]\n");
        return 2;
    }
    *in = pos[0];
    *out = c.out;
    return -1;
}

int fs_cmd_render(int argc, char **argv)
{
    fs_rn_options o;
    fs_rn_options_default(&o);
    const char *in = NULL, *out = NULL;
    int code = parse_args(argc, argv, &o, &in, &out);
    if (code >= 0)
        return code;
    double t0 = fs_now();
    fs_error e;
    fs_rn_packing p;
    fs_status st = fs_rn_read_xyz(in, &p, &e);
    if (st) {
        fprintf(stderr, "fragsed render: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    double t1 = fs_now(), tread = t1 - t0;
    fs_rn_image img;
    st = fs_rn_render(&p, &o, &img, &e);
    size_t n = p.n;
    fs_rn_packing_free(&p);
    if (st == FS_OK) {
        st = fs_rn_write_png(&img, out, &e);
        int w = img.w, h = img.h;
        fs_rn_image_free(&img);
        if (st == FS_OK) {
            double tall = fs_now() - t1;
            printf("fragsed render: wrote %s (%dx%d pixels, %zu particles; read %.2f s, "
                   "render+write %.2f s)\n",
                   out, w, h, n, tread, tall);
            return 0;
        }
    }
    fprintf(stderr, "fragsed render: %s\n", e.msg);
    return fs_cli_exit_code(st);
}
