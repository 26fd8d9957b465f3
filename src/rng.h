/* rng.h: keyed random streams.
 *
 * Every random number fragsed draws comes from a stream named by a key
 * (run seed, cycle, purpose, index).  The key is mixed into a 64-bit state with
 * the SplitMix64 finaliser (Steele, Lea & Flood, OOPSLA 2014), and the stream
 * is the SplitMix64 sequence from that state.  Because a stream depends only on
 * its key, results do not depend on the number of threads or on the order in
 * which work is scheduled, and a resumed run needs no generator state beyond
 * the cycle number.
 */
#ifndef FS_RNG_H
#define FS_RNG_H

#include "fs_assert.h"

#include <stdint.h>

/* What a stream is used for; part of the key, so streams never overlap. */
enum fs_rng_purpose {
    FS_RNG_ORDER = 1,  /* order in which the fragments of a cycle are dropped */
    FS_RNG_PLACE = 2,  /* rotation and horizontal position of one fragment */
    FS_RNG_KNIFE = 3,  /* random offset of the knife mesh in one cycle */
    FS_RNG_INIT = 4,   /* initial packing */
    FS_RNG_SETTLE = 5, /* tie-breaks and re-drops inside a settling engine */
    FS_RNG_DUST = 6,   /* dust-free variant: dust order and chunks to duplicate */
    FS_RNG_TEST = 99   /* tests */
};

typedef struct fs_rng {
    uint64_t s;
} fs_rng;

/* The SplitMix64 output function applied to x (a bijection of 64-bit words). */
static inline uint64_t fs_mix64(uint64_t x)
{
    x = (x ^ (x >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    x = (x ^ (x >> 27)) * UINT64_C(0x94D049BB133111EB);
    return x ^ (x >> 31);
}

/* The stream for key (seed, cycle, purpose, index). */
static inline fs_rng fs_rng_key(uint64_t seed, uint64_t cycle, uint64_t purpose, uint64_t index)
{
    const uint64_t g = UINT64_C(0x9E3779B97F4A7C15);
    uint64_t h = fs_mix64(seed + g);
    h = fs_mix64(h ^ (cycle + 2 * g));
    h = fs_mix64(h ^ (purpose + 3 * g));
    h = fs_mix64(h ^ (index + 4 * g));
    fs_rng r = {h};
    return r;
}

/* Next 64 random bits. */
static inline uint64_t fs_rng_next(fs_rng *r)
{
    r->s += UINT64_C(0x9E3779B97F4A7C15);
    return fs_mix64(r->s);
}

/* Uniform integer in [0, n), n >= 1, without bias: Lemire's multiply-and-
 * reject (ACM TOMACS 2019); a division only in the rare rejection branch. */
__extension__ typedef unsigned __int128 fs_u128;
static inline uint64_t fs_rng_below(fs_rng *r, uint64_t n)
{
    FS_ASSERT(n > 0); /* [0, 0) is empty; (0 - n) % n below would divide by 0 */
    fs_u128 m = (fs_u128)fs_rng_next(r) * n;
    uint64_t low = (uint64_t)m;
    if (low < n) {
        const uint64_t threshold = (0 - n) % n; /* 2^64 mod n */
        while (low < threshold) {
            m = (fs_u128)fs_rng_next(r) * n;
            low = (uint64_t)m;
        }
    }
    return (uint64_t)(m >> 64);
}

/* Uniform double in [0, 1) with 53 random bits. */
static inline double fs_rng_uniform(fs_rng *r)
{
    return (double)(fs_rng_next(r) >> 11) * 0x1.0p-53;
}

#endif
