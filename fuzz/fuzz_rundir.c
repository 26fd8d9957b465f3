/* fuzz_rundir.c: the run-directory reader of `fragsed analyze` (params,
 * cycles.csv, fragments.csv).  The input is cycles.csv, or cycles.csv and
 * fragments.csv separated by a line "--\n"; params is a fixed small 2D
 * lattice run whose cycles the rows must match. */
#include "analysis/analysis.h"
#include "fuzz.h"

#include <stdlib.h>
#include <string.h>

static const char params[] = "model = lattice2d\nL = 16\nell = 4\nN = 64\ncycles = 4\n"
                             "seed = 1\ninit = dense\nsteady-from = 2\n";
static const char fragments[] = "m,count\n1,10\n2,5\n4,3\n";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *sep = NULL;
    for (size_t i = 0; i + 3 <= size; i++)
        if ((i == 0 || data[i - 1] == '\n') && !memcmp(data + i, "--\n", 3)) {
            sep = data + i;
            break;
        }
    fs_fuzz_file("params", (const uint8_t *)params, sizeof params - 1);
    if (sep) {
        fs_fuzz_file("cycles.csv", data, (size_t)(sep - data));
        fs_fuzz_file("fragments.csv", sep + 3, size - (size_t)(sep + 3 - data));
    } else {
        fs_fuzz_file("cycles.csv", data, size);
        fs_fuzz_file("fragments.csv", (const uint8_t *)fragments, sizeof fragments - 1);
    }
    fs_an_run r;
    fs_error e;
    memset(&r, 0, sizeof r);
    if (fs_an_run_load(fs_fuzz_dir(), &r, &e) == FS_OK)
        fs_an_run_free(&r);
    return 0;
}
