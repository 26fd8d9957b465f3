/* hopper_cmd.c: `fragsed hopper`, the front end of hopper.c: prints the Bond
 * number, the fragmentation length, the critical diameter and the predicted
 * relative filling height (MODEL.md §10) for one diameter or a range. */
#include "analysis/analysis.h"
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fs_cmd_hopper(int argc, char **argv);

static void usage(FILE *f)
{
    fprintf(f,
            "usage: fragsed hopper --hamaker A --density RHO --gap A0 --diameter D [options]\n"
            "\n"
            "Hopper prediction of MODEL.md §10 in SI units (g = %.2f m/s^2):\n"
            "  Bo = A/(2 pi rho g a^2) d^-2,  ell = d max(Bo,1),  d_c = sqrt(A/(2 pi rho g a^2)),\n"
            "  h_inf(d)/h_inf(d >= d_c) = (ell/d)^alpha = (d/d_c)^(-2 alpha) below d_c, 1 above.\n"
            "\n"
            "options:\n"
            "  --hamaker A         Hamaker constant in J (> 0, e.g. 1e-19)\n"
            "  --density RHO       particle density in kg/m^3 (> 0, e.g. 2200)\n"
            "  --gap A0            closest surface distance in m (> 0, e.g. 4e-10)\n"
            "  --diameter D        particle diameter in m (> 0), or D1:D2 (0 < D1 < D2) for a\n"
            "                      table over log-spaced diameters and a plot\n"
            "  --points N          number of diameters of a range (default 25, 2..100000)\n"
            "  --alpha ALPHA       filling-height exponent (default %.2f, the chapter's 3D\n"
            "                      off-lattice value; in [0, 3])\n"
            "  --report REPORT     take alpha from REPORT/summary.csv (fragsed analyze)\n"
            "  --model M           with --report: the model whose alpha to take\n"
            "  --out DIR           with a range: where hopper.csv/.dat/.gp/.png/.svg go\n"
            "                      (default ./hopper)\n",
            FS_HOP_G, FS_HOP_ALPHA_DEFAULT);
}

static int num(const char *opt, const char *s, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(x)) {
        fprintf(stderr, "fragsed hopper: %s: expected a number, got '%s'\n", opt, s);
        return 0;
    }
    *v = x;
    return 1;
}

