/* hopper_cmd.c: `fragsed hopper`, the front end of hopper.c: prints the Bond
 * number, the fragmentation length, the critical diameter and the predicted
 * relative filling height (docs/model.md §12) for one diameter or a range. */
#include "analysis/analysis.h"
#include "cli.h"
#include "options.h"
#include "parse.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fs_cmd_hopper(int argc, char **argv);

struct hop_cmd {
    fs_hop_in in;
    double d1, d2; /* a range of diameters (range = 1) */
    int range;
    int64_t points;
    double ell_max;
    const char *report, *model, *out;
};

/* D, or D1:D2 with 0 < D1 < D2 for a range. */
static fs_status set_diameter(void *base, const char *v, const char *what, fs_error *e)
{
    struct hop_cmd *c = base;
    const char *colon = strchr(v, ':');
    if (!colon) {
        c->range = 0;
        if (fs_parse_f64(v, -DBL_MAX, DBL_MAX, what, &c->in.diameter, NULL))
            return fs_fail(e, FS_EINVAL, "%s must be a number in [%.6g, %.6g] or D1:D2, got '%s'",
                           what, DBL_MIN, DBL_MAX, v);
        return FS_OK;
    }
    char d1s[128];
    size_t l = (size_t)(colon - v) < sizeof d1s - 1 ? (size_t)(colon - v) : sizeof d1s - 1;
    memcpy(d1s, v, l);
    d1s[l] = '\0';
    double d1, d2;
    if (fs_parse_f64(d1s, -DBL_MAX, DBL_MAX, what, &d1, NULL) ||
        fs_parse_f64(colon + 1, -DBL_MAX, DBL_MAX, what, &d2, NULL) || !(d1 > 0 && d2 > d1))
        return fs_fail(e, FS_EINVAL, "%s D1:D2 needs 0 < D1 < D2 (in m), got '%s'", what, v);
    c->d1 = c->in.diameter = d1;
    c->d2 = d2;
    c->range = 1;
    return FS_OK;
}

#define XSTR(x) STR(x)
#define STR(x) #x
#define HO(f) offsetof(struct hop_cmd, f)
/* The physical inputs are checked by fs_hop_check (all > 0): any number here. */
static const fs_opt hop_table[] = {
    {.name = "hamaker",
     .kind = FS_OPT_F64,
     .offset = HO(in.hamaker),
     .flo = -DBL_MAX,
     .fhi = DBL_MAX,
     .allowed = "> 0",
     .metavar = "A",
     .help = "Hamaker constant in J (required, e.g. 1e-19)"},
    {.name = "density",
     .kind = FS_OPT_F64,
     .offset = HO(in.density),
     .flo = -DBL_MAX,
     .fhi = DBL_MAX,
     .allowed = "> 0",
     .metavar = "RHO",
     .help = "particle density in kg/m^3 (required, e.g. 2200)"},
    {.name = "gap",
     .kind = FS_OPT_F64,
     .offset = HO(in.gap),
     .flo = -DBL_MAX,
     .fhi = DBL_MAX,
     .allowed = "> 0",
     .metavar = "A0",
     .help = "closest surface distance in m (required, e.g. 4e-10)"},
    {.name = "diameter",
     .kind = FS_OPT_FUNC,
     .set = set_diameter,
     .allowed = "> 0; 0 < D1 < D2",
     .metavar = "D",
     .help = "particle diameter in m (required), or D1:D2 for a\n"
             "table over log-spaced diameters and a plot"},
    {.name = "points",
     .kind = FS_OPT_I64,
     .offset = HO(points),
     .lo = 2,
     .hi = 100000,
     .def = "25",
     .metavar = "N",
     .help = "number of diameters of a range"},
    {.name = "alpha",
     .kind = FS_OPT_F64,
     .offset = HO(in.alpha),
     .flo = 0,
     .fhi = 3,
     .def = XSTR(FS_HOP_ALPHA_DEFAULT),
     .metavar = "ALPHA",
     .help = "filling-height exponent (default: the chapter's 3D\noff-lattice value)"},
    {.name = "ell-max",
     .kind = FS_OPT_F64,
     .offset = HO(ell_max),
     .flo = 0,
     .fhi = DBL_MAX,
     .open_lo = 1,
     .def = XSTR(FS_HOP_ELL_MAX_DEFAULT),
     .metavar = "M",
     .help = "largest plausible fragmentation length in m (the size of\n"
             "the hopper's opening); a larger ell is warned about"},
    {.name = "report",
     .kind = FS_OPT_STR,
     .offset = HO(report),
     .metavar = "REPORT",
     .help = "take alpha from REPORT/summary.csv (fragsed analyze)"},
    {.name = "model",
     .kind = FS_OPT_STR,
     .offset = HO(model),
     .metavar = "M",
     .help = "with --report: the model whose alpha to take"},
    {.name = "out",
     .kind = FS_OPT_STR,
     .offset = HO(out),
     .def = "hopper",
     .metavar = "DIR",
     .help = "with a range: where hopper.csv/.dat/.gp/.png/.svg go"},
};
#define HOP_NOPTS (sizeof hop_table / sizeof hop_table[0])

