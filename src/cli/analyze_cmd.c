/* analyze_cmd.c: `fragsed analyze DIR... --out REPORT`, the command front end
 * of fs_an_analyze: parses the options, shows progress on stderr, prints the
 * error and maps it to the exit status (2 for bad input). */
#include "analysis/analysis.h"
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int fs_cmd_analyze(int argc, char **argv);

static void usage(FILE *f)
{
    fprintf(f,
            "usage: fragsed analyze DIR... --out REPORT [options]\n"
            "\n"
            "Analyse run directories (or directories holding many, searched recursively for\n"
            "directories with a params file): group them by model, ell, init and variant, pool\n"
            "the seeds, fit h(t), alpha, d_f, t_s, the three tau estimators, and write REPORT/\n"
            "(summary.csv, groups.csv, report.md, groups/, figures/).  See docs/analysis.md.\n"
            "\n"
            "options:\n"
            "  --out REPORT            report directory (required; created, files overwritten)\n"
            "  --skip-bad              skip bad or incomplete run directories with a warning\n"
            "                          (default: stop with an error naming the directory)\n"
            "  --dust-min M            smallest bin centre of the dust range (default 2, > 0)\n"
            "  --dust-frac Q           dust range ends at Q x the peak of m^2 f(m)\n"
            "                          (default 0.1, in (0, 1])\n"
            "  --dust-max M            dust range ends at mass M instead (default: off, > dust-min)\n"
            "  --bins-per-decade K     logarithmic bins per decade of m (default 10, 1..1000)\n"
            "  --ell-min L             fits over ell (alpha, t_s, beta, tau extrapolation,\n"
            "                          collapse) use only ell >= L (default: all; integer >= 1)\n"
            "  --ell-max L             ... and only ell <= L (default: all; integer >= ell-min)\n"
            "  --fit-from T            first cycle of the h(t) fits (default: 1 for needle\n"
            "                          starts, 0 otherwise; integer >= 0)\n"
            "  --no-snapshots          do not render the first/last packing of each group\n"
            "  --snapshot-width W      snapshot width in pixels (default 800, 16..32768)\n"
            "  --no-gnuplot            write the figure scripts and data but do not run gnuplot\n"
            "  --quiet                 no progress output\n"
            "\n"
            "exit status: 0 done, 2 bad input (a bad or incomplete run directory, a bad option),\n"
            "3 input/output error.\n");
}

struct prog {
    int tty, quiet;
    char stage[64];
    int last_pct;
    time_t start;
};

static void on_progress(void *ctx, const char *stage, size_t done, size_t total)
{
    struct prog *p = ctx;
    if (p->quiet || total == 0)
        return;
    int pct = (int)(100.0 * (double)done / (double)total);
    int new_stage = strcmp(stage, p->stage) != 0;
    if (p->tty) {
        fprintf(stderr, "\r%-14s %3d%% (%zu/%zu) %lds   ", stage, pct, done, total,
                (long)(time(NULL) - p->start));
        if (done == total)
            fprintf(stderr, "\n");
    } else if (new_stage || pct >= p->last_pct + 25 || done == total) {
        fprintf(stderr, "fragsed analyze: %s %zu/%zu\n", stage, done, total);
        p->last_pct = pct;
    }
    if (new_stage) {
        snprintf(p->stage, sizeof p->stage, "%s", stage);
        p->last_pct = pct;
    }
}

static void on_warn(void *ctx, const char *msg)
{
    struct prog *p = ctx;
    fprintf(stderr, "%sfragsed analyze: warning: %s\n", p->tty && !p->quiet ? "\n" : "", msg);
}

static int num(const char *opt, const char *s, double lo, double hi, int lo_open, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(x) || x > hi || (lo_open ? !(x > lo) : !(x >= lo))) {
        fprintf(stderr, "fragsed analyze: %s: expected a number in %s%g, %g], got '%s'\n", opt,
                lo_open ? "(" : "[", lo, hi, s);
        return 0;
    }
    *v = x;
    return 1;
}

/* The command line, for the report's provenance (arguments with a space
 * or a quote are quoted); NULL when out of memory. */
static char *command_line(int argc, char **argv)
{
    size_t clen = 16;
    for (int i = 0; i < argc; i++)
        clen += 3 * strlen(argv[i]) + 3;
    char *cmd = malloc(clen);
    if (!cmd)
        return NULL;
    size_t k = (size_t)snprintf(cmd, clen, "fragsed");
    for (int i = 0; i < argc; i++) {
        int q = strpbrk(argv[i], " \t'\"") != NULL || !argv[i][0];
        k += (size_t)snprintf(cmd + k, clen - k, q ? " '%s'" : " %s", argv[i]);
    }
    return cmd;
}

