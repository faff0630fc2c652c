// Deterministic elementary functions (facetex/detmath.hpp). Only IEEE +,−,×,÷,sqrt,fmod, fixed order.
#include "facetex/detmath.hpp"

#include <cmath>

namespace facetex {

namespace {
constexpr double kDegToRad = kPi / 180.0;

// sin(r) for |r| <= π/4 by its Taylor series to r^17 (error < 1e-17 there), Horner in r².
double sin_poly(double r) {
    const double z = r * r;
    double p = 1.0 / 355687428096000.0;          // 1/17!
    p = (p * z) - (1.0 / 1307674368000.0);       // 1/15!
    p = (p * z) + (1.0 / 6227020800.0);          // 1/13!
    p = (p * z) - (1.0 / 39916800.0);            // 1/11!
    p = (p * z) + (1.0 / 362880.0);              // 1/9!
    p = (p * z) - (1.0 / 5040.0);                // 1/7!
    p = (p * z) + (1.0 / 120.0);                 // 1/5!
    p = (p * z) - (1.0 / 6.0);                   // 1/3!
    return r + ((r * z) * p);
}

// cos(r) for |r| <= π/4 by its Taylor series to r^18.
double cos_poly(double r) {
    const double z = r * r;
    double p = -1.0 / 6402373705728000.0;        // -1/18!
    p = (p * z) + (1.0 / 20922789888000.0);      // 1/16!
    p = (p * z) - (1.0 / 87178291200.0);         // 1/14!
    p = (p * z) + (1.0 / 479001600.0);           // 1/12!
    p = (p * z) - (1.0 / 3628800.0);             // 1/10!
    p = (p * z) + (1.0 / 40320.0);               // 1/8!
    p = (p * z) - (1.0 / 720.0);                 // 1/6!
    p = (p * z) + (1.0 / 24.0);                  // 1/4!
    p = (p * z) - 0.5;                           // 1/2!
    return 1.0 + (z * p);
}

// Reduces degrees to d in [−45, 45] and a quadrant q (0..3) with angle = d + 90·q (mod 360).
void reduce(double degrees, double& d, int& q) {
    double a = std::fmod(degrees, 360.0);  // exact
    if (a < 0) a = a + 360.0;
    // a in [0, 360]; quadrant of the nearest multiple of 90.
    int k = static_cast<int>((a + 45.0) / 90.0);  // 0..4
    d = a - (90.0 * k);
    q = k & 3;
}
}  // namespace

double det_sin_deg(double degrees) {
    double d;
    int q;
    reduce(degrees, d, q);
    const double r = d * kDegToRad;
    switch (q) {
        case 0: return d == 0.0 ? 0.0 : sin_poly(r);
        case 1: return cos_poly(r);
        case 2: return d == 0.0 ? 0.0 : -sin_poly(r);
        default: return -cos_poly(r);
    }
}

double det_cos_deg(double degrees) {
    double d;
    int q;
    reduce(degrees, d, q);
    const double r = d * kDegToRad;
    switch (q) {
        case 0: return cos_poly(r);
        case 1: return d == 0.0 ? 0.0 : -sin_poly(r);
        case 2: return -cos_poly(r);
        default: return d == 0.0 ? 0.0 : sin_poly(r);
    }
}

double det_sin(double radians) { return det_sin_deg(radians * (180.0 / kPi)); }
double det_cos(double radians) { return det_cos_deg(radians * (180.0 / kPi)); }
double det_tan_deg(double degrees) { return det_sin_deg(degrees) / det_cos_deg(degrees); }

namespace {
// atan(t) for |t| <= tan(π/8) ≈ 0.4142 by the alternating series to t^41 (error < 1e-17), Horner in t².
double atan_small(double t) {
    const double z = t * t;
    double p = 0.0;
    for (int k = 20; k >= 1; --k) {
        const double c = ((k & 1) ? -1.0 : 1.0) / static_cast<double>(2 * k + 1);
        p = (p * z) + c;
    }
    return t + ((t * z) * p);
}

// atan(x) for x >= 0.
double atan_pos(double x) {
    bool inv = x > 1.0;
    if (inv) x = 1.0 / x;
    double r;
    const double tan_pi_8 = 0.41421356237309504880;  // sqrt(2) - 1
    if (x > tan_pi_8) r = (kPi / 4.0) + atan_small((x - 1.0) / (x + 1.0));
    else r = atan_small(x);
    return inv ? (kPi / 2.0) - r : r;
}
}  // namespace

double det_atan2(double y, double x) {
    if (x == 0.0 && y == 0.0) return 0.0;
    if (x == 0.0) return y > 0 ? kPi / 2.0 : -kPi / 2.0;
    const double a = atan_pos(std::fabs(y) / std::fabs(x));
    if (x > 0) return y < 0 ? -a : a;
    return y < 0 ? -(kPi - a) : (kPi - a);
}

double det_acos(double x) {
    if (x > 1.0) x = 1.0;
    if (x < -1.0) x = -1.0;
    return det_atan2(std::sqrt((1.0 - x) * (1.0 + x)), x);
}

namespace {
constexpr double kLn2 = 0.693147180559945309417232121458176568;
}

double det_log(double x) {
    if (x == 0.0) return -HUGE_VAL;
    if (!(x > 0.0)) return std::nan("");
    if (std::isinf(x)) return x;
    int e = 0;
    double m = std::frexp(x, &e);  // x = m·2^e, m in [0.5, 1), exact
    if (m < 0.70710678118654752440) {
        m = m * 2.0;
        e = e - 1;
    }
    // ln m = 2·atanh(s), s = (m−1)/(m+1), |s| <= 0.1716; series to s^23.
    const double s = (m - 1.0) / (m + 1.0);
    const double z = s * s;
    double p = 0.0;
    for (int k = 11; k >= 1; --k) p = (p * z) + (1.0 / static_cast<double>(2 * k + 1));
    const double ln_m = 2.0 * (s + ((s * z) * p));
    return ln_m + (static_cast<double>(e) * kLn2);
}

double det_exp(double x) {
    if (x > 709.0) return HUGE_VAL;
    if (x < -745.0) return 0.0;
    const double k = std::floor((x / kLn2) + 0.5);
    const double r = x - (k * kLn2);  // |r| <= ln2/2 (+ rounding)
    // Taylor series to r^20, Horner.
    double p = 1.0;
    for (int n = 20; n >= 1; --n) p = 1.0 + ((r * p) / static_cast<double>(n));
    return std::ldexp(p, static_cast<int>(k));
}

double det_pow(double x, double y) {
    if (y == 0.0) return 1.0;
    if (x == 0.0) return y > 0 ? 0.0 : HUGE_VAL;
    if (x == 1.0) return 1.0;
    return det_exp(y * det_log(x));
}

double det_cbrt(double x) {
    if (x == 0.0) return x;
    const double a = std::fabs(x);
    double r = det_pow(a, 1.0 / 3.0);
    r = r - (((r * r * r) - a) / (3.0 * (r * r)));  // one Newton step
    return x < 0 ? -r : r;
}

}  // namespace facetex
