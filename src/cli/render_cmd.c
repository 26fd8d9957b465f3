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

#define FS_RN_CAPTION_AUTO "{model}, ell = {ell}, t = {t}"
#define MAX_PANELS 64

/* The enum options store an int: the index of the word. */
_Static_assert(sizeof(fs_rn_color) == sizeof(int) && sizeof(fs_rn_view) == sizeof(int),
               "fs_rn_color and fs_rn_view are stored as int");
static const char *const colors[] = {"height", "fragment", "cluster", NULL}; /* fs_rn_color order */
static const char *const views[] = {"side", "top", "perspective", NULL};     /* fs_rn_view order */

/* A range A:B with A < B (the names say which, as in Z0:Z1). */
static fs_status read_range(const char *v, const char *what, const char *names, double *a,
                            double *b, fs_error *e)
{
    const char *colon = strchr(v, ':');
    char z0s[128];
    if (!colon || (size_t)(colon - v) >= sizeof z0s)
        return fs_fail(e, FS_EINVAL, "%s: expected %s with %s, got '%s'", what, names,
                       names[0] == 'Z' ? "Z0 < Z1" : "LO < HI", v);
    memcpy(z0s, v, (size_t)(colon - v));
    z0s[colon - v] = 0;
    if (fs_parse_f64(z0s, -DBL_MAX, DBL_MAX, what, a, NULL) ||
        fs_parse_f64(colon + 1, -DBL_MAX, DBL_MAX, what, b, NULL) || !(*b > *a))
        return fs_fail(e, FS_EINVAL, "%s: expected %s with %s, got '%s'", what, names,
                       names[0] == 'Z' ? "Z0 < Z1" : "LO < HI", v);
    return FS_OK;
}

static fs_status set_slab(void *base, const char *v, const char *what, fs_error *e)
{
    fs_rn_options *o = base;
    fs_status st = read_range(v, what, "Z0:Z1", &o->slab0, &o->slab1, e);
    o->slab = st == FS_OK;
    return st;
}

static fs_status set_zrange(void *base, const char *v, const char *what, fs_error *e)
{
    fs_rn_options *o = base;
    fs_status st = read_range(v, what, "LO:HI", &o->zlo, &o->zhi, e);
    o->zrange = st == FS_OK;
    return st;
}

/* --caption: auto (the packing's model, ell and t), none, or a text. */
static fs_status set_caption(void *base, const char *v, const char *what, fs_error *e)
{
    fs_rn_options *o = base;
    if (!*v || strchr(v, '\n'))
        return fs_fail(e, FS_EINVAL, "%s: expected auto, none or a one-line text, got '%s'", what,
                       v);
    o->caption = !strcmp(v, "none") ? NULL : !strcmp(v, "auto") ? FS_RN_CAPTION_AUTO : v;
    return FS_OK;
}

#define RO(f) offsetof(fs_rn_options, f)
static const fs_opt rn_table[] = {
    {.name = "color",
     .kind = FS_OPT_ENUM,
     .offset = RO(color),
     .words = colors,
     .metavar = "C",
     .help = "colour by height, by fragment: the per-particle\n"
             "integer column fragment (or frag) when the file has one,\n"
             "else the fragments the knife mesh of period ell (--ell,\n"
             "or ell= in the file) would cut; or by cluster: the\n"
             "column cluster, which the file must have"},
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
     .help = "width of the picture (of each panel) in pixels"},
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
    {.name = "zrange",
     .kind = FS_OPT_FUNC,
     .set = set_zrange,
     .metavar = "LO:HI",
     .def = "0:top (panels: 0:the highest top)",
     .allowed = "LO < HI",
     .help = "heights (d) that the colour ramp spans, the same\n"
             "in every panel"},
    {.name = "scale-bar",
     .kind = FS_OPT_F64,
     .offset = RO(scale_bar),
     .flo = 0,
     .fhi = 1e9,
     .def = "0",
     .metavar = "D",
     .help = "draw a bar D particle diameters long below each\n"
             "picture; 0: none (side and top views)"},
    {.name = "caption",
     .kind = FS_OPT_FUNC,
     .set = set_caption,
     .metavar = "TEXT",
     .def = "none",
     .allowed = "auto, none, or a text",
     .help = "text below each picture; {model}, {ell}, {t}, {file}\n"
             "stand for the packing's (comment line, else the params\n"
             "beside it); auto: '" FS_RN_CAPTION_AUTO "'"},
};
#define RN_NOPTS (sizeof rn_table / sizeof rn_table[0])

/* The options of the command itself. */
struct rn_cmd {
    const char *out;
    int columns;
};
static const fs_opt cmd_table[] = {
    {.name = "out",
     .kind = FS_OPT_STR,
     .offset = offsetof(struct rn_cmd, out),
     .metavar = "FILE.png",
     .help = "output image (required; missing parent directories\n"
             "are made)"},
    {.name = "columns",
     .kind = FS_OPT_INT,
     .offset = offsetof(struct rn_cmd, columns),
     .lo = 0,
     .hi = MAX_PANELS,
     .def = "0",
     .metavar = "C",
     .help = "with several packings: panels per row; 0: all in one row"},
};
#define CMD_NOPTS (sizeof cmd_table / sizeof cmd_table[0])

