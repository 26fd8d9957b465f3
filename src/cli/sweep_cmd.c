/* sweep_cmd.c: `fragsed sweep`: run the jobs of a sweep on the local cores,
 * each as a child process `fragsed run` (this same binary), with one progress
 * display for the whole sweep.  A job that crashes is reported and the sweep
 * goes on; SIGINT/SIGTERM/SIGHUP are forwarded to the jobs, which write a
 * checkpoint and exit 130, and the sweep then exits 130 itself.
 *
 * The loop waits with sigtimedwait on SIGCHLD and the stop signals (blocked
 * otherwise), so a finished job is replaced at once, without polling. */
#include "cli.h"
#include "fault.h"
#include "internal.h"
#include "options.h"
#include "sweep/sweep.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

struct slot {
    pid_t pid; /* 0: free */
    size_t job;
    double t0;
    fs_sweep_rows rows;
};

static void noop(int sig) { (void)sig; }

/* Work done so far: finished jobs whole, running or stopped ones by rows. */
static double work_done(const char *dir, fs_sweep *sw, struct slot *slots, size_t nslots)
{
    double w = 0;
    for (size_t i = 0; i < sw->njobs; i++)
        if (sw->jobs[i].state == FS_SWEEP_DONE)
            w += sw->jobs[i].work;
    for (size_t s = 0; s < nslots; s++)
        if (slots[s].pid)
            w += sw->jobs[slots[s].job].work *
                 fs_sweep_job_fraction(dir, &sw->jobs[slots[s].job], &slots[s].rows);
    return w;
}

static void tally(const fs_sweep *sw, fs_sweep_tally *t)
{
    t->total = sw->njobs;
    t->done = t->running = t->failed = t->interrupted = 0;
    t->work_total = 0;
    for (size_t i = 0; i < sw->njobs; i++) {
        const fs_sweep_job *j = &sw->jobs[i];
        t->work_total += j->work;
        t->done += j->state == FS_SWEEP_DONE;
        t->running += j->state == FS_SWEEP_RUNNING;
        t->failed += j->state == FS_SWEEP_FAILED;
        t->interrupted += j->state == FS_SWEEP_INTERRUPTED;
    }
}

/* The state of one local sweep: the jobs, the queue, the slots that run
 * them, the signals waited for, and what the progress line needs. */
struct local {
    const char *dir;
    char bin[FS_PATH_MAX];
    fs_sweep sw;
    int lock_fd;
    int64_t threads, jobs;
    size_t *queue, nq, qi;
    struct slot *slots;
    size_t nrunning;
    sigset_t set, old;
    char host[64];
    int tty, quiet, stop, io_error, dirty;
    int64_t done_here, done_recorded; /* jobs done in this process; of which in status.tsv */
    double t0, last_line;
    fs_sweep_tally t;
};

/* Parse, prepare the sweep directory, size the slots.  -1: go on; else the
 * exit status (the message printed). */
