/* dtoa.c: the shortest round-trip decimal of a double (dtoa.h).
 *
 * Fast path, for normal doubles with 1e-4 <= |v| < 1e16 (every coordinate of
 * a packing): v = m 2^e, and the doubles that read back as v are those in the
 * rounding interval between the midpoints (4m - d) 2^(e-2) and (4m + 2) 2^(e-2)
 * (d = 1 below a power of two, else 2; the midpoints themselves belong to v
 * when m is even, as strtod rounds ties to even).  Scaled by 10^j so that v
 * has 17 or 18 integer digits, the endpoints and 2v are Y 10^j / 2^s with
 * Y < 2^56, 10^j < 2^70 and 1 <= s < 128: exact in 128-bit integers, the
 * division a shift, the remainder its low bits.  The interval (wider than 1
 * at that scale) holds integers; the shortest decimal is the integer in it
 * with the most trailing zeros, found by dividing both ends by 10 while an
 * integer remains between them, and of the candidates at that level the one
 * nearest to v is taken (ties to even).
 *
 * Elsewhere (subnormals, tiny and huge magnitudes) a slower exact path: for
 * P = 1, 2, ..., 17 digits, printf's correctly rounded P-digit decimal of v
 * and its P-digit neighbour on the other side of v; the first that strtod
 * reads back as v is the answer (if any P-digit decimal lies in the rounding
 * interval, the nearest one is one of these two). */
#include "dtoa.h"

#include "pow5.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

__extension__ typedef unsigned __int128 u128;

static const uint64_t pow10_u64[20] = {1ULL,
                                       10ULL,
                                       100ULL,
                                       1000ULL,
                                       10000ULL,
                                       100000ULL,
                                       1000000ULL,
                                       10000000ULL,
                                       100000000ULL,
                                       1000000000ULL,
                                       10000000000ULL,
                                       100000000000ULL,
                                       1000000000000ULL,
                                       10000000000000ULL,
                                       100000000000000ULL,
                                       1000000000000000ULL,
                                       10000000000000000ULL,
                                       100000000000000000ULL,
                                       1000000000000000000ULL,
                                       10000000000000000000ULL};

/* The digit pairs 00 to 99. */
static const char pairs[201] = "00010203040506070809101112131415161718192021222324"
                               "25262728293031323334353637383940414243444546474849"
                               "50515253545556575859606162636465666768697071727374"
                               "75767778798081828384858687888990919293949596979899";

/* The n lowest decimal digits of v < 10^n (leading zeros included), ending
 * just before end: two at a time, in 32-bit arithmetic (a 64-bit division by
 * 100 costs a wide multiply per pair). */
static void digits32(char *end, uint32_t v, int n)
{
    while (n >= 2) {
        uint32_t r = v % 100;
        v /= 100;
        end -= 2;
        memcpy(end, pairs + 2 * r, 2);
        n -= 2;
    }
    if (n)
        end[-1] = (char)('0' + v);
}

/* The text of the decimal D 10^E (D > 0 without trailing zeros, nd digits),
 * sign first, in the layout of dtoa.h. */
static int layout(char *buf, int neg, uint64_t D, int nd, int E)
{
    char dg[24];
    /* the digits in blocks of eight from the right, each block in 32 bits */
    int left = nd;
    while (left > 8) {
        uint64_t q = D / 100000000;
        digits32(dg + left, (uint32_t)(D - q * 100000000), 8);
        D = q;
        left -= 8;
    }
    digits32(dg + left, (uint32_t)D, left);
    char *p = buf;
    if (neg)
        *p++ = '-';
    int X = E + nd - 1; /* exponent of the leading digit */
    if (X >= -4 && X < 17) {
        if (X < 0) {
            *p++ = '0';
            *p++ = '.';
            for (int i = 0; i < -X - 1; i++)
                *p++ = '0';
            memcpy(p, dg, (size_t)nd);
            p += nd;
        } else if (nd <= X + 1) {
            memcpy(p, dg, (size_t)nd);
            p += nd;
            for (int i = 0; i < X + 1 - nd; i++)
                *p++ = '0';
        } else {
            memcpy(p, dg, (size_t)X + 1);
            p += X + 1;
            *p++ = '.';
            memcpy(p, dg + X + 1, (size_t)(nd - X - 1));
            p += nd - X - 1;
        }
    } else {
        *p++ = dg[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, dg + 1, (size_t)nd - 1);
            p += nd - 1;
        }
        *p++ = 'e';
        *p++ = X < 0 ? '-' : '+';
        int ax = X < 0 ? -X : X;
        if (ax >= 100)
            *p++ = (char)('0' + ax / 100);
        *p++ = (char)('0' + ax / 10 % 10);
        *p++ = (char)('0' + ax % 10);
    }
    *p = 0;
    return (int)(p - buf);
}

