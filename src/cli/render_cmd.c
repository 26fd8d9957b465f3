/* render_cmd.c: `fragsed render PACKING --out FILE.png`, the front end of
 * render.c: options, timing, error messages and exit status (2: bad input). */
#include "cli.h"
#include "analysis/render.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int fs_cmd_render(int argc, char **argv);

static void usage(FILE *f)
{
    fprintf(f,
            "usage: fragsed render PACKING.xyz --out FILE.png [options]\n"
            "\n"
            "Draw a packing (extended XYZ as written by fragsed run) as a shaded image:\n"
            "spheres (3D), disks (2D off-lattice), squares (2D lattice sites).\n"
            "\n"
            "options:\n"
            "  --out FILE.png                  output image (required)\n"
            "  --color height|fragment         colour by height (default) or by fragment: the\n"
            "                                  per-particle column fragment/cluster/frag when the\n"
            "                                  file has one, else the fragments the knife mesh of\n"
            "                                  period ell (--ell, or ell= in the file) would cut\n"
            "  --view side|top|perspective     side: looking along +y (default); top: looking\n"
            "                                  down; perspective: from the front, left and above\n"
            "                                  (top and perspective need a 3D packing)\n"
            "  --slab Z0:Z1                    keep particles whose depth coordinate lies in\n"
            "                                  [Z0, Z1]: y for side and perspective, z for top\n"
            "  --width W                       image width in pixels (default 800, 16..32768)\n"
            "  --max-height H                  cap on the height; the scale shrinks to fit\n"
            "                                  (default 8192, 16..65536)\n"
            "  --ell L                         knife period for --color fragment (integer >= 1)\n");
}

static int num(const char *opt, const char *s, double lo, double hi, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(x) || x < lo || x > hi || x != floor(x)) {
        fprintf(stderr, "fragsed render: %s: expected an integer in %g..%g, got '%s'\n", opt, lo, hi, s);
        return 0;
    }
    *v = x;
    return 1;
}

int fs_cmd_render(int argc, char **argv)
{
    fs_rn_options o;
    fs_rn_options_default(&o);
    const char *in = NULL, *out = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        }
        if (strncmp(a, "--", 2)) {
            if (in) {
                fprintf(stderr, "fragsed render: one PACKING only (got '%s' and '%s')\n", in, a);
                return 2;
            }
            in = a;
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "fragsed render: %s needs a value (see fragsed render --help)\n", a);
            return 2;
        }
        const char *v = argv[++i];
        double x;
        if (!strcmp(a, "--out"))
            out = v;
        else if (!strcmp(a, "--color")) {
            if (!strcmp(v, "height"))
                o.color = FS_RN_HEIGHT;
            else if (!strcmp(v, "fragment"))
                o.color = FS_RN_FRAGMENT;
            else {
                fprintf(stderr, "fragsed render: --color: expected height or fragment, got '%s'\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--view")) {
            if (!strcmp(v, "side"))
                o.view = FS_RN_SIDE;
            else if (!strcmp(v, "top"))
                o.view = FS_RN_TOP;
            else if (!strcmp(v, "perspective"))
                o.view = FS_RN_PERSPECTIVE;
            else {
                fprintf(stderr, "fragsed render: --view: expected side, top or perspective, got '%s'\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--slab")) {
            char *end;
            double z0 = strtod(v, &end), z1 = NAN;
            if (end != v && *end == ':') {
                char *e2;
                z1 = strtod(end + 1, &e2);
                if (e2 == end + 1 || *e2)
                    z1 = NAN;
            }
            if (!isfinite(z0) || !isfinite(z1) || !(z1 > z0)) {
                fprintf(stderr, "fragsed render: --slab: expected Z0:Z1 with Z0 < Z1, got '%s'\n", v);
                return 2;
            }
            o.slab = 1;
            o.slab0 = z0;
            o.slab1 = z1;
        } else if (!strcmp(a, "--width")) {
            if (!num(a, v, 16, 32768, &x))
                return 2;
            o.width = (int)x;
        } else if (!strcmp(a, "--max-height")) {
            if (!num(a, v, 16, 65536, &x))
                return 2;
            o.max_height = (int)x;
        } else if (!strcmp(a, "--ell")) {
            if (!num(a, v, 1, 1e15, &x))
                return 2;
            o.ell = (int64_t)x;
        } else {
            fprintf(stderr, "fragsed render: unknown option %s (see fragsed render --help)\n", a);
            return 2;
        }
    }
    if (!in || !out) {
        fprintf(stderr, "fragsed render: usage: fragsed render PACKING.xyz --out FILE.png [options]\n");
        return 2;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    fs_error e;
    fs_rn_packing p;
    fs_status st = fs_rn_read_xyz(in, &p, &e);
    if (st) {
        fprintf(stderr, "fragsed render: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double tread = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    fs_rn_image img;
    st = fs_rn_render(&p, &o, &img, &e);
    size_t n = p.n;
    fs_rn_packing_free(&p);
    if (st == FS_OK) {
        st = fs_rn_write_png(&img, out, &e);
        int w = img.w, h = img.h;
        fs_rn_image_free(&img);
        if (st == FS_OK) {
            clock_gettime(CLOCK_MONOTONIC, &t0);
            double tall = (double)(t0.tv_sec - t1.tv_sec) + 1e-9 * (double)(t0.tv_nsec - t1.tv_nsec);
            printf("fragsed render: wrote %s (%dx%d pixels, %zu particles; read %.2f s, render+write %.2f s)\n",
                   out, w, h, n, tread, tall);
            return 0;
        }
    }
    fprintf(stderr, "fragsed render: %s\n", e.msg);
    return fs_cli_exit_code(st);
}
