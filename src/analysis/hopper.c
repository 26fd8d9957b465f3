/* hopper.c: the hopper prediction of docs/model.md §12 (chapter, Sections 1 and 5).
 *
 * Bo = A/(2 pi rho g a^2) d^-2, ell = d max(Bo, 1), d_c = sqrt(A/(2 pi rho g a^2)),
 * and h_inf/h0 ~ (ell/d)^alpha.  The proportionality constant is unknown, so
 * the relative height is normalised to the non-cohesive limit: the value 1 for
 * d >= d_c, and (d/d_c)^(-2 alpha) = Bo^alpha below it.  SI units throughout. */
#include "analysis.h"
#include "internal.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define HOP_PI 3.14159265358979323846

static fs_status positive(double v, const char *opt, const char *what, const char *example,
                          fs_error *e)
{
    if (!(v > 0) || !isfinite(v))
        return fs_fail(e, FS_EINVAL, "%s: %s must be a finite number > 0 (e.g. %s), got %g", opt,
                       what, example, v);
    return FS_OK;
}

fs_status fs_hop_check(const fs_hop_in *in, fs_error *e)
{
    fs_status st;
    if ((st = positive(in->hamaker, "--hamaker", "the Hamaker constant A in J", "1e-19", e)))
        return st;
    if ((st = positive(in->density, "--density", "the particle density rho in kg/m^3", "2200", e)))
        return st;
    if ((st = positive(in->gap, "--gap", "the closest surface distance a in m", "4e-10", e)))
        return st;
    if ((st = positive(in->diameter, "--diameter", "the particle diameter d in m", "1e-6", e)))
        return st;
    if (!(in->alpha >= 0 && in->alpha <= 3))
        return fs_fail(e, FS_EINVAL, "--alpha: the exponent alpha must be in [0, 3], got %g",
                       in->alpha);
    return FS_OK;
}

/* Every derived quantity must lie in [1e-LIM, 1e+LIM]: far from the overflow
 * to inf and the underflow to 0 (or to a denormal that has lost its digits). */
#define HOP_LIM 300.0

/* The inputs checked, d_c^2, Bo and the relative height must stay within
 * 10^(+-HOP_LIM).  Decided on the logarithms, which are finite for any
 * finite positive input, so the message can give the value that would have
 * overflowed and the range of the inputs that keeps every result finite. */
static fs_status derived_check(const fs_hop_in *in, fs_error *e)
{
    const double c = 2.0 * HOP_PI * FS_HOP_G;
    double lk = log10(in->hamaker) - log10(c) - log10(in->density) - 2.0 * log10(in->gap);
    if (fabs(lk) > HOP_LIM)
        return fs_fail(e, FS_EINVAL,
                       "--hamaker %g, --density %g, --gap %g: d_c^2 = A/(2 pi rho g a^2) = "
                       "1e%+.0f m^2 is out of [1e-%.0f, 1e+%.0f]; choose them so that "
                       "A/(rho a^2) is in [%.3g, %.3g]",
                       in->hamaker, in->density, in->gap, lk, HOP_LIM, HOP_LIM,
                       c * pow(10, -HOP_LIM), c * pow(10, HOP_LIM));
    double lb = lk - 2.0 * log10(in->diameter), dc = pow(10, lk / 2);
    if (fabs(lb) > HOP_LIM)
        return fs_fail(e, FS_EINVAL,
                       "--diameter %g: Bo = (d_c/d)^2 = 1e%+.0f is out of [1e-%.0f, 1e+%.0f]; "
                       "with d_c = %.6g m the diameter must be in [%.6g, %.6g] m",
                       in->diameter, lb, HOP_LIM, HOP_LIM, dc, dc * pow(10, -HOP_LIM / 2),
                       dc * pow(10, HOP_LIM / 2));
    if (lb > 0 && in->alpha * lb > HOP_LIM)
        return fs_fail(e, FS_EINVAL,
                       "--diameter %g, --alpha %g: the relative height Bo^alpha = 1e%+.0f "
                       "exceeds 1e+%.0f; with d_c = %.6g m the diameter must be at least %.6g m",
                       in->diameter, in->alpha, in->alpha * lb, HOP_LIM, dc,
                       dc * pow(10, -HOP_LIM / (2 * in->alpha)));
    return FS_OK;
}

