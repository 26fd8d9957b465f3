/* error.c: errors are values; this fills them. */
#include "fragsed.h"

#include <stdarg.h>
#include <string.h>

fs_status fs_fail(fs_error *e, fs_status code, const char *fmt, ...)
{
    if (e) {
        /* Format into a copy first: callers may pass e->msg itself as an
         * argument ("config: %s", e->msg) to prefix an inner error. */
        char buf[sizeof e->msg];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, sizeof buf, fmt, ap);
        va_end(ap);
        memcpy(e->msg, buf, sizeof buf);
    }
    return code;
}
