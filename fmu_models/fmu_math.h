/* The few math functions the FMU needs, in plain C99, so that its sources need no
 * library beyond the C library itself: importers that compile source FMUs do not link
 * the C math library (libm on Unix; fmpy's CMake build, for one, does not), and an FMU
 * that called sin from libm would fail to load there ("undefined symbol: sin").
 * <math.h> is used for its macros only (isfinite, HUGE_VAL), which need no library.
 *
 * Accuracy, checked against the C library by tests/fmu_models/test_portability.py:
 * fmu_sqrt is correctly rounded but in rare near-ties (1 ulp then); fmu_sin and
 * fmu_cos are within 2 ulp for |x| < 1e6 rad (arguments beyond that lose accuracy:
 * the model's angles are inclinations, in [0, pi]); fmu_floor and fmu_fabs are exact.
 *
 * Every function is static: the FMU is one translation unit (see fmi2_functions.c). A model
 * that uses none of sqrt, sin, cos defines FMU_MATH_LAYER_ONLY first (they would be unused). */
#ifndef FMU_MATH_H
#define FMU_MATH_H

#include <math.h>
#include <string.h>

#define FMU_PI 3.14159265358979323846 /* C99 has no M_PI */

static double fmu_fabs(double x) { return x < 0 ? -x : x; }

/* The largest integer not above x (x itself when it is already an integer, infinite or NaN). */
static double fmu_floor(double x) {
    const double two52 = 4503599627370496.0; /* above 2^52 every double is an integer */
    double t;
    if (!(fmu_fabs(x) < two52)) return x;
    t = (double)(long long)x; /* truncation toward 0, exact here */
    return t > x ? t - 1 : t;
}

#ifndef FMU_MATH_LAYER_ONLY /* a model that needs only the layer's fabs and floor defines it: no unused functions */

/* x = hi + lo with hi holding the upper 26 bits of the significand (Veltkamp's split). */
static void fmu_split(double x, double *hi, double *lo) {
    double t = 134217729.0 * x; /* 2^27 + 1 */
    *hi = t - (t - x);
    *lo = x - *hi;
}

static double fmu_sqrt(double x) {
    const double up = 324518553658426726783156020576256.0, root_up = 18014398509481984.0; /* 2^108, 2^54 */
    double y, scale = 1, hi, lo, square, error;
    unsigned long long bits;
    if (!(x > 0) || x == HUGE_VAL) return x == 0 || x == HUGE_VAL ? x : (x - x) / (x - x); /* NaN for x < 0 */
    if (x < 1e-290) { /* subnormal or nearly: scale by 2^108, the root back by 2^-54 */
        x *= up;
        scale = 1 / root_up;
    } else if (x > 1e290) { /* keep y^2 and its split below overflow */
        x /= up;
        scale = root_up;
    }
    /* First guess from the exponent, halved in the bit pattern (within 6 %), then Newton,
     * which doubles the correct digits each time: 4 iterations reach full precision. */
    memcpy(&bits, &x, sizeof bits);
    bits = (bits >> 1) + (1023ull << 51);
    memcpy(&y, &bits, sizeof y);
    y = 0.5 * (y + x / y);
    y = 0.5 * (y + x / y);
    y = 0.5 * (y + x / y);
    y = 0.5 * (y + x / y);
    /* A last Newton step with the residual x - y^2 computed exactly (Dekker's product). */
    fmu_split(y, &hi, &lo);
    square = y * y;
    error = ((hi * hi - square) + 2 * hi * lo) + lo * lo; /* y^2 = square + error exactly */
    y += ((x - square) - error) / (2 * y);
    return y * scale;
}

/* sin and cos of r in [-pi/4, pi/4]: Taylor series to r^17 and r^18, whose remainders
 * (r^19/19!, r^20/20!) are below 1e-19 there, summed by Horner's rule in r^2. */
static double fmu_sin_kernel(double r) {
    double z = r * r;
    return r + r * z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800 +
           z * (1.0 / 6227020800.0 + z * (-1.0 / 1307674368000.0 + z * (1.0 / 355687428096000.0))))))));
}

static double fmu_cos_kernel(double r) {
    double z = r * r;
    return 1 + z * (-0.5 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800 +
           z * (1.0 / 479001600 + z * (-1.0 / 87178291200.0 + z * (1.0 / 20922789888000.0 +
           z * (-1.0 / 6402373705728000.0)))))))));
}

/* x = k pi/2 + r, |r| <= pi/4 (Cody and Waite: pi/2 = P1 + P2 + P3, P1 and P2 of 33
 * significant bits, so that k P1 and k P2 are exact for |k| < 2^20 and r keeps its
 * relative accuracy near the zeros of sin and cos); returns k mod 4. */
static int fmu_reduce(double x, double *r) {
    const double P1 = 1.5707963267341256, P2 = 6.077100506303966e-11, P3 = 2.0222662487959506e-21;
    const double two_over_pi = 0.6366197723675814;
    double k = fmu_floor(x * two_over_pi + 0.5);
    double quarter = k - 4 * fmu_floor(k / 4);
    *r = ((x - k * P1) - k * P2) - k * P3;
    return (int)quarter;
}

static double fmu_sin(double x) {
    double r;
    if (!isfinite(x)) return x - x; /* NaN */
    switch (fmu_reduce(x, &r)) {
    case 0: return fmu_sin_kernel(r);
    case 1: return fmu_cos_kernel(r);
    case 2: return -fmu_sin_kernel(r);
    default: return -fmu_cos_kernel(r);
    }
}

static double fmu_cos(double x) {
    double r;
    if (!isfinite(x)) return x - x;
    switch (fmu_reduce(x, &r)) {
    case 0: return fmu_cos_kernel(r);
    case 1: return -fmu_sin_kernel(r);
    case 2: return -fmu_cos_kernel(r);
    default: return fmu_sin_kernel(r);
    }
}

#endif /* FMU_MATH_LAYER_ONLY */

#endif