fs_status fs_hop_eval(const fs_hop_in *in, fs_hop_out *out, fs_error *e)
{
    fs_status st = fs_hop_check(in, e);
    if (st || (st = derived_check(in, e)))
        return st;
    /* d_c^2 = A/(2 pi rho g a^2) from the mantissas and the exponents apart:
     * rho g a^2 alone can leave the range of a double (a = 1e-160) when the
     * quotient does not. */
    int ea, er, eg;
    double ma = frexp(in->hamaker, &ea), mr = frexp(in->density, &er), mg = frexp(in->gap, &eg);
    double k = ldexp(ma / (2.0 * HOP_PI * mr * FS_HOP_G * mg * mg), ea - er - 2 * eg); /* m^2 */
    /* k/d lies between k and Bo (its logarithm is their mean), so neither
     * division leaves the range derived_check guarantees; d*d could. */
    out->bo = k / in->diameter / in->diameter;
    out->ell_over_d = out->bo > 1 ? out->bo : 1.0;
    out->ell = in->diameter * out->ell_over_d;
    out->dc = sqrt(k);
    out->rel_height = pow(out->ell_over_d, in->alpha);
    /* A net under derived_check (whose logarithms are rounded): a value
     * that is not a normal finite double is never printed. */
    if (!(isfinite(k) && k >= DBL_MIN && isfinite(out->bo) && out->bo >= DBL_MIN &&
          isfinite(out->ell) && isfinite(out->rel_height)))
        return fs_fail(e, FS_EINVAL,
                       "--hamaker %g, --density %g, --gap %g, --diameter %g: the results are out "
                       "of the range of a double; choose less extreme values",
                       in->hamaker, in->density, in->gap, in->diameter);
    return FS_OK;
}

/* Without --model, the model whose alpha a hopper is best sized with: 3D
 * before 2D (a hopper is three-dimensional), off-lattice before lattice
 * (closer to real grains); offlattice3d 0, lattice3d 1, offlattice2d 2,
 * lattice2d 3, a name the table does not know 4. */
static int model_rank(const char *name)
{
    fs_model_info mi;
    fs_error e;
    if (fs_model_info_get(name, &mi, &e))
        return 4;
    return (mi.dim == 3 ? 0 : 2) + (mi.lattice ? 1 : 0);
}