int fs_cmd_analyze(int argc, char **argv)
{
    fs_an_options o;
    fs_an_options_default(&o);
    struct prog p;
    memset(&p, 0, sizeof p);
    p.tty = isatty(2);
    p.start = time(NULL);
    p.last_pct = -100;
    const char **dirs = calloc((size_t)argc + 1, sizeof *dirs);
    if (!dirs) {
        fprintf(stderr, "fragsed analyze: out of memory\n");
        return 5;
    }
    size_t nd = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = NULL;
        char key[64];
        if (a[0] == '-' && a[1] == '-') {
            const char *eq = strchr(a, '=');
            size_t kl = eq ? (size_t)(eq - a) : strlen(a);
            if (kl >= sizeof key)
                kl = sizeof key - 1;
            memcpy(key, a, kl);
            key[kl] = '\0';
            val = eq ? eq + 1 : NULL;
        } else {
            dirs[nd++] = a;
            continue;
        }
        int needs = strcmp(key, "--skip-bad") && strcmp(key, "--no-snapshots") &&
                    strcmp(key, "--no-gnuplot") && strcmp(key, "--quiet") && strcmp(key, "--help");
        if (needs && !val) {
            if (i + 1 >= argc) {
                fprintf(stderr, "fragsed analyze: %s needs a value (see fragsed analyze --help)\n", key);
                free(dirs);
                return 2;
            }
            val = argv[++i];
        }
        double v;
        int ok = 1;
        if (!strcmp(key, "--help")) {
            usage(stdout);
            free(dirs);
            return 0;
        } else if (!strcmp(key, "--out"))
            o.out = val;
        else if (!strcmp(key, "--skip-bad"))
            o.skip_bad = 1;
        else if (!strcmp(key, "--no-snapshots"))
            o.snapshots = 0;
        else if (!strcmp(key, "--no-gnuplot"))
            o.gnuplot = 0;
        else if (!strcmp(key, "--quiet"))
            p.quiet = 1;
        else if (!strcmp(key, "--dust-min"))
            ok = num(key, val, 0, 1e18, 1, &o.dust.m_min);
        else if (!strcmp(key, "--dust-frac"))
            ok = num(key, val, 0, 1, 1, &o.dust.frac);
        else if (!strcmp(key, "--dust-max"))
            ok = num(key, val, 0, 1e18, 1, &o.dust.m_max);
        else if (!strcmp(key, "--bins-per-decade")) {
            ok = num(key, val, 1, 1000, 0, &v) && v == floor(v);
            if (ok)
                o.per_decade = (int)v;
            else
                fprintf(stderr, "fragsed analyze: --bins-per-decade: an integer in 1..1000\n");
        } else if (!strcmp(key, "--ell-min") || !strcmp(key, "--ell-max")) {
            ok = num(key, val, 1, 1e15, 0, &v) && v == floor(v);
            if (ok && !strcmp(key, "--ell-min"))
                o.ell_min = (int64_t)v;
            else if (ok)
                o.ell_max = (int64_t)v;
            else
                fprintf(stderr, "fragsed analyze: %s: an integer >= 1\n", key);
        } else if (!strcmp(key, "--fit-from")) {
            ok = num(key, val, 0, 1e9, 0, &v) && v == floor(v);
            if (ok)
                o.fit_from = (int)v;
            else
                fprintf(stderr, "fragsed analyze: --fit-from: an integer >= 0\n");
        } else if (!strcmp(key, "--snapshot-width")) {
            ok = num(key, val, 16, 32768, 0, &v) && v == floor(v);
            if (ok)
                o.snapshot_width = (int)v;
            else
                fprintf(stderr, "fragsed analyze: --snapshot-width: an integer in 16..32768\n");
        } else {
            fprintf(stderr, "fragsed analyze: unknown option %s (see fragsed analyze --help)\n", key);
            ok = 0;
        }
        if (!ok) {
            free(dirs);
            return 2;
        }
    }
    if (!o.out) {
        fprintf(stderr, "fragsed analyze: --out REPORT is required (the report directory)\n");
        free(dirs);
        return 2;
    }
    if (nd == 0) {
        fprintf(stderr, "fragsed analyze: no run directory given (usage: fragsed analyze DIR... --out REPORT)\n");
        free(dirs);
        return 2;
    }
    if (o.ell_max > 0 && o.ell_max < o.ell_min) {
        fprintf(stderr, "fragsed analyze: --ell-max (%lld) must be >= --ell-min (%lld)\n",
                (long long)o.ell_max, (long long)o.ell_min);
        free(dirs);
        return 2;
    }
    if (o.dust.m_max > 0 && !(o.dust.m_max > o.dust.m_min)) {
        fprintf(stderr, "fragsed analyze: --dust-max must exceed --dust-min (%g), got %g\n", o.dust.m_min,
                o.dust.m_max);
        free(dirs);
        return 2;
    }
    o.progress = on_progress;
    o.warn = on_warn;
    o.ctx = &p;
    fs_error e;
    e.msg[0] = '\0';
    char *cmd = command_line(argc, argv);
    o.command = cmd;
    fs_status st = fs_an_analyze(dirs, nd, &o, &e);
    free(cmd);
    free(dirs);
    if (st != FS_OK) {
        fprintf(stderr, "%sfragsed analyze: %s\n", p.tty && !p.quiet ? "\n" : "", e.msg);
        return fs_cli_exit_code(st);
    }
    printf("fragsed analyze: report written to %s (report.md, summary.csv, groups.csv, groups/, figures/)\n",
           o.out);
    if (!o.gnuplot || !fs_plot_have_gnuplot())
        printf("fragsed analyze: figures not drawn (gnuplot %s); run `cd %s/figures && for s in *.gp; do gnuplot \"$s\"; done`\n",
               o.gnuplot ? "not found" : "disabled", o.out);
    return 0;
}