static int setup(struct local *L, int argc, char **argv)
{
    fs_sweep_opts o;
    fs_error e;
    if (fs_sweep_opts_parse(argc, argv, &o, &e)) {
        fprintf(stderr, "fragsed sweep: error: %s\n", e.msg);
        return 2;
    }
    if (o.help) {
        fs_sweep_help(stdout, "fragsed");
        return 0;
    }
    if (fs_sweep_self_bin(NULL, L->bin, sizeof L->bin, &e)) {
        fprintf(stderr, "fragsed sweep: error: %s\n", e.msg);
        return 2;
    }
    fs_status st = fs_sweep_prepare(&o, &L->sw, &L->lock_fd, &e);
    if (st) {
        fprintf(stderr, "fragsed sweep: error: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    fs_sweep *sw = &L->sw;
    L->dir = o.out;
    L->quiet = o.quiet;
    L->threads = o.threads ? o.threads : (sw->threads ? sw->threads : 1);
    L->jobs = o.jobs ? o.jobs : fs_sweep_cores() / L->threads;
    if (L->jobs < 1)
        L->jobs = 1;
    for (size_t i = 0; i < sw->njobs; i++)
        if (sw->jobs[i].state != FS_SWEEP_DONE && sw->jobs[i].recorded == FS_SWEEP_RUNNING)
            fprintf(stderr,
                    "fragsed sweep: job %s was running%s%s when the sweep stopped "
                    "(killed, or its process died); it is resumed\n",
                    sw->jobs[i].name, sw->jobs[i].where[0] ? " on " : "", sw->jobs[i].where);
    L->queue = malloc((sw->njobs ? sw->njobs : 1) * sizeof *L->queue);
    L->slots = calloc((size_t)L->jobs, sizeof *L->slots);
    if (!L->queue || !L->slots) {
        fprintf(stderr, "fragsed sweep: error: out of memory\n");
        free(L->queue);
        free(L->slots);
        fs_sweep_free(sw);
        return 5;
    }
    L->nq = fs_sweep_queue(sw, L->queue);
    for (size_t i = 0; i < L->nq; i++)
        sw->jobs[L->queue[i]].state = sw->jobs[L->queue[i]].state == FS_SWEEP_INTERRUPTED
                                          ? FS_SWEEP_INTERRUPTED
                                          : FS_SWEEP_PENDING;
    return -1;
}

/* Block SIGCHLD and the stop signals: the loop takes them with sigtimedwait. */
static void block_signals(struct local *L)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = noop;
    sigemptyset(&sa.sa_mask);
    int sigs[] = {SIGCHLD, SIGINT, SIGTERM, SIGHUP};
    sigemptyset(&L->set);
    for (size_t i = 0; i < 4; i++) {
        sigaction(sigs[i], &sa, NULL);
        sigaddset(&L->set, sigs[i]);
    }
    sigprocmask(SIG_BLOCK, &L->set, &L->old);
}

static void fill_slots(struct local *L)
{
    fs_error e;
    for (size_t s = 0; s < (size_t)L->jobs && !L->stop && L->qi < L->nq; s++) {
        if (L->slots[s].pid)
            continue;
        size_t k = L->queue[L->qi++];
        fs_sweep_job *j = &L->sw.jobs[k];
        int resumed;
        pid_t pid;
        if (fs_sweep_spawn(L->bin, L->dir, j, L->threads, &pid, &resumed, &e)) {
            fprintf(stderr, "%sfragsed sweep: job %s not started: %s\n", L->tty ? "\r\033[K" : "",
                    j->name, e.msg);
            j->state = FS_SWEEP_FAILED;
            j->exit_code = -1;
            L->dirty = 1;
            continue;
        }
        L->slots[s] = (struct slot){.pid = pid, .job = k, .t0 = fs_now()};
        j->state = FS_SWEEP_RUNNING;
        snprintf(j->where, sizeof j->where, "%s:pid%ld", L->host, (long)pid);
        L->nrunning++;
        L->dirty = 1;
        if (!L->quiet && !L->tty)
            fprintf(stderr, "fragsed sweep: %s %s\n", resumed ? "resuming" : "starting", j->name);
    }
}

static void show_progress(struct local *L)
{
    double now = fs_now();
    if (L->quiet || (!L->tty && now - L->last_line < 30))
        return;
    tally(&L->sw, &L->t);
    L->t.elapsed = now - L->t0;
    L->t.work_done = work_done(L->dir, &L->sw, L->slots, (size_t)L->jobs);
    char line[512];
    fs_sweep_progress_text(&L->t, line, sizeof line);
    fprintf(stderr, L->tty ? "\r%s\033[K" : "%s\n", line);
    L->last_line = now;
}

/* Wait for a child or a stop signal; forward a stop signal to the jobs. */
static void wait_signal(struct local *L)
{
    struct timespec to = {L->tty ? 0 : 5, L->tty ? 500000000L : 0};
    int sig = sigtimedwait(&L->set, NULL, &to);
    if (sig != SIGINT && sig != SIGTERM && sig != SIGHUP)
        return;
    /* Forward: each job finishes its cycle, writes a checkpoint, exits 130. */
    if (!L->stop && !L->quiet)
        fprintf(stderr,
                "%sfragsed sweep: stopping: the running jobs write their "
                "checkpoints\n",
                L->tty ? "\r\033[K" : "");
    L->stop = sig;
    for (size_t s = 0; s < (size_t)L->jobs; s++)
        if (L->slots[s].pid)
            kill(L->slots[s].pid, sig == SIGHUP ? SIGTERM : sig);
}

/* The state of job j whose process ended with wait status wst. */
static void job_ended(struct local *L, fs_sweep_job *j, int wst)
{
    const char *clear = L->tty ? "\r\033[K" : "";
    if (j->exit_code == 0 && fs_sweep_job_disk(L->dir, j) == FS_SWEEP_DISK_FINISHED) {
        j->state = FS_SWEEP_DONE;
        L->done_here++;
        if (!L->quiet && !L->tty)
            fprintf(stderr, "fragsed sweep: done %s (%.1f s)\n", j->name, j->seconds);
    } else if (j->exit_code == 130 || (L->stop && WIFSIGNALED(wst) &&
                                       (WTERMSIG(wst) == SIGINT || WTERMSIG(wst) == SIGTERM))) {
        j->state = FS_SWEEP_INTERRUPTED;
    } else {
        j->state = FS_SWEEP_FAILED;
        char tail[512];
        fs_sweep_log_tail(L->dir, j, tail, sizeof tail);
        if (j->exit_code < 0)
            fprintf(stderr,
                    "%sfragsed sweep: job %s failed: killed by signal %d; log "
                    "%s/sweep/log/%s.log%s%s\n",
                    clear, j->name, -j->exit_code, L->dir, j->name, tail[0] ? ": " : "", tail);
        else
            fprintf(stderr,
                    "%sfragsed sweep: job %s failed (exit %d); log "
                    "%s/sweep/log/%s.log%s%s\n",
                    clear, j->name, j->exit_code, L->dir, j->name, tail[0] ? ": " : "", tail);
    }
}

/* Reap whatever ended (SIGCHLD or not: a timeout costs one waitpid). */
static void reap(struct local *L)
{
    int wst;
    pid_t pid;
    while ((pid = waitpid(-1, &wst, WNOHANG)) > 0) {
        size_t s = 0;
        while (s < (size_t)L->jobs && L->slots[s].pid != pid)
            s++;
        if (s == (size_t)L->jobs)
            continue;
        fs_sweep_job *j = &L->sw.jobs[L->slots[s].job];
        j->seconds = fs_now() - L->slots[s].t0;
        j->exit_code = WIFEXITED(wst) ? WEXITSTATUS(wst) : -WTERMSIG(wst);
        L->slots[s].pid = 0;
        L->nrunning--;
        L->dirty = 1;
        job_ended(L, j, wst);
    }
}

/* The closing message and the exit status. */
static int finish(struct local *L)
{
    fs_sweep_tally *t = &L->t;
    tally(&L->sw, t);
    t->elapsed = fs_now() - L->t0;
    if (L->tty)
        fputc('\n', stderr);
    if (L->stop || t->interrupted) {
        fprintf(stderr,
                "fragsed sweep: interrupted: %zu of %zu jobs done, %zu interrupted "
                "(checkpoints written), %zu failed, %zu not started; continue with: "
                "fragsed sweep --resume %s\n",
                t->done, t->total, t->interrupted, t->failed,
                t->total - t->done - t->interrupted - t->failed, L->dir);
        return 130;
    }
    if (t->failed) {
        fprintf(stderr,
                "fragsed sweep: %zu of %zu jobs failed (DIR/sweep/status.tsv); after a "
                "fix, 'fragsed sweep --resume %s' reruns them\n",
                t->failed, t->total, L->dir);
        return 1;
    }
    if (!L->quiet)
        fprintf(stderr,
                "fragsed sweep: all %zu jobs done in %.1f s (%lld at a time, %lld "
                "thread(s) each); run directories %s/NAME\n",
                t->total, t->elapsed, (long long)L->jobs, (long long)L->threads, L->dir);
    return L->io_error ? 3 : 0;
}

size_t fs_sweep_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.n = 0};
    t[0].opt = fs_sweep_options(&t[0].n);
    return 1;
}

