/* dtoa.h: the shortest decimal text of a double that reads back (strtod) to
 * the same double, for the project's text outputs (packing.xyz rows), and a
 * fast exact reader of such text (fs_parse_decimal).
 *
 * The digits: the fewest significant digits of any decimal that rounds to v
 * under round-to-nearest-even, and among those the one nearest to v (an exact
 * tie goes to the even last digit).  The layout: like printf's %g, fixed
 * notation when the decimal exponent X of the leading digit satisfies
 * -4 <= X < 17 (so integers below 1e17 print in full, as %.17g prints them),
 * otherwise d.ddde+XX with at least two exponent digits; no trailing zeros
 * after a decimal point, "-0" for negative zero, and inf, -inf, nan as printf
 * writes them. */
#ifndef FS_DTOA_H
#define FS_DTOA_H

/* Writes the text of v and a terminating NUL into buf; returns its length
 * (at most 24). */
int fs_fmt_double(double v, char buf[32]);

/* Reads a decimal number at the start of s (after blanks): [+|-] digits
 * [. digits] [e|E [+|-] digits], with at least one digit and at most 19
 * from the first nonzero one on (trailing zeros count), a fraction of at
 * most 10^5 digits and an exponent below 10^6, followed by the end or a
 * blank, whose value is zero or a normal double.  Returns 1 with
 * *out the nearest double (ties to even: what strtod returns) and *end just
 * past the number; 0 for anything else (more digits, hexadecimal, inf, nan,
 * subnormal, overflow, a malformed number, and the few values whose rounding
 * this fast path cannot decide), which the caller gives to strtod. */
int fs_parse_decimal(const char *s, double *out, const char **end);

#endif
