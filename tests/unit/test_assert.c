/* test_assert.c: FS_ASSERT checks its condition when FS_ASSERTIONS is defined
 * (the sanitizer build) and aborts naming the file, line and condition; a
 * true condition passes silently. */
#define FS_ASSERTIONS 1
#include "fs_assert.h"
#include "testutil.h"

#include <signal.h>
#include <sys/wait.h>

/* Run FS_ASSERT(value) in a child; return its wait status, stderr in err. */
static int child_assert(int value, char *err, size_t n)
{
    int fd[2];
    assert_int_equal(pipe(fd), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        dup2(fd[1], 2);
        close(fd[0]);
        FS_ASSERT(value == 1);
        _exit(0);
    }
    close(fd[1]);
    ssize_t got = read(fd[0], err, n - 1);
    err[got > 0 ? got : 0] = 0;
    close(fd[0]);
    int st = 0;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    return st;
}

static void test_true_passes(void **state)
{
    (void)state;
    char err[512];
    int st = child_assert(1, err, sizeof err);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 0);
    assert_string_equal(err, "");
}

static void test_false_aborts_with_location(void **state)
{
    (void)state;
    char err[512];
    int st = child_assert(0, err, sizeof err);
    assert_true(WIFSIGNALED(st));
    assert_int_equal(WTERMSIG(st), SIGABRT);
    assert_non_null(strstr(err, "test_assert.c:"));
    assert_non_null(strstr(err, "invariant violated: value == 1"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_true_passes),
        cmocka_unit_test(test_false_aborts_with_location),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