size_t fs_render_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.opt = cmd_table, .n = CMD_NOPTS};
    t[1] = (fs_opt_table){.opt = rn_table, .n = RN_NOPTS};
    return 2;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: fragsed render PACKING.xyz... --out FILE.png [options]\n"
               "\n"
               "Draw a packing (extended XYZ as written by fragsed run) as a shaded image:\n"
               "spheres (3D), disks (2D off-lattice), squares (2D lattice sites).  Several\n"
               "packings (e.g. the snapshots packing-T.xyz of one run) become panels side by\n"
               "side in one image, on one frame and one height scale.\n"
               "\n"
               "options:\n");
    fs_rn_options d;
    fs_rn_options_default(&d);
    struct rn_cmd c = {NULL, 0};
    fs_opt_table t[2] = {{.opt = cmd_table, .n = CMD_NOPTS, .base = &c},
                         {.opt = rn_table, .n = RN_NOPTS, .base = &d}};
    fs_opt_help_all(f, t, 2);
}

/* Read the command line into o, c and the inputs in[0 .. *nin).  -1: go on;
 * else the exit status (help printed, or the message). */
static int parse_args(int argc, char **argv, fs_rn_options *o, struct rn_cmd *c, const char **in,
                      size_t *nin)
{
    fs_opt_table t[2] = {{.opt = cmd_table, .n = CMD_NOPTS, .base = c},
                         {.opt = rn_table, .n = RN_NOPTS, .base = o}};
    fs_opt_args a = {.tables = t, .ntables = 2, .pos = in, .maxpos = MAX_PANELS};
    int rc = fs_cli_parse(&a, argc, argv, "render", usage);
    if (rc >= 0)
        return rc;
    const char *why = !a.npos   ? "no packing given: name one or more PACKING.xyz files"
                      : !c->out ? "--out FILE.png is required (the image to write)"
                                : NULL;
    if (why) {
        fprintf(stderr,
                "fragsed render: %s (usage: fragsed render PACKING.xyz... --out FILE.png "
                "[options])\n",
                why);
        return 2;
    }
    *nin = a.npos;
    return -1;
}

/* The column that the colouring reads from the files. */
static const char *column_of(fs_rn_color c)
{
    return c == FS_RN_FRAGMENT ? "fragment" : c == FS_RN_CLUSTER ? "cluster" : NULL;
}

/* The missing directories above --out, made as run and deposit make theirs
 * (fs_mkdirs); dir[FS_PATH_MAX]: the parent ("" for none), top[FS_PATH_MAX]:
 * the highest directory made ("" for none), to remove if the write fails. */
static fs_status make_parents(const char *out, char *dir, char *top, fs_error *e)
{
    dir[0] = top[0] = '\0';
    if (strlen(out) >= FS_PATH_MAX)
        return fs_fail(e, FS_EINVAL, "--out must be a path of at most %d characters",
                       FS_PATH_MAX - 1);
    strcpy(dir, out);
    char *slash = strrchr(dir, '/');
    if (!slash || slash == dir) {
        dir[0] = '\0';
        return FS_OK;
    }
    *slash = '\0';
    fs_error sub;
    fs_status st = fs_mkdirs(dir, top, FS_PATH_MAX, &sub);
    return st ? fs_fail(e, st, "--%s", sub.msg) : FS_OK;
}

/* Render the packings p[0 .. n) and write the PNG; prints the result line. */
static fs_status render_write(const fs_rn_packing *p, size_t n, const fs_rn_options *o,
                              const struct rn_cmd *c, double tread, fs_error *e)
{
    double t1 = fs_now();
    fs_rn_image img;
    fs_status st = n == 1 ? fs_rn_render(p, o, &img, e)
                          : fs_rn_render_panels(p, n, o, c->columns, &img, e);
    if (st)
        return st;
    char dir[FS_PATH_MAX], top[FS_PATH_MAX];
    st = make_parents(c->out, dir, top, e);
    if (!st && (st = fs_rn_write_png(&img, c->out, e)))
        fs_rmdirs(dir, top);
    if (!st) {
        size_t total = 0;
        for (size_t i = 0; i < n; i++)
            total += p[i].n;
        char panels[32] = "";
        if (n > 1)
            snprintf(panels, sizeof panels, "%zu panels, ", n);
        char of[64] = "";
        if (img.drawn != total)
            snprintf(of, sizeof of, " of %zu", total);
        printf("fragsed render: wrote %s (%dx%d pixels, %s%zu particles drawn%s; read %.2f s, "
               "render+write %.2f s)\n",
               c->out, img.w, img.h, panels, img.drawn, of, tread, fs_now() - t1);
    }
    fs_rn_image_free(&img);
    return st;
}

int fs_cmd_render(int argc, char **argv)
{
    fs_rn_options o;
    fs_rn_options_default(&o);
    struct rn_cmd c = {NULL, 0};
    const char *in[MAX_PANELS];
    size_t n = 0;
    int code = parse_args(argc, argv, &o, &c, in, &n);
    if (code >= 0)
        return code;
    double t0 = fs_now();
    fs_error e;
    fs_rn_packing *p = calloc(n, sizeof *p);
    fs_status st = p ? FS_OK : fs_fail(&e, FS_ENOMEM, "out of memory");
    size_t nread = 0;
    for (; !st && nread < n; nread++)
        if ((st = fs_rn_read_xyz_column(in[nread], column_of(o.color), &p[nread], &e)))
            break;
    if (!st)
        st = render_write(p, n, &o, &c, fs_now() - t0, &e);
    for (size_t i = 0; p && i < nread; i++)
        fs_rn_packing_free(&p[i]);
    free(p);
    if (st) {
        fprintf(stderr, "fragsed render: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    return 0;
}