/* Decimal digits of D > 0: about log2(D) log10(2), then one comparison. */
static int ndigits(uint64_t D)
{
    int l2 = 63 - __builtin_clzll(D);
    int t = (l2 + 1) * 1233 >> 12; /* 1233 / 4096 ~ log10(2) */
    return t + (t < 20 && D >= pow10_u64[t]);
}

/* The fast path for a = |v| (normal, 1e-4 <= a < 1e16): the digits D without
 * trailing zeros and the exponent *E of the last one. */
static uint64_t shortest_fast(uint64_t bits, int *E)
{
    int be = (int)(bits >> 52 & 0x7ff);
    uint64_t m = (bits & ((UINT64_C(1) << 52) - 1)) | (UINT64_C(1) << 52);
    int e = be - 1075; /* a = m 2^e */
    int s = 2 - e;     /* 1 <= s <= 66 here */
    int e2 = be - 1023;
    /* k = floor(e2 log10 2) (78913 / 2^18 ~ log10 2, exact for |e2| < 1000):
     * k <= floor(log10 a) <= k + 1 */
    int k = e2 >= 0 ? (e2 * 78913) >> 18 : -((-e2 * 78913 + (1 << 18) - 1) >> 18);
    int j = 16 - k; /* 2 <= j <= 21 */
    u128 p10 = j <= 19 ? (u128)pow10_u64[j] : (u128)pow10_u64[19] * pow10_u64[j - 19];
    uint64_t delta = (bits & ((UINT64_C(1) << 52) - 1)) == 0 && be > 1 ? 1 : 2;
    u128 hi = (u128)(4 * m + 2) * p10, lo = (u128)(4 * m - delta) * p10, v2 = (u128)(4 * m) * p10;
    u128 mask = ((u128)1 << s) - 1;
    int incl = (m & 1) == 0;
    uint64_t b = (uint64_t)(hi >> s), a = (uint64_t)(lo >> s);
    if ((hi & mask) == 0 && !incl)
        b--;
    if ((lo & mask) != 0 || !incl)
        a++;
    uint64_t W = (uint64_t)(v2 >> (s - 1)); /* floor(2 v 10^j) */
    int wexact = (v2 & (mask >> 1)) == 0;
    int t = 0;
    for (;;) {
        uint64_t na = (a + 9) / 10, nb = b / 10;
        if (na > nb)
            break;
        a = na;
        b = nb;
        t++;
    }
    /* q = W / (2 unit); the usual levels by constant divisors (a multiply,
     * where a division by a variable takes tens of cycles) */
    uint64_t unit = pow10_u64[t], q;
    switch (t) {
    case 0: q = W / 2; break;
    case 1: q = W / 20; break;
    case 2: q = W / 200; break;
    case 3: q = W / 2000; break;
    default: q = W / (2 * unit); break;
    }
    uint64_t rem = W - q * (2 * unit);
    if (rem > unit || (rem == unit && !wexact))
        q++;
    else if (rem == unit)
        q += q & 1; /* an exact tie: the even one */
    if (q < a)
        q = a;
    if (q > b)
        q = b;
    *E = t - j;
    return q;
}

/* Does the text read back as x? */
static int reads_back(const char *txt, double x)
{
    double y = strtod(txt, NULL);
    return memcmp(&x, &y, sizeof x) == 0;
}

