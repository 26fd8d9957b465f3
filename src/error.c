/* error.c: errors are values; this fills them. */
#include "fragsed.h"

#include <stdarg.h>

fs_status fs_fail(fs_error *e, fs_status code, const char *fmt, ...)
{
    if (e) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(e->msg, sizeof e->msg, fmt, ap);
        va_end(ap);
    }
    return code;
}
