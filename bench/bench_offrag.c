/* bench_offrag.c: the off-lattice fragmentation (fs_off_fragment, eps_c = 1e-8,
 * knives through the origin) of a packing
 * read from an extended-XYZ file, timed REPS times; reports the minimum (robust
 * against other load on the machine), the fragments and a checksum of their
 * members (equal before and after a change that must keep the cut).
 * usage: bench_offrag DIM L ELL FILE REPS THREADS */
#include "bench_util.h"

int main(int argc, char **argv)
{
    if (argc != 7) {
        fprintf(stderr, "usage: bench_offrag DIM L ELL FILE REPS THREADS\n");
        return 2;
    }
    const int dim = atoi(argv[1]), reps = atoi(argv[5]), threads = atoi(argv[6]);
    const double L = atof(argv[2]), ell = atof(argv[3]);
    fs_error e;
    fs_off pk;
    if (bench_read_packing("bench_offrag", argv[4], dim, L, &pk))
        return 1;
    const uint32_t n = pk.n;
    const double shift[3] = {0, 0, 0};
    double best = 1e9;
    uint64_t sum = 0;
    uint32_t nfrag = 0;
    for (int r = 0; r < reps; r++) {
        fs_frags fr = {0};
        double t0 = fs_now();
        if (fs_off_fragment(&pk, ell, shift, 1e-8, threads, &fr, &e)) {
            fprintf(stderr, "bench_offrag: %s\n", e.msg);
            return 1;
        }
        double t = fs_now() - t0;
        best = t < best ? t : best;
        sum = 0;
        for (uint32_t i = 0; i < n; i++)
            sum = sum * 1000003u + fr.member[i];
        nfrag = fr.nfrag;
        fs_frags_free(&fr);
    }
    printf("fragmentation: N %llu, %u fragments, member checksum %016llx, min %.4f s of %d (%d "
           "threads)\n",
           (unsigned long long)n, nfrag, (unsigned long long)sum, best, reps, threads);
    free(pk.x), free(pk.y), free(pk.z);
    return 0;
}