/* The slow exact path for a = |v| > 0 (any finite double). */
static uint64_t shortest_slow(double a, int *E)
{
    char tmp[40];
    for (int P = 1; P < 17; P++) {
        snprintf(tmp, sizeof tmp, "%.*e", P - 1, a);
        /* d.ddd...e+XX: the P digits as an integer, and the exponent */
        uint64_t D = (uint64_t)(tmp[0] - '0');
        int i = 1;
        if (tmp[1] == '.')
            for (i = 2; tmp[i] != 'e'; i++)
                D = 10 * D + (uint64_t)(tmp[i] - '0');
        int X = atoi(tmp + i + 1), e10 = X - (P - 1);
        if (reads_back(tmp, a)) {
            *E = e10;
            return D;
        }
        /* the P-digit neighbour on the other side of a */
        uint64_t N = D;
        int eN = e10;
        if (strtod(tmp, NULL) < a) {
            N++;
            if (N == pow10_u64[P]) {
                N /= 10;
                eN++;
            }
        } else {
            N--;
            if (N < pow10_u64[P - 1]) {
                N = pow10_u64[P] - 1;
                eN--;
            }
        }
        snprintf(tmp, sizeof tmp, "%llue%d", (unsigned long long)N, eN);
        if (N > 0 && reads_back(tmp, a)) {
            *E = eN;
            return N;
        }
    }
    snprintf(tmp, sizeof tmp, "%.16e", a);
    uint64_t D = (uint64_t)(tmp[0] - '0');
    int i;
    for (i = 2; tmp[i] != 'e'; i++)
        D = 10 * D + (uint64_t)(tmp[i] - '0');
    *E = atoi(tmp + i + 1) - 16;
    return D;
}

int fs_fmt_double(double v, char buf[32])
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    int neg = (int)(bits >> 63);
    if (!isfinite(v))
        return snprintf(buf, 32, "%g", v);
    if (v == 0) {
        memcpy(buf, neg ? "-0" : "0", (size_t)(2 + neg));
        return 1 + neg;
    }
    double a = fabs(v);
    int E;
    uint64_t D = a >= 1e-4 && a < 1e16 ? shortest_fast(bits, &E) : shortest_slow(a, &E);
    while (D % 10 == 0) {
        D /= 10;
        E++;
    }
    return layout(buf, neg, D, ndigits(D), E);
}

/* ------------------------------------------------------------ reading */

/* The decimal w 10^q (w > 0) as a double: exact, or 0 when this path cannot
 * tell (the caller asks strtod).  Round to nearest, ties to even: the
 * project never changes the rounding mode.
 *
 * Short ones (w <= 2^53, |q| <= 22): w and 10^|q| are exact doubles, so one
 * correctly rounded product or quotient is the nearest double (Clinger's fast
 * path; only where doubles are evaluated as doubles, FLT_EVAL_METHOD 0).
 *
 * The others: with W = w 2^lz in [2^63, 2^64) and 5^q = (T + d) 2^(f - 127)
 * from pow5.h (0 <= d < 1), w 10^q = W (T + d) 2^(f - 127 + q - lz).  The
 * 192-bit product P = W T lies below the exact W (T + d) by less than
 * W < 2^64; the code keeps P's top 128 bits (x2, x1), floor(P / 2^64), and
 * what that leaves out, the low word of P and W d, is below 2^65 in all, so
 * that at most one carry reaches bit 64.  The 54 leading bits of P (from bit
 * 191 or 190: the top word shifted by 10 or 9) are the 53 bits of the double
 * and the rounding bit; the bits below them, R, decide the rest.  If R's bits
 * from 2^64 up are neither all zeros nor all ones, that carry cannot reach
 * the leading bits, and the exact R is not zero: the rounding bit alone
 * rounds (up when set, no tie possible).  Otherwise (about 2^-72 of random
 * decimals, and exact values such as ties) strtod decides.  So does a result
 * that rounds up to the smallest normal double (whether strtod calls it an
 * underflow depends on the platform), and anything outside the normal range. */