fs_status fs_hop_alpha_from_report(const char *report, const char *model, double *alpha,
                                   double *alpha_err, char *source, size_t nsource, fs_error *e)
{
    char path[FS_PATH_MAX];
    if ((size_t)snprintf(path, sizeof path, "%s/summary.csv", report) >= sizeof path)
        return fs_fail(e, FS_EINVAL, "--report: path too long");
    FILE *f = fopen(path, "r");
    if (!f)
        return fs_fail(e, FS_EINVAL,
                       "--report: cannot read %s (%s); give the directory written by "
                       "`fragsed analyze --out`",
                       path, strerror(errno));
    fs_model_info want;
    fs_error sub;
    if (model && fs_model_info_get(model, &want, &sub)) {
        fclose(f);
        return fs_fail(e, FS_EINVAL, "--model: %s", sub.msg);
    }
    char *line = NULL;
    size_t cap = 0;
    int cm = -1, ca = -1, ce = -1, cv = -1, ci = -1, lineno = 0;
    /* Preference: the requested model, else by model_rank; within a model
     * the standard variant and the dense start first. */
    int best_rank = 1 << 30;
    *alpha = NAN;
    while (getline(&line, &cap, f) > 0) {
        lineno++;
        char *fld[64];
        int n = 0;
        char *s = line;
        while (n < 64) {
            fld[n++] = s;
            char *c = strchr(s, ',');
            if (!c)
                break;
            *c = '\0';
            s = c + 1;
        }
        for (int i = 0; i < n; i++)
            fld[i][strcspn(fld[i], "\r\n")] = '\0';
        if (lineno == 1) {
            for (int i = 0; i < n; i++) {
                if (!strcmp(fld[i], "model"))
                    cm = i;
                else if (!strcmp(fld[i], "alpha"))
                    ca = i;
                else if (!strcmp(fld[i], "alpha_err"))
                    ce = i;
                else if (!strcmp(fld[i], "variant"))
                    cv = i;
                else if (!strcmp(fld[i], "init"))
                    ci = i;
            }
            if (cm < 0 || ca < 0)
                break;
            continue;
        }
        if (n <= cm || n <= ca)
            continue;
        double a = strtod(fld[ca], NULL);
        if (!isfinite(a))
            continue;
        int rank;
        if (model) {
            if (strcmp(fld[cm], model))
                continue;
            rank = 0;
        } else {
            rank = model_rank(fld[cm]);
        }
        rank *= 4;
        if (cv >= 0 && cv < n && strcmp(fld[cv], "standard"))
            rank += 2;
        if (ci >= 0 && ci < n && strcmp(fld[ci], "dense"))
            rank += 1;
        if (rank < best_rank) {
            best_rank = rank;
            *alpha = a;
            *alpha_err = (ce >= 0 && ce < n) ? strtod(fld[ce], NULL) : NAN;
            snprintf(source, nsource, "%s (model %s, variant %s, init %s)", path, fld[cm],
                     cv >= 0 && cv < n ? fld[cv] : "?", ci >= 0 && ci < n ? fld[ci] : "?");
        }
    }
    free(line);
    fclose(f);
    if (cm < 0 || ca < 0)
        return fs_fail(e, FS_EINVAL, "--report: %s lacks the columns model and alpha", path);
    if (!isfinite(*alpha))
        return fs_fail(e, FS_EINVAL, "--report: %s has no row with a measured alpha%s%s", path,
                       model ? " for model " : "", model ? model : "");
    return FS_OK;
}

int fs_hop_source_model(const char *source, char *out, size_t n)
{
    const char *p = strstr(source, "(model ");
    if (!p || n == 0)
        return 0;
    p += 7;
    size_t len = strcspn(p, ", )");
    if (len == 0 || len >= n)
        return 0;
    memcpy(out, p, len);
    out[len] = '\0';
    return 1;
}

int fs_hop_cautions(const fs_hop_in *in, const fs_hop_out *o, double ell_max,
                    const char *alpha_model, char *buf, size_t n)
{
    int k = 0;
    size_t u = 0;
    buf[0] = '\0';
#define ADD(...) (k++, u += (size_t)snprintf(buf + (u < n ? u : n), u < n ? n - u : 0, __VA_ARGS__))
    if (o->ell > ell_max)
        ADD("ell = %.3g m is beyond the plausible range ell <= %.3g m (--ell-max: no fragment "
            "is larger than the hopper's flow): at d = %.3g m adhesion (Bo = %.3g) would hold "
            "fragments %.3g diameters across together, which the flow breaks first; the "
            "prediction is a bound, not a value\n",
            o->ell, ell_max, in->diameter, o->bo, o->ell_over_d);
    if (o->ell_over_d > FS_HOP_ELL_SIMULATED)
        ADD("ell/d = %.3g is beyond the ell/d <= %d of the simulations that measured alpha: "
            "(ell/d)^alpha = %.3g extrapolates the power law over %.1f decades\n",
            o->ell_over_d, FS_HOP_ELL_SIMULATED, o->rel_height,
            log10(o->ell_over_d / FS_HOP_ELL_SIMULATED));
    fs_model_info mi;
    fs_error e;
    if (alpha_model && fs_model_info_get(alpha_model, &mi, &e) == FS_OK && mi.dim != 3)
        ADD("alpha = %.3g is from %s, a %dD model; a hopper is three-dimensional: take alpha "
            "from a 3D model (--model offlattice3d or lattice3d with --report, or --alpha)\n",
            in->alpha, alpha_model, mi.dim);
#undef ADD
    return k;
}

