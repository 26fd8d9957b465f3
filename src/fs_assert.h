/* fs_assert.h: invariant checks for debug and sanitizer builds.
 *
 * FS_ASSERT(cond) states an invariant that the code relies on (an index in
 * range, an offset table that never decreases, a fragment that does not
 * overlap its support).  It costs nothing in release builds; builds with
 * FS_ASSERTIONS defined (the sanitizer build, see CMakeLists.txt) check it and
 * abort with the file, line and condition, so a broken invariant shows where
 * it broke instead of as wrong numbers later.  It is not for bad input: input
 * errors are fs_status values with a message.
 */
#ifndef FS_ASSERT_H
#define FS_ASSERT_H

#ifdef FS_ASSERTIONS
#include <stdio.h>
#include <stdlib.h>
#define FS_ASSERT(cond)                                                                            \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: invariant violated: %s\n", __FILE__, __LINE__, #cond);         \
            abort();                                                                               \
        }                                                                                          \
    } while (0)
#else
#define FS_ASSERT(cond) ((void)sizeof(!(cond)))
#endif

#endif
