// facetex bench hsv [--size N] [--reps R] — 8-bit RGB->HSV on an N x N image (default 4096, every 24-bit
// colour once), facetex (AVX2 kernel where available, and the scalar reference) against cv::cvtColor in the
// same process, 1 and 2 threads.
#include "bench.hpp"

#include "facetex/color.hpp"
#include "facetex/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace facetex::bench {
namespace {

int run_hsv(const std::vector<std::string>& args) {
    const int n = std::stoi(arg(args, "--size", "4096"));
    const int reps = std::stoi(arg(args, "--reps", "15"));
    Image img(n, n, 3);
    for (std::size_t i = 0; i < img.data.size() / 3; ++i) {
        std::uint32_t c = static_cast<std::uint32_t>(i * 2654435761u) & 0xFFFFFFu;  // every colour when n = 4096
        if (n == 4096) c = static_cast<std::uint32_t>(i);
        img.data[3 * i] = static_cast<std::uint8_t>(c >> 16);
        img.data[3 * i + 1] = static_cast<std::uint8_t>(c >> 8);
        img.data[3 * i + 2] = static_cast<std::uint8_t>(c);
    }
    const double mpx = static_cast<double>(n) * n / 1e6;
    std::printf("RGB->HSV 8-bit, %dx%d (%.1f Mpixel), median of %d, kernel %s, %d hardware threads\n", n, n, mpx, reps,
                hsv_kernel_name(), hardware_threads());
    row("", {"ms", "Mpixel/s", "vs OpenCV 1t"});
    Image out;
    double ocv1 = 0;
#ifdef FACETEX_HAVE_OPENCV
    cv::Mat src(n, n, CV_8UC3, img.data.data()), dst;
    double ocv[3] = {0, 0, 0};
    for (int t : {1, 2}) {
        cv::setNumThreads(t);
        ocv[t] = median_ms([&] { cv::cvtColor(src, dst, cv::COLOR_RGB2HSV); }, reps);
    }
    ocv1 = ocv[1];
#endif
    // Into a reused output (like OpenCV's reused dst), then allocating a fresh Image per call: on this VM
    // touching 48 MiB of fresh pages costs far more than the conversion itself.
    out = Image(n, n, 3);
    for (HueRange range : {HueRange::deg180, HueRange::full256}) {
        for (int t : {1, 2}) {
            double ms = median_ms([&] { rgb_to_hsv(img.view(), out.view(), range, t); }, reps);
            row(std::string("facetex ") + hsv_kernel_name() + (range == HueRange::full256 ? " FULL" : "") + ", " +
                    std::to_string(t) + " thread" + (t > 1 ? "s" : ""),
                {fmt(ms), fmt(mpx / ms * 1000.0, 0), ocv1 > 0 ? fmt(ocv1 / ms, 2) + "x" : "-"});
        }
    }
    {
        double ms = median_ms([&] { Image fresh = rgb_to_hsv(img.view(), HueRange::deg180, 1); }, reps / 3 + 1);
        row("facetex, new output Image per call, 1 thread", {fmt(ms), fmt(mpx / ms * 1000.0, 0), ocv1 > 0 ? fmt(ocv1 / ms, 2) + "x" : "-"});
    }
    double ms_ref = median_ms([&] { rgb_to_hsv_reference(img.view(), out.view(), HueRange::deg180); }, reps / 3 + 1);
    row("facetex scalar reference, 1 thread", {fmt(ms_ref), fmt(mpx / ms_ref * 1000.0, 0), ocv1 > 0 ? fmt(ocv1 / ms_ref, 2) + "x" : "-"});
#ifdef FACETEX_HAVE_OPENCV
    for (int t : {1, 2})
        row("OpenCV " CV_VERSION " cvtColor RGB2HSV, " + std::to_string(t) + " thread" + (t > 1 ? "s" : ""),
            {fmt(ocv[t]), fmt(mpx / ocv[t] * 1000.0, 0), fmt(ocv1 / ocv[t], 2) + "x"});
    out = rgb_to_hsv(img.view(), HueRange::deg180, 1);
    cv::setNumThreads(1);
    cv::cvtColor(src, dst, cv::COLOR_RGB2HSV);
    std::printf("bit-exact with OpenCV: %s\n", std::memcmp(dst.data, out.data.data(), out.data.size()) == 0 ? "yes" : "NO");
    // Paired: facetex and OpenCV alternate call by call (1 thread each), so load from other processes hits
    // both alike; the ratio is the median of the per-pair ratios.
    std::vector<double> ratios, tf, to;
    for (int i = 0; i < reps + 1; ++i) {
        auto a = std::chrono::steady_clock::now();
        rgb_to_hsv(img.view(), out.view(), HueRange::deg180, 1);
        auto b = std::chrono::steady_clock::now();
        cv::cvtColor(src, dst, cv::COLOR_RGB2HSV);
        auto c = std::chrono::steady_clock::now();
        if (i == 0) continue;
        double f = std::chrono::duration<double, std::milli>(b - a).count(), o = std::chrono::duration<double, std::milli>(c - b).count();
        tf.push_back(f);
        to.push_back(o);
        ratios.push_back(o / f);
    }
    std::sort(ratios.begin(), ratios.end());
    std::sort(tf.begin(), tf.end());
    std::sort(to.begin(), to.end());
    std::printf("paired, 1 thread: facetex %.2f ms, OpenCV %.2f ms (medians), median ratio %.2fx (min %.2fx, max %.2fx)\n",
                tf[tf.size() / 2], to[to.size() / 2], ratios[ratios.size() / 2], ratios.front(), ratios.back());
#else
    std::printf("OpenCV not linked: no ratio\n");
#endif
    return 0;
}

RegisterBenchmark reg_hsv({"hsv", "8-bit RGB->HSV vs cv::cvtColor (4096x4096, 1 and 2 threads)", run_hsv});

}  // namespace
}  // namespace facetex::bench
