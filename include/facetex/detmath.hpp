// facetex/detmath.hpp — deterministic elementary functions for byte-deciding paths.
//
// libm's sin/cos/atan differ in the last bit between glibc versions, musl, CUDA and GLSL, so facetex never
// lets them decide an output byte. These functions use only IEEE-754 binary64 +, −, ×, ÷, sqrt and fmod
// (all correctly rounded or exact, hence identical everywhere under -ffp-contract=off), evaluated in the
// fixed order written in src/base/detmath.cpp and SPEC.md §0.5. Accuracy: |error| < 4e-16 (a few ulp); they
// are deterministic, not correctly rounded.
#pragma once

namespace facetex {

// Sine and cosine of an angle in DEGREES. Exact at multiples of 90° (sin 180° == 0, cos 90° == 0).
double det_sin_deg(double degrees);
double det_cos_deg(double degrees);
// Sine/cosine of an angle in radians (reduced by the fixed constant 180/π to degrees first).
double det_sin(double radians);
double det_cos(double radians);
// tan in degrees (det_sin_deg / det_cos_deg).
double det_tan_deg(double degrees);
// atan2(y, x) in radians, in (−π, π]; atan2(0, 0) = 0. Quadrant rules as C's atan2 for finite non-zero input.
double det_atan2(double y, double x);
// acos(x) in radians for x in [−1, 1] (clamped), via det_atan2(sqrt(1 − x²), x).
double det_acos(double x);

// Natural logarithm (x > 0; returns -inf for 0 and NaN for negative), exponential, power (x >= 0) and
// cube root. Range reduction with frexp/ldexp (exact), fixed series evaluated by Horner.
double det_log(double x);
double det_exp(double x);
double det_pow(double x, double y);
double det_cbrt(double x);

constexpr double kPi = 3.141592653589793238462643383279502884;

}  // namespace facetex
