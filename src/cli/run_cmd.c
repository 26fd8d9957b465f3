/* run_cmd.c: `fragsed run`: parse flags (the parameter table of params.c and
 * the command's own, options.h) and --config, create or resume a run, loop
 * over the cycles with a progress display, stop cleanly on SIGINT or SIGTERM
 * (checkpoint, exit 130), and print the summary. */
#include "cli.h"
#include "internal.h"
#include "options.h"

#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

/* The options of the command itself; the run parameters are params.c's table. */
struct run_opts {
    const char *config, *resume;
    int quiet;
    fs_resume_opts overrides; /* --threads and --check given (for --resume) */
    int others;               /* parameters given besides threads and check */
};

#define RO(f) offsetof(struct run_opts, f)
static const fs_opt run_table[] = {
    {.name = "config",
     .kind = FS_OPT_STR,
     .offset = RO(config),
     .metavar = "FILE",
     .help = "read parameters from FILE ('key = value' lines, # comments)"},
    {.name = "resume",
     .kind = FS_OPT_STR,
     .offset = RO(resume),
     .metavar = "DIR",
     .help = "continue the run in DIR from its last checkpoint; gives the\n"
             "same bytes as an uninterrupted run"},
    {.name = "quiet", .kind = FS_OPT_FLAG, .offset = RO(quiet), .help = "no progress display"},
};

size_t fs_run_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.n = 0};
    t[0].opt = fs_params_options(&t[0].n);
    t[1] = (fs_opt_table){.opt = run_table, .n = sizeof run_table / sizeof *run_table};
    return 2;
}

static void help(void)
{
    printf("usage: fragsed run [--KEY VALUE | --KEY=VALUE]... [--config FILE]\n"
           "       fragsed run --resume DIR [--threads T] [--check]\n\n"
           "Runs fragmentation-sedimentation cycles (docs/model.md) and writes the run directory:\n"
           "params, cycles.csv, fragments.csv, packing.xyz (columns fragment and cycle),\n"
           "summary.txt, checkpoint, the snapshots packing-T.xyz of the cycles T that\n"
           "--save-every and --save-at ask for; with --vtk 1 also packing.vtp.  Integers\n"
           "may be written in scientific notation when exact (--N 1e6).\n\n"
           "options (also accepted as 'key = value' lines in a --config file; flags win):\n");
    fs_opt_table t[2] = {{.n = 0}, {.opt = run_table, .n = sizeof run_table / sizeof *run_table}};
    t[0].opt = fs_params_options(&t[0].n);
    fs_opt_help_all(stdout, t, 2);
    printf("\n"
           "With no options, runs the built-in default job (the demo).\n"
           "Exit status: 0 done, 2 bad input, 3 I/O error, 4 --check violation, 130 "
           "interrupted (a checkpoint was written; resume with --resume DIR).\n");
}

/* Read the command line into p (marking the keys given) and o.  -1: go on;
 * else the exit status. */
static int parse_args(int argc, char **argv, fs_params *p, struct run_opts *o)
{
    fs_opt_table t[2] = {{.base = p},
                         {.opt = run_table, .n = sizeof run_table / sizeof *run_table, .base = o}};
    t[0].opt = fs_params_options(&t[0].n);
    fs_opt_args a = {.tables = t, .ntables = 2, .unknown = fs_params_unknown};
    fs_error e;
    if (fs_opt_parse(&a, argc, argv, &e)) {
        fprintf(stderr, "fragsed run: error: %s\n(see fragsed run --help)\n", e.msg);
        return 2;
    }
    if (a.help) {
        help();
        return 0;
    }
    p->set_mask |= (unsigned)t[0].seen;
    /* on resume only --threads and --check may be given */
    uint64_t mine = 0;
    fs_resume_opts_default(&o->overrides);
    const fs_opt *k = fs_opt_find(t[0].opt, t[0].n, "threads");
    mine |= UINT64_C(1) << (k - t[0].opt);
    if (t[0].seen & (UINT64_C(1) << (k - t[0].opt)))
        o->overrides.threads = p->threads;
    k = fs_opt_find(t[0].opt, t[0].n, "check");
    mine |= UINT64_C(1) << (k - t[0].opt);
    if (t[0].seen & (UINT64_C(1) << (k - t[0].opt)))
        o->overrides.check = p->check;
    o->others = (t[0].seen & ~mine) != 0;
    return -1;
}

/* The summary: what the command prints and saves as DIR/summary.txt; from:
 * the cycle this process started at (after a resume, the parallel
 * deposition's counters and CPU times cover the cycles since). */