static int decimal_value(uint64_t w, int q, double *out)
{
    static const double p10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                   1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                   1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
#if FLT_EVAL_METHOD == 0
    if (w <= (UINT64_C(1) << 53) && q >= -22 && q <= 22) {
        double x = (double)w;
        *out = q < 0 ? x / p10[-q] : x * p10[q];
        return 1;
    }
#else
    (void)p10;
#endif
    if (q < FS_POW5_QMIN || q > FS_POW5_QMAX)
        return 0;
    const struct fs_pow5 *t = &fs_pow5[q - FS_POW5_QMIN];
    int lz = __builtin_clzll(w);
    w <<= lz;
    u128 a = (u128)w * t->hi, b = (u128)w * t->lo;
    uint64_t a0 = (uint64_t)a, b1 = (uint64_t)(b >> 64);
    uint64_t x1 = a0 + b1, x2 = (uint64_t)(a >> 64) + (x1 < a0);
    int upper = (int)(x2 >> 63), sh = 9 + upper;
    uint64_t mask = (UINT64_C(1) << sh) - 1, rh = x2 & mask;
    if ((rh == 0 && x1 == 0) || (rh == mask && x1 == UINT64_MAX))
        return 0;
    uint64_t m54 = x2 >> sh, m = (m54 >> 1) + (m54 & 1);
    int e2 = 11 + upper + t->f + q - lz;
    int biased = e2 + 52 + 1023;
    if (m == (UINT64_C(1) << 53)) {
        m >>= 1;
        if (++biased == 1)
            return 0; /* (rounded up to the smallest normal) */
    }
    if (biased < 1 || biased > 2046)
        return 0; /* subnormal, zero or beyond: strtod (and its ERANGE) */
    uint64_t bits = (uint64_t)biased << 52 | (m & ((UINT64_C(1) << 52) - 1));
    memcpy(out, &bits, sizeof bits);
    return 1;
}

/* A fraction of more than DEC_EXP_MAX digits, or an exponent of 10
 * DEC_EXP_MAX or more, goes to strtod: far beyond any double, and q stays
 * within -DEC_EXP_MAX - 1 .. 11 DEC_EXP_MAX. */
#define DEC_EXP_MAX 100000

/* A blank as strtod and isspace see them in the C locale. */
static inline int is_blank(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

/* Digit c onto the significand w of nd digits (leading zeros left out); 0
 * when it would be a 20th, more than a uint64_t holds. */
static inline int take_digit(uint64_t *w, int *nd, char c)
{
    if (*w == 0 && c == '0')
        return 1;
    if (*nd == 19)
        return 0;
    *w = 10 * *w + (uint64_t)(c - '0');
    (*nd)++;
    return 1;
}

int fs_parse_decimal(const char *s, double *out, const char **end)
{
    const char *p = s;
    while (is_blank(*p))
        p++;
    int neg = *p == '-';
    if (*p == '-' || *p == '+')
        p++;
    uint64_t w = 0;
    int nd = 0, q = 0, any = 0;
    for (; *p >= '0' && *p <= '9'; p++) {
        any = 1;
        if (!take_digit(&w, &nd, *p))
            return 0;
    }
    if (*p == '.') {
        for (p++; *p >= '0' && *p <= '9'; p++) {
            any = 1;
            if (--q < -DEC_EXP_MAX || !take_digit(&w, &nd, *p))
                return 0; /* (a fraction this long, or too many digits: strtod) */
        }
    }
    if (!any)
        return 0;
    if (*p == 'e' || *p == 'E') {
        const char *x = p + 1;
        int eneg = *x == '-';
        if (*x == '-' || *x == '+')
            x++;
        if (!(*x >= '0' && *x <= '9'))
            return 0; /* ("1e": strtod reads 1 and stops at the e) */
        int ex = 0;
        for (; *x >= '0' && *x <= '9'; x++) {
            if (ex >= DEC_EXP_MAX)
                return 0; /* (an exponent of 10^6 or more) */
            ex = 10 * ex + (*x - '0');
        }
        q += eneg ? -ex : ex;
        p = x;
    }
    if (!(*p == '\0' || is_blank(*p)))
        return 0; /* (not a whole token: 0x1p3, 1.5f, ...) */
    double v = 0;
    if (w != 0 && !decimal_value(w, q, &v))
        return 0;
    *out = neg ? -v : v;
    *end = p;
    return 1;
}
