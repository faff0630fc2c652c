// Deterministic elementary functions agree with libm to a few ulp and are exact where promised.
#include "facetex/detmath.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace facetex;

TEST_CASE("det_sin_deg/det_cos_deg match libm and are exact at quadrants", "[detmath]") {
    CHECK(det_sin_deg(0) == 0.0);
    CHECK(det_sin_deg(90) == 1.0);
    CHECK(det_sin_deg(180) == 0.0);
    CHECK(det_sin_deg(-90) == -1.0);
    CHECK(det_cos_deg(90) == 0.0);
    CHECK(det_cos_deg(-180) == -1.0);
    CHECK(det_cos_deg(720) == 1.0);
    double worst = 0;
    for (int i = -40000; i <= 40000; ++i) {
        double d = i * 0.0137;
        double r = d * kPi / 180.0;
        worst = std::fmax(worst, std::fabs(det_sin_deg(d) - std::sin(r)));
        worst = std::fmax(worst, std::fabs(det_cos_deg(d) - std::cos(r)));
    }
    CHECK(worst < 1e-14);
}

TEST_CASE("det_atan2/det_acos match libm", "[detmath]") {
    double worst = 0;
    for (int i = -300; i <= 300; ++i)
        for (int j = -300; j <= 300; j += 7) {
            double y = i * 0.37, x = j * 0.29;
            if (x == 0 && y == 0) continue;
            worst = std::fmax(worst, std::fabs(det_atan2(y, x) - std::atan2(y, x)));
        }
    CHECK(worst < 1e-14);
    CHECK(det_atan2(0, 0) == 0.0);
    CHECK(det_atan2(1, 0) == kPi / 2);
    for (int i = -100; i <= 100; ++i) CHECK(det_acos(i / 100.0) == Approx(std::acos(i / 100.0)).margin(1e-14));
}

TEST_CASE("det_log/det_exp/det_pow/det_cbrt match libm", "[detmath]") {
    double worst = 0;
    for (int i = 1; i < 20000; ++i) {
        double x = i * 0.01373;
        worst = std::fmax(worst, std::fabs(det_log(x) - std::log(x)) / std::fmax(1.0, std::fabs(std::log(x))));
        double e = (i - 10000) * 0.007;
        worst = std::fmax(worst, std::fabs(det_exp(e) - std::exp(e)) / std::exp(e));
        double c = (i - 10000) * 0.37;
        worst = std::fmax(worst, std::fabs(det_cbrt(c) - std::cbrt(c)) / std::fmax(1.0, std::fabs(std::cbrt(c))));
    }
    CHECK(worst < 1e-14);
    for (int i = 0; i <= 255; ++i) {
        double x = i / 255.0;
        CHECK(det_pow(x, 2.4) == Approx(std::pow(x, 2.4)).epsilon(1e-13).margin(1e-300));
    }
    CHECK(det_exp(0) == 1.0);
    CHECK(det_log(1) == 0.0);
    CHECK(det_pow(0, 2) == 0.0);
}