int fs_cmd_sweep(int argc, char **argv)
{
    struct local L;
    memset(&L, 0, sizeof L);
    int code = setup(&L, argc, argv);
    if (code >= 0)
        return code;
    block_signals(&L);
    snprintf(L.host, sizeof L.host, "localhost");
    gethostname(L.host, sizeof L.host - 1);
    L.tty = isatty(2) && !L.quiet;
    L.t0 = fs_now();
    L.t.work_done0 = work_done(L.dir, &L.sw, L.slots, 0);
    /* Resumed jobs have part of their work done already. */
    for (size_t i = 0; i < L.sw.njobs; i++)
        if (L.sw.jobs[i].state != FS_SWEEP_DONE) {
            fs_sweep_rows rc = {0};
            L.t.work_done0 += L.sw.jobs[i].work * fs_sweep_job_fraction(L.dir, &L.sw.jobs[i], &rc);
        }
    fs_error e;
    L.dirty = 1;
    for (;;) {
        fill_slots(&L);
        if (L.dirty) {
            if (fs_sweep_write_status(L.dir, &L.sw, &e) && !L.io_error) {
                fprintf(stderr, "fragsed sweep: error: %s\n", e.msg);
                L.io_error = 1;
            }
            L.dirty = 0;
            while (L.done_recorded < L.done_here)
                fs_fault_point("sweep.job-done", ++L.done_recorded);
        }
        if (L.nrunning == 0 && (L.stop || L.qi >= L.nq))
            break;
        show_progress(&L);
        wait_signal(&L);
        reap(&L);
    }
    sigprocmask(SIG_SETMASK, &L.old, NULL);
    code = finish(&L);
    free(L.queue);
    free(L.slots);
    fs_sweep_free(&L.sw);
    close(L.lock_fd);
    return code;
}