int fs_cmd_hopper(int argc, char **argv)
{
    fs_hop_in in = {NAN, NAN, NAN, NAN, FS_HOP_ALPHA_DEFAULT};
    double d1 = NAN, d2 = NAN, points = 25;
    int range = 0, have_alpha = 0;
    const char *report = NULL, *model = NULL, *out = "hopper";
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        }
        if (i + 1 >= argc || strncmp(a, "--", 2)) {
            fprintf(stderr, "fragsed hopper: %s: %s (see fragsed hopper --help)\n", a,
                    strncmp(a, "--", 2) ? "unexpected argument" : "needs a value");
            return 2;
        }
        const char *v = argv[++i];
        int ok = 1;
        if (!strcmp(a, "--hamaker"))
            ok = num(a, v, &in.hamaker);
        else if (!strcmp(a, "--density"))
            ok = num(a, v, &in.density);
        else if (!strcmp(a, "--gap"))
            ok = num(a, v, &in.gap);
        else if (!strcmp(a, "--alpha")) {
            ok = num(a, v, &in.alpha);
            have_alpha = 1;
        } else if (!strcmp(a, "--points"))
            ok = num(a, v, &points);
        else if (!strcmp(a, "--report"))
            report = v;
        else if (!strcmp(a, "--model"))
            model = v;
        else if (!strcmp(a, "--out"))
            out = v;
        else if (!strcmp(a, "--diameter")) {
            const char *c = strchr(v, ':');
            if (c) {
                char buf[128];
                size_t l = (size_t)(c - v) < sizeof buf - 1 ? (size_t)(c - v) : sizeof buf - 1;
                memcpy(buf, v, l);
                buf[l] = '\0';
                ok = num(a, buf, &d1) && num(a, c + 1, &d2);
                if (ok && !(d1 > 0 && d2 > d1)) {
                    fprintf(stderr, "fragsed hopper: --diameter D1:D2 needs 0 < D1 < D2 (in m), got '%s'\n", v);
                    return 2;
                }
                range = 1;
                in.diameter = d1;
            } else {
                ok = num(a, v, &in.diameter);
            }
        } else {
            fprintf(stderr, "fragsed hopper: unknown option %s (see fragsed hopper --help)\n", a);
            return 2;
        }
        if (!ok)
            return 2;
    }
    const char *missing = isnan(in.hamaker) ? "--hamaker A (J, > 0)" : isnan(in.density) ? "--density RHO (kg/m^3, > 0)"
                        : isnan(in.gap) ? "--gap A0 (m, > 0)" : isnan(in.diameter) ? "--diameter D or D1:D2 (m, > 0)" : NULL;
    if (missing) {
        fprintf(stderr, "fragsed hopper: missing %s\n", missing);
        return 2;
    }
    if (report && have_alpha) {
        fprintf(stderr, "fragsed hopper: give either --alpha or --report, not both\n");
        return 2;
    }
    if (model && !report) {
        fprintf(stderr, "fragsed hopper: --model needs --report\n");
        return 2;
    }
    if (points != floor(points) || points < 2 || points > 100000) {
        fprintf(stderr, "fragsed hopper: --points must be an integer in 2..100000, got %g\n", points);
        return 2;
    }
    fs_error e;
    char source[FS_PATH_MAX + 256] = "the chapter's 3D off-lattice value (default)";
    double aerr = NAN;
    if (have_alpha)
        snprintf(source, sizeof source, "--alpha");
    if (report && fs_hop_alpha_from_report(report, model, &in.alpha, &aerr, source, sizeof source, &e)) {
        fprintf(stderr, "fragsed hopper: %s\n", e.msg);
        return 2;
    }
    fs_hop_out o;
    if (fs_hop_eval(&in, &o, &e)) {
        fprintf(stderr, "fragsed hopper: %s\n", e.msg);
        return 2;
    }
    printf("hopper prediction (MODEL.md §10), SI units, g = %.2f m/s^2\n", FS_HOP_G);
    printf("  A = %.6g J, rho = %.6g kg/m^3, a = %.6g m\n", in.hamaker, in.density, in.gap);
    if (isfinite(aerr))
        printf("  alpha = %.6g +- %.2g from %s\n", in.alpha, aerr, source);
    else
        printf("  alpha = %.6g from %s\n", in.alpha, source);
    printf("  critical diameter d_c = sqrt(A/(2 pi rho g a^2)) = %.6g m\n", o.dc);
    printf("  relative filling height: h_inf(d) / h_inf(d >= d_c) = max(Bo,1)^alpha\n");
    if (!range) {
        printf("  diameter d                     = %.6g m\n", in.diameter);
        printf("  Bond number Bo                 = %.6g\n", o.bo);
        printf("  fragmentation length ell       = %.6g m (ell/d = %.6g)\n", o.ell, o.ell_over_d);
        printf("  relative filling height        = %.6g\n", o.rel_height);
        return 0;
    }
    printf("  %14s %14s %14s %12s %14s\n", "d [m]", "Bo", "ell [m]", "ell/d", "h/h(d>=d_c)");
    for (int i = 0; i < (int)points; i++) {
        fs_hop_in q = in;
        q.diameter = d1 * pow(d2 / d1, (double)i / (points - 1));
        fs_hop_eval(&q, &o, &e);
        printf("  %14.6g %14.6g %14.6g %12.6g %14.6g\n", q.diameter, o.bo, o.ell, o.ell_over_d, o.rel_height);
    }
    int plotted = 0;
    if (fs_hop_table(&in, d1, d2, (int)points, out, &plotted, &e)) {
        fprintf(stderr, "fragsed hopper: %s\n", e.msg);
        return 2;
    }
    printf("  table: %s/hopper.csv; plot script: %s/hopper.gp", out, out);
    if (plotted)
        printf("; plot: %s/hopper.png and %s/hopper.svg\n", out, out);
    else
        printf(" (gnuplot not found: run `cd %s && gnuplot hopper.gp` to draw it)\n", out);
    return 0;
}