static void print_summary(FILE *out, fs_run *r, int64_t from_cycle)
{
    const fs_params *p = fs_run_params(r);
    fs_summary s;
    fs_run_summary(r, &s);
    int64_t from = fs_params_steady_from(p);
    double pc = (double)p->N * (double)p->cycles;
    fprintf(out,
            "fragsed run: %s, L = %" PRId64 ", ell = %" PRId64 ", N = %" PRId64
            ", init = %s, seed = %" PRIu64 "\n",
            p->model, p->L, p->ell, p->N, p->init, p->seed);
    fprintf(out, "  cycles:               %" PRId64 " in %.2f s (%.3g particle-cycles/s)\n",
            p->cycles, s.seconds, s.seconds > 0 ? pc / s.seconds : 0.0);
    if (s.rows) {
        fprintf(out, "  steady state:         cycles %" PRId64 "..%" PRId64 " (%" PRId64 " rows)\n",
                from, p->cycles, s.rows);
        fprintf(out, "  filling height h:     %.6g (sd %.3g over the rows)\n", s.h_mean, s.h_sd);
        fprintf(out, "  solid fraction phi:   %.6g (sd %.3g)\n", s.phi_mean, s.phi_sd);
        fprintf(out, "  fragments per cycle:  %.6g (mean mass %.4g)\n", s.fragments_mean,
                s.fragments_mean > 0 ? (double)p->N / s.fragments_mean : 0.0);
        fprintf(out, "  coordination:         %.4f bonds per particle\n", s.coordination_mean);
    }
    if (p->dust_free)
        fprintf(out,
                "  dust-free:            threshold m* = %u; %lld dust particles replaced by %lld "
                "duplicated chunks\n",
                s.mstar, (long long)s.dust_removed, (long long)s.chunks_duplicated);
    if (!fs_run_is_lattice(r)) {
        fprintf(out,
                "  settling remedies:    %lld (frustrated steps, tilts, stalls, re-drops, "
                "freezes; docs/model.md §7.6)\n",
                (long long)s.remedies);
        fprintf(out,
                "  re-drops, freezes:    %lld, %lld (a frozen fragment may not be at rest; "
                "ideally 0)\n",
                (long long)s.redrops, (long long)s.freezes);
        char since[64] = "";
        if (from_cycle > 0)
            snprintf(since, sizeof since, " (cycles %" PRId64 "..%" PRId64 ", since the resume)",
                     from_cycle + 1, p->cycles);
        if (s.parallel_rounds > 0)
            fprintf(out,
                    "  parallel deposition:  %.1f fragments in flight, %.2f %% "
                    "settled again (conflicts)%s\n",
                    (double)s.parallel_computed / (double)s.parallel_rounds,
                    100.0 * (double)s.parallel_recomputed / (double)s.parallel_computed, since);
        if (s.deposit_cpu > 0)
            fprintf(out,
                    "  deposition CPU:       %.3f s on all threads, %.3f s on the critical "
                    "path%s\n",
                    s.deposit_cpu, s.deposit_critical, since);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double mib = (double)ru.ru_maxrss / 1024.0;
    fprintf(out, "  peak memory:          %.1f MiB (%.1f bytes per particle)\n", mib,
            mib * 1048576.0 / (double)p->N);
    fprintf(out,
            "  outputs:              %s/{params,cycles.csv,fragments.csv,%s%spacking.xyz,%s"
            "summary.txt,checkpoint}\n",
            p->out, p->save_initial ? "packing-0.xyz," : "",
            p->save_initial && p->vtk ? "packing-0.vtp," : "", p->vtk ? "packing.vtp," : "");
    int at = strcmp(p->save_at, "none") != 0;
    if (p->save_every > 0 || at) {
        fprintf(out, "  snapshots:            %s/packing-T.xyz%s for T =", p->out,
                p->vtk ? " (and .vtp)" : "");
        if (p->save_every > 0)
            fprintf(out, " 0, %" PRId64 ", %" PRId64 ", ... <= %" PRId64 "%s", p->save_every,
                    2 * p->save_every, p->cycles, at ? " and" : "");
        fprintf(out, "%s%s\n", at ? " " : "", at ? p->save_at : "");
    }
}

/* Print the summary and write it, atomically, to DIR/summary.txt; 0 or the
 * exit status. */
static int save_summary(fs_run *r, int64_t from_cycle)
{
    char *text = NULL;
    size_t n = 0;
    FILE *m = open_memstream(&text, &n);
    if (!m) {
        fprintf(stderr, "fragsed run: error: out of memory for the summary\n");
        return 5;
    }
    print_summary(m, r, from_cycle);
    fclose(m);
    fputs(text, stdout);
    char path[FS_PATH_MAX + 32];
    fs_path_join(path, sizeof path, fs_run_params(r)->out, "summary.txt");
    fs_error e;
    fs_status st = fs_write_atomic(path, text, n, &e);
    free(text);
    if (st) {
        fprintf(stderr, "fragsed run: error: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    return 0;
}

/* --resume of a run that was finished and summarised: nothing to do, so
 * nothing is written; its summary.txt is printed as it is.  1: done so. */
static int show_finished(fs_run *r, int quiet)
{
    char path[FS_PATH_MAX + 32];
    fs_path_join(path, sizeof path, fs_run_params(r)->out, "summary.txt");
    fs_error e;
    FILE *f = fs_open_regular(path, &e);
    if (!f)
        return 0; /* killed before its summary was written: write it now */
    char buf[4096];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0)
        fwrite(buf, 1, got, stdout);
    fclose(f);
    if (!quiet)
        fprintf(stderr, "fragsed run: %s was finished (%" PRId64 " cycles): nothing to do\n",
                fs_run_params(r)->out, fs_run_cycle(r));
    return 1;
}

/* Without --out a run goes to the default directory, fragsed-run, or, when
 * that is taken (exists and is not empty), to the first of fragsed-run-2,
 * fragsed-run-3, ... that is free.  The `out` key of a --config file is not
 * used: `--config DIR/params` reruns a job into a fresh directory. */
static void default_out(fs_params *p)
{
    char base[FS_PATH_MAX];
    fs_params q;
    fs_params_default(&q);
    snprintf(base, sizeof base, "%s", q.out);
    for (int k = 1; k < 10000; k++) {
        if (k == 1)
            snprintf(p->out, sizeof p->out, "%s", base);
        else
            snprintf(p->out, sizeof p->out, "%.4000s-%d", base, k);
        int exists = 0, empty = 0;
        fs_error e;
        if (fs_out_dir_exists(p->out, &exists, &e) || !exists ||
            (!fs_dir_empty(p->out, &empty, &e) && empty))
            return; /* free, or a problem that fs_run_create will name */
    }
}

/* Create the run, or resume it; 0 or the exit status (the message printed). */
static int open_run(fs_params *p, const struct run_opts *o, fs_run **r)
{
    fs_error e;
    fs_status st;
    if (o->resume) {
        if (o->others || o->config) {
            fprintf(stderr, "fragsed run: error: --resume takes its parameters from the "
                            "checkpoint; only --threads and --check may be given with it\n");
            return 2;
        }
        st = fs_run_resume_with(o->resume, &o->overrides, r, &e);
    } else {
        int out_given = fs_params_was_set(p, "out");
        if (o->config && fs_params_load(p, o->config, &e)) {
            fprintf(stderr, "fragsed run: error: %s\n", e.msg);
            return 2;
        }
        if (!out_given)
            default_out(p);
        st = fs_run_create(p, r, &e);
    }
    if (st) {
        fprintf(stderr, "fragsed run: error: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    return 0;
}

/* The cycles with the progress display; stops with a checkpoint on a signal. */
static int run_cycles(fs_run *r, int quiet)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    const fs_params *rp = fs_run_params(r);
    fs_error e;
    fs_status st = FS_OK;
    fs_progress pr;
    fs_progress_start(&pr, fs_run_cycle(r), rp->cycles, quiet);
    while (!fs_run_done(r)) {
        if ((st = fs_run_step(r, &e)))
            break;
        int64_t nrows;
        const fs_row *rows = fs_run_rows(r, &nrows);
        fs_progress_update(&pr, fs_run_cycle(r), rows[nrows - 1].h);
        if (stop_requested && !fs_run_done(r)) {
            fs_progress_end(&pr);
            st = fs_run_checkpoint(r, &e);
            if (!st) {
                fprintf(stderr,
                        "fragsed run: interrupted after cycle %" PRId64
                        "; checkpoint written; continue with: fragsed run --resume "
                        "%s\n",
                        fs_run_cycle(r), rp->out);
                return fs_cli_exit_code(FS_EINTERRUPT);
            }
            fprintf(stderr, "fragsed run: error: %s\n", e.msg);
            return fs_cli_exit_code(st);
        }
    }
    fs_progress_end(&pr);
    if (!st)
        st = fs_run_finish(r, &e);
    if (st) {
        fprintf(stderr, "fragsed run: error: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    return 0;
}

int fs_cmd_run(int argc, char **argv)
{
    fs_params p;
    fs_params_default(&p);
    struct run_opts o = {0};
    int code = parse_args(argc, argv, &p, &o);
    if (code >= 0)
        return code;
    fs_run *r = NULL;
    if ((code = open_run(&p, &o, &r)))
        return code;
    int finished = o.resume && fs_run_done(r);
    int64_t from_cycle = fs_run_cycle(r);
    code = run_cycles(r, o.quiet);
    if (code == 0 && !(finished && show_finished(r, o.quiet)))
        code = save_summary(r, from_cycle);
    fs_run_destroy(r);
    return code;
}
