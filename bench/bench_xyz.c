/* bench_xyz.c: reading and writing a packing file, each timed REPS times
 * (the minimum: robust against other load on the machine).  Reading is
 * fs_xyz_read of FILE (the numbers by fs_parse_f64); writing is fs_xyz_write
 * of the positions read, into a temporary file.  Prints a checksum of the
 * positions' bits, equal for two builds that read the same values.
 * usage: bench_xyz FILE REPS */
#include "internal.h"
#include "xyz.h"

#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: bench_xyz FILE REPS\n");
        return 2;
    }
    const int reps = atoi(argv[2]);
    double tread = 1e300, twrite = 1e300;
    uint64_t sum = 0, n = 0;
    for (int r = 0; r < reps; r++) {
        fs_error e;
        FILE *f = fopen(argv[1], "rb");
        if (!f || fs_xyz_read_count(f, argv[1], 1, UINT32_MAX - 1, &n, &e) ||
            fseek(f, 0, SEEK_SET)) {
            fprintf(stderr, "bench_xyz: cannot read %s\n", argv[1]);
            return 1;
        }
        const fs_xyz_rules rules = {n, n, NULL};
        fs_xyz x;
        double t0 = fs_now();
        fs_status rc = fs_xyz_read(f, argv[1], &rules, &x, &e);
        double t1 = fs_now();
        fclose(f);
        if (rc) {
            fprintf(stderr, "bench_xyz: %s\n", e.msg);
            return 1;
        }
        tread = t1 - t0 < tread ? t1 - t0 : tread;
        sum = 0;
        for (uint64_t i = 0; i < 3 * n; i++) {
            uint64_t b;
            memcpy(&b, &x.pos[i], sizeof b);
            sum = sum * 1099511628211ULL + b;
        }
        FILE *o = tmpfile();
        if (!o) {
            fprintf(stderr, "bench_xyz: no temporary file\n");
            return 1;
        }
        const fs_xyz_header h = {.n = n, .dim = 3, .cell = {1, 1, 1}};
        t0 = fs_now();
        rc = fs_xyz_write(o, &h, x.pos);
        fflush(o);
        t1 = fs_now();
        fclose(o);
        fs_xyz_free(&x);
        if (rc) {
            fprintf(stderr, "bench_xyz: the write failed\n");
            return 1;
        }
        twrite = t1 - t0 < twrite ? t1 - t0 : twrite;
    }
    printf("particles %llu  read %.4f s (%.3g numbers/s)  write %.4f s  checksum %016llx\n",
           (unsigned long long)n, tread, 3.0 * (double)n / tread, twrite, (unsigned long long)sum);
    return 0;
}
