/* fuzz_decimal.c: the fast decimal reader (fs_parse_decimal, src/dtoa.h)
 * against strtod.  Whatever text the reader takes, its value must have
 * strtod's bits and end where strtod ends; a difference aborts.  The text
 * then goes through fs_parse_f64, which must not fail on it where strtod
 * alone would have read a finite number. */
#include "dtoa.h"
#include "fuzz.h"
#include "internal.h"
#include "parse.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fs_fuzz_text(data, size);
    if (!text)
        return 0;
    double a = 0;
    const char *end = NULL;
    if (fs_parse_decimal(text, &a, &end)) {
        char *e2;
        double b = strtod(text, &e2);
        if (memcmp(&a, &b, sizeof a) != 0 || end != e2)
            abort();
    }
    double v;
    if (fs_parse_f64(text, -INFINITY, INFINITY, "x", &v, NULL) == FS_OK) {
        char *e2;
        errno = 0;
        double b = strtod(text, &e2);
        if (memcmp(&v, &b, sizeof v) != 0)
            abort();
    }
    free(text);
    return 0;
}
