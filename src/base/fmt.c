/* fmt.c -- a double as the text printf's "%.*g" gives it, character for
 * character, without printf's cost: the digits come from one product or
 * quotient in long double (64-bit significand) with 10^k exact, and a
 * value whose rounding that product cannot decide (a decimal midpoint
 * within its error) goes to snprintf, as do infinities, NaN and
 * magnitudes far from 1. */
#include "config.h"
#include "base/util.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* 10^0 .. 10^27, each exact in a 64-bit significand (5^27 < 2^64) */
static const long double p10[28] = {
    1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,  1e10L, 1e11L, 1e12L, 1e13L,
    1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L, 1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};

static const uint64_t u10[18] = {1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
                                 100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL,
                                 1000000000000ULL, 10000000000000ULL, 100000000000000ULL,
                                 1000000000000000ULL, 10000000000000000ULL, 100000000000000000ULL};

/* q = |x| 10^(prec-1-e) rounded to an integer of exactly prec digits, with
 * e adjusted so that it is; 0 when the rounding is too close to call. */
static int digits(double ax, int prec, int *e, uint64_t *q)
{
    for (int tries = 0; tries < 3; tries++) {
        int k = prec - 1 - *e;
        if (k > 54 || k < -27)
            return 0;
        long double r = ax;
        if (k > 27)
            r = r * p10[27] * p10[k - 27];      /* two roundings */
        else if (k >= 0)
            r *= p10[k];
        else
            r /= p10[-k];
        if (r < (long double)u10[prec - 1] * (1 - 0x1p-60L)) {
            (*e)--;
            continue;
        }
        if (r >= (long double)u10[prec]) {
            (*e)++;
            continue;
        }
        /* r to the nearest integer by adding 2^63 (where the spacing of
           long doubles is 1) and taking it away again, both exact but the
           rounding: no change of the x87 rounding mode, as a conversion
           to an integer type would make */
        long double n = (r + 0x1p63L) - 0x1p63L, frac = r - n, err = r * 0x1p-61L;
        if (fabsl(fabsl(frac) - 0.5L) <= err)
            return 0;                           /* a midpoint, or too near one */
        uint64_t t = prec <= 15 ? (uint64_t)(double)n : (uint64_t)n;   /* n < 2^53: the double is exact */
        if (t < u10[prec - 1])
            return 0;                           /* below the range by a hair: printf decides */
        if (t == u10[prec]) {
            t = u10[prec - 1];
            (*e)++;
        }
        *q = t;
        return 1;
    }
    return 0;
}

/* digits() rounds by adding 2^63, which works only where long double has
 * exactly 64 bits of significand (x87) and the arithmetic really has them:
 * not on the 106- or 113-bit long doubles of other machines, nor under
 * valgrind, which computes x87 arithmetic in double.  Elsewhere printf
 * writes the digits. */
static int x87_extended(void)
{
#if LDBL_MANT_DIG == 64
    volatile long double one = 1;
    return one + 0x1p-63L != one;
#else
    return 0;
#endif
}

int mrb_fmt_g(char *buf, double x, int prec)
{
    if (prec < 1)
        prec = 1;                               /* as printf: precision 0 is 1 */
    double ax = fabs(x);
    if (x == 0)
        return (int)(stpcpy(buf, signbit(x) ? "-0" : "0") - buf);
    if (prec > 17 || !x87_extended() || !(ax >= 1e-290 && ax <= 1e290))
        return snprintf(buf, MRB_FMT_G_SIZE, "%.*g", prec, x);
    int e = (int)floor((ilogb(ax) + 1) * 0.30102999566398120);  /* floor(log10 ax) or one above; digits() steps */
    uint64_t q;
    if (!digits(ax, prec, &e, &q))
        return snprintf(buf, MRB_FMT_G_SIZE, "%.*g", prec, x);
    static const char pairs[201] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                                   "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                                   "8081828384858687888990919293949596979899";
    char d[20];
    int i = prec;
    for (; i >= 2; i -= 2) {                    /* two digits a division */
        memcpy(d + i - 2, pairs + 2 * (q % 100), 2);
        q /= 100;
    }
    if (i)
        d[0] = (char)('0' + q);
    int nd = prec;
    char *p = buf;
    if (x < 0)
        *p++ = '-';
    if (e < -4 || e >= prec) {                  /* d.ddde+XX, trailing zeros dropped */
        while (nd > 1 && d[nd - 1] == '0')
            nd--;
        *p++ = d[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, d + 1, (size_t)nd - 1);
            p += nd - 1;
        }
        *p++ = 'e';
        *p++ = e < 0 ? '-' : '+';
        int ae = e < 0 ? -e : e;
        if (ae >= 100)
            *p++ = (char)('0' + ae / 100);
        *p++ = (char)('0' + ae / 10 % 10);
        *p++ = (char)('0' + ae % 10);
    } else if (e >= 0) {                        /* ddd.ddd */
        int ni = e + 1;
        while (nd > ni && d[nd - 1] == '0')
            nd--;
        memcpy(p, d, (size_t)ni);
        p += ni;
        if (nd > ni) {
            *p++ = '.';
            memcpy(p, d + ni, (size_t)(nd - ni));
            p += nd - ni;
        }
    } else {                                    /* 0.000ddd */
        while (nd > 1 && d[nd - 1] == '0')
            nd--;
        *p++ = '0';
        *p++ = '.';
        for (int z = 0; z < -e - 1; z++)
            *p++ = '0';
        memcpy(p, d, (size_t)nd);
        p += nd;
    }
    *p = 0;
    return (int)(p - buf);
}
