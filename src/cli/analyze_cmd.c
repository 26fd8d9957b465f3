/* analyze_cmd.c: `fragsed analyze DIR... --out REPORT`, the command front end
 * of fs_an_analyze: parses the options, shows progress on stderr, prints the
 * error and maps it to the exit status (2 for bad input). */
#include "analysis/analysis.h"
#include "cli.h"
#include "options.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int fs_cmd_analyze(int argc, char **argv);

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

#define AO(f) offsetof(fs_an_options, f)
static const fs_opt an_table[] = {
    {.name = "out",
     .kind = FS_OPT_STR,
     .offset = AO(out),
     .metavar = "REPORT",
     .help = "report directory (required; created, files overwritten)"},
    {.name = "skip-bad",
     .kind = FS_OPT_FLAG,
     .offset = AO(skip_bad),
     .help = "skip bad or incomplete run directories with a warning\n"
             "(default: stop with an error naming the directory)"},
    {.name = "dust-min",
     .kind = FS_OPT_F64,
     .offset = AO(dust.m_min),
     .flo = 0,
     .fhi = 1e18,
     .open_lo = 1,
     .metavar = "M",
     .help = "smallest bin centre of the dust range"},
    {.name = "dust-frac",
     .kind = FS_OPT_F64,
     .offset = AO(dust.frac),
     .flo = 0,
     .fhi = 1,
     .open_lo = 1,
     .metavar = "Q",
     .help = "dust range ends at Q x the peak of m^2 f(m)"},
    {.name = "dust-max",
     .kind = FS_OPT_F64,
     .offset = AO(dust.m_max),
     .flo = 0,
     .fhi = 1e18,
     .open_lo = 1,
     .def = "off",
     .metavar = "M",
     .help = "dust range ends at mass M instead (it must exceed dust-min)"},
    {.name = "bins-per-decade",
     .kind = FS_OPT_INT,
     .offset = AO(per_decade),
     .lo = 1,
     .hi = 1000,
     .metavar = "K",
     .help = "logarithmic bins per decade of m"},
    {.name = "ell-min",
     .kind = FS_OPT_I64,
     .offset = AO(ell_min),
     .lo = 1,
     .hi = 1000000000000000,
     .def = "all",
     .allowed = "integer >= 1",
     .metavar = "L",
     .help = "fits over ell (alpha, t_s, beta, tau extrapolation,\n"
             "collapse) use only ell >= L"},
    {.name = "ell-max",
     .kind = FS_OPT_I64,
     .offset = AO(ell_max),
     .lo = 1,
     .hi = 1000000000000000,
     .def = "all",
     .allowed = "integer >= ell-min",
     .metavar = "L",
     .help = "... and only ell <= L"},
    {.name = "fit-from",
     .kind = FS_OPT_INT,
     .offset = AO(fit_from),
     .lo = 0,
     .hi = 1000000000,
     .def = "auto (1 for needle starts, else 0)",
     .allowed = "integer >= 0",
     .metavar = "T",
     .help = "first cycle of the h(t) fits"},
    {.name = "no-snapshots",
     .kind = FS_OPT_FLAG_OFF,
     .offset = AO(snapshots),
     .help = "do not render the first/last packing of each group"},
    {.name = "snapshot-width",
     .kind = FS_OPT_INT,
     .offset = AO(snapshot_width),
     .lo = 16,
     .hi = 32768,
     .metavar = "W",
     .help = "snapshot width in pixels"},
    {.name = "no-gnuplot",
     .kind = FS_OPT_FLAG_OFF,
     .offset = AO(gnuplot),
     .help = "write the figure scripts and data but do not run gnuplot"},
};
#define AN_NOPTS (sizeof an_table / sizeof an_table[0])
static const fs_opt prog_table[] = {
    {.name = "quiet",
     .kind = FS_OPT_FLAG,
     .offset = offsetof(struct prog, quiet),
     .help = "no progress output"},
};

size_t fs_analyze_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.opt = an_table, .n = AN_NOPTS};
    t[1] = (fs_opt_table){.opt = prog_table, .n = 1};
    return 2;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: fragsed analyze DIR... --out REPORT [options]\n"
               "\n"
               "Analyse run directories (or directories holding many, searched recursively for\n"
               "directories with a params file): group them by model, ell, init and variant, pool\n"
               "the seeds, fit h(t), alpha, d_f, t_s, the three tau estimators, and write REPORT/\n"
               "(summary.csv, groups.csv, report.md, groups/, figures/).  See docs/analysis.md.\n"
               "\n"
               "options:\n");
    fs_an_options d;
    fs_an_options_default(&d);
    fs_opt_table t[2] = {{.opt = an_table, .n = AN_NOPTS, .base = &d}, {.opt = prog_table, .n = 1}};
    fs_opt_help_all(f, t, 2);
    fprintf(f,
            "\n"
            "exit status: 0 done, 2 bad input (a bad or incomplete run directory, a bad option),\n"
            "3 input/output error.\n");
}

/* What the options say together; NULL when they agree. */
static const char *check_args(const fs_an_options *o, size_t nd, char *msg, size_t n)
{
    if (!o->out)
        return "--out REPORT is required (the report directory)";
    if (nd == 0)
        return "no run directory given (usage: fragsed analyze DIR... --out REPORT)";
    if (o->ell_max > 0 && o->ell_max < o->ell_min) {
        snprintf(msg, n, "--ell-max (%lld) must be >= --ell-min (%lld)", (long long)o->ell_max,
                 (long long)o->ell_min);
        return msg;
    }
    if (o->dust.m_max > 0 && !(o->dust.m_max > o->dust.m_min)) {
        snprintf(msg, n, "--dust-max must exceed --dust-min (%g), got %g", o->dust.m_min,
                 o->dust.m_max);
        return msg;
    }
    return NULL;
}

/* Read the command line into o, p and dirs (room for argc).  -1: go on;
 * else the exit status (help printed, or the message). */
static int parse_args(int argc, char **argv, fs_an_options *o, struct prog *p, const char **dirs,
                      size_t *nd)
{
    fs_opt_table t[2] = {{.opt = an_table, .n = AN_NOPTS, .base = o},
                         {.opt = prog_table, .n = 1, .base = p}};
    fs_opt_args a = {.tables = t, .ntables = 2, .pos = dirs, .maxpos = (size_t)argc};
    int rc = fs_cli_parse(&a, argc, argv, "analyze", usage);
    if (rc >= 0)
        return rc;
    *nd = a.npos;
    char msg[256];
    const char *bad = check_args(o, *nd, msg, sizeof msg);
    if (bad) {
        fprintf(stderr, "fragsed analyze: %s\n", bad);
        return 2;
    }
    return -1;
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
    int code = parse_args(argc, argv, &o, &p, dirs, &nd);
    if (code >= 0) {
        free(dirs);
        return code;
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
    printf("fragsed analyze: report written to %s (report.md, summary.csv, groups.csv, groups/, "
           "figures/)\n",
           o.out);
    if (!o.gnuplot || !fs_plot_have_gnuplot())
        printf("fragsed analyze: figures not drawn (gnuplot %s); run `cd %s/figures && for s in "
               "*.gp; do gnuplot \"$s\"; done`\n",
               o.gnuplot ? "not found" : "disabled", o.out);
    return 0;
}
