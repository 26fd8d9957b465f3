/* plot.c: the gnuplot driver.  Figures are gnuplot scripts kept beside their
 * data, so that users can restyle them; this file writes the common preamble
 * (one script makes both the PNG and the SVG) and runs gnuplot when it is
 * installed.  A missing gnuplot is not an error: the caller reports it. */
#include "analysis.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

/* The executable to run, or NULL.  $FRAGSED_GNUPLOT overrides the search so
 * that tests (and users) can point at a specific binary or say "none". */
static const char *gnuplot_path(char *buf, size_t n)
{
    const char *env = getenv("FRAGSED_GNUPLOT");
    if (env && *env) {
        if (strcmp(env, "none") == 0)
            return NULL;
        return access(env, X_OK) == 0 ? env : NULL;
    }
    const char *path = getenv("PATH");
    if (!path)
        path = "/usr/bin:/bin";
    while (*path) {
        const char *c = strchr(path, ':');
        size_t len = c ? (size_t)(c - path) : strlen(path);
        if (len > 0 && len + 9 < n) {
            memcpy(buf, path, len);
            memcpy(buf + len, "/gnuplot", 9);
            if (access(buf, X_OK) == 0)
                return buf;
        }
        if (!c)
            break;
        path = c + 1;
    }
    return NULL;
}

int fs_plot_have_gnuplot(void)
{
    char buf[FS_PATH_MAX];
    return gnuplot_path(buf, sizeof buf) != NULL;
}

fs_status fs_plot_run(const char *dir, const char *script, int *ran, fs_error *e)
{
    char buf[FS_PATH_MAX];
    const char *gp = gnuplot_path(buf, sizeof buf);
    *ran = 0;
    if (!gp)
        return FS_OK;
    char log[FS_PATH_MAX];
    if ((size_t)snprintf(log, sizeof log, "%s/%s.log", dir, script) >= sizeof log)
        return fs_fail(e, FS_EINVAL, "path too long: %s/%s", dir, script);
    pid_t pid = fork();
    if (pid < 0)
        return fs_fail(e, FS_EIO, "cannot start gnuplot: %s", strerror(errno));
    if (pid == 0) {
        /* Child: only async-signal-safe calls until exec. */
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        int nul = open("/dev/null", O_RDONLY);
        if (nul >= 0) {
            dup2(nul, 0);
            close(nul);
        }
        if (chdir(dir) != 0)
            _exit(127);
        execl(gp, "gnuplot", script, (char *)NULL);
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR)
            return fs_fail(e, FS_EIO, "waiting for gnuplot: %s", strerror(errno));
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return fs_fail(e, FS_EIO, "gnuplot failed on %s/%s (see %s)", dir, script, log);
    *ran = 1;
    return FS_OK;
}

void fs_plot_begin(FILE *f, const char *name, int width, int height)
{
    fprintf(f,
            "# %s.gp: written by fragsed analyze; edit freely and rerun with\n"
            "#   gnuplot %s.gp\n"
            "# (run in this directory: it reads %s.dat and writes %s.png and %s.svg)\n"
            "do for [fmt in \"png svg\"] {\n"
            "  if (fmt eq \"png\") {\n"
            "    set terminal pngcairo size %d,%d enhanced font \"Sans,11\"\n"
            "  } else {\n"
            "    set terminal svg size %d,%d enhanced font \"Sans,11\" background \"white\"\n"
            "  }\n"
            "  set output \"%s.\".fmt\n"
            "  reset\n",
            name, name, name, name, name, width, height, width, height, name);
}

void fs_plot_end(FILE *f) { fprintf(f, "  unset multiplot\n  set output\n}\n"); }
