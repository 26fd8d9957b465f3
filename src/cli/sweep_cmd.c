/* sweep_cmd.c: `fragsed sweep`: run the jobs of a sweep on the local cores,
 * each as a child process `fragsed run` (this same binary), with one progress
 * display for the whole sweep.  A job that crashes is reported and the sweep
 * goes on; SIGINT/SIGTERM/SIGHUP are forwarded to the jobs, which write a
 * checkpoint and exit 130, and the sweep then exits 130 itself.
 *
 * The loop waits with sigtimedwait on SIGCHLD and the stop signals (blocked
 * otherwise), so a finished job is replaced at once, without polling. */
#include "cli.h"
#include "internal.h"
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
    pid_t pid;          /* 0: free */
    size_t job;
    double t0;
    fs_sweep_rows rows;
};

static void noop(int sig)
{
    (void)sig;
}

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

int fs_cmd_sweep(int argc, char **argv)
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
    char bin[FS_PATH_MAX];
    if (fs_sweep_self_bin(NULL, bin, sizeof bin, &e)) {
        fprintf(stderr, "fragsed sweep: error: %s\n", e.msg);
        return 2;
    }
    fs_sweep sw;
    int lock_fd;
    fs_status st = fs_sweep_prepare(&o, &sw, &lock_fd, &e);
    if (st) {
        fprintf(stderr, "fragsed sweep: error: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    const char *dir = o.out;
    int64_t threads = o.threads ? o.threads : (sw.threads ? sw.threads : 1);
    int64_t jobs = o.jobs ? o.jobs : fs_sweep_cores() / threads;
    if (jobs < 1)
        jobs = 1;
    for (size_t i = 0; i < sw.njobs; i++)
        if (sw.jobs[i].state != FS_SWEEP_DONE && sw.jobs[i].recorded == FS_SWEEP_RUNNING)
            fprintf(stderr, "fragsed sweep: job %s was running%s%s when the sweep stopped "
                            "(killed, or its process died); it is resumed\n",
                    sw.jobs[i].name, sw.jobs[i].where[0] ? " on " : "", sw.jobs[i].where);

    size_t *queue = malloc((sw.njobs ? sw.njobs : 1) * sizeof *queue);
    struct slot *slots = calloc((size_t)jobs, sizeof *slots);
    if (!queue || !slots) {
        fprintf(stderr, "fragsed sweep: error: out of memory\n");
        free(queue);
        free(slots);
        fs_sweep_free(&sw);
        return 5;
    }
    size_t nq = fs_sweep_queue(&sw, queue), qi = 0;
    for (size_t i = 0; i < nq; i++)
        sw.jobs[queue[i]].state = sw.jobs[queue[i]].state == FS_SWEEP_INTERRUPTED
                                      ? FS_SWEEP_INTERRUPTED
                                      : FS_SWEEP_PENDING;

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = noop;
    sigemptyset(&sa.sa_mask);
    int sigs[] = {SIGCHLD, SIGINT, SIGTERM, SIGHUP};
    sigset_t set, old;
    sigemptyset(&set);
    for (size_t i = 0; i < 4; i++) {
        sigaction(sigs[i], &sa, NULL);
        sigaddset(&set, sigs[i]);
    }
    sigprocmask(SIG_BLOCK, &set, &old);

    char host[64] = "localhost";
    gethostname(host, sizeof host - 1);
    int tty = isatty(2) && !o.quiet;
    double t0 = fs_now(), last_line = 0;
    fs_sweep_tally t;
    memset(&t, 0, sizeof t);
    t.work_done0 = work_done(dir, &sw, slots, 0);
    /* Resumed jobs have part of their work done already. */
    for (size_t i = 0; i < sw.njobs; i++)
        if (sw.jobs[i].state != FS_SWEEP_DONE) {
            fs_sweep_rows rc = {0};
            t.work_done0 += sw.jobs[i].work * fs_sweep_job_fraction(dir, &sw.jobs[i], &rc);
        }
    int stop = 0, io_error = 0, dirty = 1;
    size_t nrunning = 0;
    for (;;) {
        /* Fill the free slots. */
        for (size_t s = 0; s < (size_t)jobs && !stop && qi < nq; s++) {
            if (slots[s].pid)
                continue;
            size_t k = queue[qi++];
            fs_sweep_job *j = &sw.jobs[k];
            int resumed;
            pid_t pid;
            if (fs_sweep_spawn(bin, dir, j, threads, &pid, &resumed, &e)) {
                fprintf(stderr, "%sfragsed sweep: job %s not started: %s\n", tty ? "\r\033[K" : "",
                        j->name, e.msg);
                j->state = FS_SWEEP_FAILED;
                j->exit_code = -1;
                dirty = 1;
                continue;
            }
            slots[s] = (struct slot){.pid = pid, .job = k, .t0 = fs_now()};
            j->state = FS_SWEEP_RUNNING;
            snprintf(j->where, sizeof j->where, "%s:pid%ld", host, (long)pid);
            nrunning++;
            dirty = 1;
            if (!o.quiet && !tty)
                fprintf(stderr, "fragsed sweep: %s %s\n", resumed ? "resuming" : "starting",
                        j->name);
        }
        if (dirty) {
            if (fs_sweep_write_status(dir, &sw, &e) && !io_error) {
                fprintf(stderr, "fragsed sweep: error: %s\n", e.msg);
                io_error = 1;
            }
            dirty = 0;
        }
        if (nrunning == 0 && (stop || qi >= nq))
            break;
        double now = fs_now();
        if (!o.quiet && (tty || now - last_line >= 30)) {
            tally(&sw, &t);
            t.elapsed = now - t0;
            t.work_done = work_done(dir, &sw, slots, (size_t)jobs);
            char line[512];
            fs_sweep_progress_text(&t, line, sizeof line);
            fprintf(stderr, tty ? "\r%s\033[K" : "%s\n", line);
            last_line = now;
        }
        struct timespec to = {tty ? 0 : 5, tty ? 500000000L : 0};
        int sig = sigtimedwait(&set, NULL, &to);
        if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP) {
            /* Forward: each job finishes its cycle, writes a checkpoint, exits 130. */
            if (!stop && !o.quiet)
                fprintf(stderr, "%sfragsed sweep: stopping: the running jobs write their "
                                "checkpoints\n", tty ? "\r\033[K" : "");
            stop = sig;
            for (size_t s = 0; s < (size_t)jobs; s++)
                if (slots[s].pid)
                    kill(slots[s].pid, sig == SIGHUP ? SIGTERM : sig);
        }
        /* Reap whatever ended (SIGCHLD or not: a timeout costs one waitpid). */
        int wst;
        pid_t pid;
        while ((pid = waitpid(-1, &wst, WNOHANG)) > 0) {
            size_t s = 0;
            while (s < (size_t)jobs && slots[s].pid != pid)
                s++;
            if (s == (size_t)jobs)
                continue;
            fs_sweep_job *j = &sw.jobs[slots[s].job];
            j->seconds = fs_now() - slots[s].t0;
            j->exit_code = WIFEXITED(wst) ? WEXITSTATUS(wst) : -WTERMSIG(wst);
            slots[s].pid = 0;
            nrunning--;
            dirty = 1;
            const char *clear = tty ? "\r\033[K" : "";
            if (j->exit_code == 0 && fs_sweep_job_disk(dir, j) == FS_SWEEP_DISK_FINISHED) {
                j->state = FS_SWEEP_DONE;
                if (!o.quiet && !tty)
                    fprintf(stderr, "fragsed sweep: done %s (%.1f s)\n", j->name, j->seconds);
            } else if (j->exit_code == 130 ||
                       (stop && WIFSIGNALED(wst) && (WTERMSIG(wst) == SIGINT ||
                                                     WTERMSIG(wst) == SIGTERM))) {
                j->state = FS_SWEEP_INTERRUPTED;
            } else {
                j->state = FS_SWEEP_FAILED;
                char tail[512];
                fs_sweep_log_tail(dir, j, tail, sizeof tail);
                if (j->exit_code < 0)
                    fprintf(stderr, "%sfragsed sweep: job %s failed: killed by signal %d; log "
                                    "%s/sweep/log/%s.log%s%s\n", clear, j->name, -j->exit_code,
                            dir, j->name, tail[0] ? ": " : "", tail);
                else
                    fprintf(stderr, "%sfragsed sweep: job %s failed (exit %d); log "
                                    "%s/sweep/log/%s.log%s%s\n", clear, j->name, j->exit_code,
                            dir, j->name, tail[0] ? ": " : "", tail);
            }
        }
    }
    sigprocmask(SIG_SETMASK, &old, NULL);
    tally(&sw, &t);
    t.elapsed = fs_now() - t0;
    if (tty)
        fputc('\n', stderr);
    int code;
    if (stop || t.interrupted) {
        fprintf(stderr, "fragsed sweep: interrupted: %zu of %zu jobs done, %zu interrupted "
                        "(checkpoints written), %zu failed, %zu not started; continue with: "
                        "fragsed sweep --resume %s\n", t.done, t.total, t.interrupted, t.failed,
                t.total - t.done - t.interrupted - t.failed, dir);
        code = 130;
    } else if (t.failed) {
        fprintf(stderr, "fragsed sweep: %zu of %zu jobs failed (DIR/sweep/status.tsv); after a "
                        "fix, 'fragsed sweep --resume %s' reruns them\n", t.failed, t.total, dir);
        code = 1;
    } else {
        if (!o.quiet)
            fprintf(stderr, "fragsed sweep: all %zu jobs done in %.1f s (%lld at a time, %lld "
                            "thread(s) each); run directories %s/NAME\n", t.total, t.elapsed,
                    (long long)jobs, (long long)threads, dir);
        code = io_error ? 3 : 0;
    }
    free(queue);
    free(slots);
    fs_sweep_free(&sw);
    close(lock_fd);
    return code;
}