size_t fs_hopper_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.opt = hop_table, .n = HOP_NOPTS};
    return 1;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: fragsed hopper --hamaker A --density RHO --gap A0 --diameter D [options]\n"
            "\n"
            "Hopper prediction of docs/model.md §12 in SI units (g = %.2f m/s^2):\n"
            "  Bo = A/(2 pi rho g a^2) d^-2,  ell = d max(Bo,1),  d_c = sqrt(A/(2 pi rho g a^2)),\n"
            "  h_inf(d)/h_inf(d >= d_c) = (ell/d)^alpha = (d/d_c)^(-2 alpha) below d_c, 1 above.\n"
            "\n"
            "options:\n",
            FS_HOP_G);
    fs_opt_table t = {.opt = hop_table, .n = HOP_NOPTS};
    fs_opt_help_all(f, &t, 1);
}

/* Read the command line into c; *have_alpha: --alpha was given.  -1: go on;
 * else the exit status (help printed, or the message). */
static int parse_args(int argc, char **argv, struct hop_cmd *c, int *have_alpha)
{
    *c = (struct hop_cmd){.in = {NAN, NAN, NAN, NAN, FS_HOP_ALPHA_DEFAULT}};
    fs_error e;
    fs_status st = fs_opt_defaults(hop_table, HOP_NOPTS, c, &e);
    (void)st; /* the defaults are values of their kind */
    fs_opt_table t = {.opt = hop_table, .n = HOP_NOPTS, .base = c};
    fs_opt_args a = {.tables = &t, .ntables = 1};
    int rc = fs_cli_parse(&a, argc, argv, "hopper", usage);
    if (rc >= 0)
        return rc;
    *have_alpha = (t.seen >> (fs_opt_find(hop_table, HOP_NOPTS, "alpha") - hop_table)) & 1;
    const fs_hop_in *in = &c->in;
    const char *missing = isnan(in->hamaker)    ? "--hamaker A (J, > 0)"
                          : isnan(in->density)  ? "--density RHO (kg/m^3, > 0)"
                          : isnan(in->gap)      ? "--gap A0 (m, > 0)"
                          : isnan(in->diameter) ? "--diameter D or D1:D2 (m, > 0)"
                                                : NULL;
    const char *bad = NULL;
    if (missing)
        fprintf(stderr, "fragsed hopper: missing %s\n", missing);
    else if (c->report && *have_alpha)
        bad = "give either --alpha or --report, not both";
    else if (c->model && !c->report)
        bad = "--model needs --report";
    if (bad)
        fprintf(stderr, "fragsed hopper: %s\n", bad);
    return missing || bad ? 2 : -1;
}