fs_status fs_hop_table(const fs_hop_in *in, double d1, double d2, int points, const char *dir,
                       int *plotted, fs_error *e)
{
    *plotted = 0;
    if (!(d1 > 0) || !(d2 > d1) || !isfinite(d2))
        return fs_fail(e, FS_EINVAL, "--diameter D1:D2 needs 0 < D1 < D2 (in m), got %g:%g", d1,
                       d2);
    if (points < 2 || points > 100000)
        return fs_fail(e, FS_EINVAL, "--points must be in 2..100000, got %d", points);
    /* Bo falls with d: the ends of the range bound every row's values. */
    fs_hop_in q = *in;
    fs_hop_out o = {0};
    q.diameter = d2;
    fs_status st = fs_hop_eval(&q, &o, e);
    q.diameter = d1;
    if (st || (st = fs_hop_eval(&q, &o, e)))
        return st;
    if ((st = fs_an_mkdirs(dir, e)))
        return st;
    char p[FS_PATH_MAX];
    if ((size_t)snprintf(p, sizeof p, "%s/hopper.csv", dir) >= sizeof p)
        return fs_fail(e, FS_EINVAL, "--out: path too long");
    /* Atomic (a temporary file renamed when complete): a failed write leaves
     * the earlier table, or none, never a part of this one. */
    char pd[FS_PATH_MAX];
    snprintf(pd, sizeof pd, "%s/hopper.dat", dir);
    fs_atomic ac, ad;
    if ((st = fs_atomic_open(&ac, p, e)))
        return st;
    if ((st = fs_atomic_open(&ad, pd, e))) {
        fs_atomic_abort(&ac);
        return st;
    }
    FILE *f = ac.f, *g = ad.f;
    fprintf(f, "d_m,bond_number,ell_m,ell_over_d,dc_m,rel_height\n");
    fprintf(g, "# d[m] Bo ell[m] ell/d d_c[m] h/h(d>=d_c)   (alpha = %.6g)\n", in->alpha);
    for (int i = 0; i < points; i++) {
        q.diameter = d1 * pow(d2 / d1, (double)i / (points - 1));
        fs_hop_eval(&q, &o, e);
        fprintf(f, "%.8g,%.8g,%.8g,%.8g,%.8g,%.8g\n", q.diameter, o.bo, o.ell, o.ell_over_d, o.dc,
                o.rel_height);
        fprintf(g, "%.8g %.8g %.8g %.8g %.8g %.8g\n", q.diameter, o.bo, o.ell, o.ell_over_d, o.dc,
                o.rel_height);
    }
    if ((st = fs_atomic_commit(&ac, e))) {
        fs_atomic_abort(&ad);
        return st;
    }
    if ((st = fs_atomic_commit(&ad, e)))
        return st;
    snprintf(p, sizeof p, "%s/hopper.gp", dir);
    fs_atomic ag;
    if ((st = fs_atomic_open(&ag, p, e)))
        return st;
    f = ag.f;
    fs_plot_begin(f, "hopper", 900, 650);
    fprintf(f, "  dc = %.10g\n  alpha = %.10g\n", o.dc, in->alpha);
    fprintf(f, "  set logscale xy\n  set xlabel \"particle diameter d [m]\"\n"
               "  set ylabel \"relative filling height h_∞(d) / h_∞(d ≥ d_c)\"\n"
               "  set title sprintf(\"hopper prediction: d_c = %%.3g m, α = %%.3g\", dc, alpha)\n"
               "  set arrow from dc, graph 0 to dc, graph 1 nohead dashtype 2\n"
               "  set key bottom left\n  set format x \"10^{%%L}\"\n  set format y \"10^{%%L}\"\n"
               "  plot \"hopper.dat\" using 1:6 with linespoints pt 7 ps 0.6 lw 2 title "
               "\"(d/d_c)^{-2α} for d < d_c, 1 above\"\n");
    fs_plot_end(f);
    if ((st = fs_atomic_commit(&ag, e)))
        return st;
    return fs_plot_run(dir, "hopper.gp", plotted, e);
}