/* The table over the range of diameters, then its files (and plot). */
static int print_range(const struct hop_cmd *c)
{
    fs_hop_out o;
    fs_error e;
    printf("  %14s %14s %14s %12s %14s\n", "d [m]", "Bo", "ell [m]", "ell/d", "h/h(d>=d_c)");
    for (int i = 0; i < (int)c->points; i++) {
        fs_hop_in q = c->in;
        q.diameter = c->d1 * pow(c->d2 / c->d1, (double)i / (double)(c->points - 1));
        fs_hop_eval(&q, &o, &e);
        printf("  %14.6g %14.6g %14.6g %12.6g %14.6g\n", q.diameter, o.bo, o.ell, o.ell_over_d,
               o.rel_height);
    }
    int plotted = 0;
    if (fs_hop_table(&c->in, c->d1, c->d2, (int)c->points, c->out, &plotted, &e)) {
        fprintf(stderr, "fragsed hopper: %s\n", e.msg);
        return 2;
    }
    printf("  table: %s/hopper.csv; plot script: %s/hopper.gp", c->out, c->out);
    if (plotted)
        printf("; plot: %s/hopper.png and %s/hopper.svg\n", c->out, c->out);
    else
        printf(" (gnuplot not found: run `cd %s && gnuplot hopper.gp` to draw it)\n", c->out);
    return 0;
}

/* What the prediction takes for granted (docs/model.md §12). */
static void print_assumptions(const struct hop_cmd *c)
{
    printf("  assumptions: spheres of one diameter d; van der Waals adhesion (A at the gap a)\n"
           "    against their weight sets the fragment size ell = d max(Bo,1); the hopper is 3D,\n"
           "    so alpha must come from a 3D model; (ell/d)^alpha was measured for\n"
           "    ell/d <= %d only; a fragment is at most --ell-max = %.3g m (the flow's size)\n",
           FS_HOP_ELL_SIMULATED, c->ell_max);
}

int fs_cmd_hopper(int argc, char **argv)
{
    struct hop_cmd c;
    int have_alpha = 0;
    int code = parse_args(argc, argv, &c, &have_alpha);
    if (code >= 0)
        return code;
    fs_hop_in *in = &c.in;
    fs_error e;
    char source[FS_PATH_MAX + 256] =
        "the chapter's 3D off-lattice value (default; model offlattice3d)";
    double aerr = NAN;
    if (have_alpha)
        snprintf(source, sizeof source, "--alpha");
    if (c.report &&
        fs_hop_alpha_from_report(c.report, c.model, &in->alpha, &aerr, source, sizeof source, &e)) {
        fprintf(stderr, "fragsed hopper: %s\n", e.msg);
        return 2;
    }
    fs_hop_out o;
    fs_hop_in last = *in;
    last.diameter = c.d2;
    /* A range is checked at both ends before a line of its table is printed. */
    if ((c.range && fs_hop_eval(&last, &o, &e)) || fs_hop_eval(in, &o, &e)) {
        fprintf(stderr, "fragsed hopper: %s\n", e.msg);
        return 2;
    }
    printf("hopper prediction (docs/model.md §12), SI units, g = %.2f m/s^2\n", FS_HOP_G);
    printf("  A = %.6g J, rho = %.6g kg/m^3, a = %.6g m\n", in->hamaker, in->density, in->gap);
    if (isfinite(aerr))
        printf("  alpha = %.6g +- %.2g from %s\n", in->alpha, aerr, source);
    else
        printf("  alpha = %.6g from %s\n", in->alpha, source);
    printf("  critical diameter d_c = sqrt(A/(2 pi rho g a^2)) = %.6g m\n", o.dc);
    printf("  relative filling height: h_inf(d) / h_inf(d >= d_c) = max(Bo,1)^alpha\n");
    print_assumptions(&c);
    char model[FS_NAME_MAX], cautions[4096];
    int have_model = fs_hop_source_model(source, model, sizeof model);
    /* the smallest diameter of a range has the largest ell */
    if (fs_hop_cautions(in, &o, c.ell_max, have_model ? model : NULL, cautions, sizeof cautions))
        for (char *l = cautions, *nl; *l; l = nl + 1) {
            nl = strchr(l, '\n');
            fprintf(stderr, "fragsed hopper: warning: %.*s\n", (int)(nl - l), l);
        }
    if (c.range)
        return print_range(&c);
    printf("  diameter d                     = %.6g m\n", in->diameter);
    printf("  Bond number Bo                 = %.6g\n", o.bo);
    printf("  fragmentation length ell       = %.6g m (ell/d = %.6g)\n", o.ell, o.ell_over_d);
    printf("  relative filling height        = %.6g\n", o.rel_height);
    return 0;
}
