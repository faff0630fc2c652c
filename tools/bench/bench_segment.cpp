// facetex bench segment [--image PATH] [--reps R] — green-screen keying of a 12-megapixel photo (4000x3000) and
// a 4096x4096 one, made by bilinear upscaling of a shared capture (lps_lit/front.png) or, without the shared
// data, of a generated scene; 1 and 2 threads; warm (result buffers reused) and cold (fresh result). With
// OpenCV, a peer pipeline of similar work (cvtColor HSV, Otsu threshold, connected components with stats,
// 5x5 dilate and erode) runs in the same process.
#include "bench.hpp"

#include "facetex/parallel.hpp"
#include "facetex/segment.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace facetex::bench {
namespace {

// Bilinear upscale in 8.8 fixed point (pixel centres aligned).
Image upscale(const Image& src, int w, int h) {
    Image out(w, h, 3);
    for (int y = 0; y < h; ++y) {
        long long fy = ((2LL * y + 1) * src.height * 256) / (2LL * h) - 128;
        if (fy < 0) fy = 0;
        int y0 = static_cast<int>(fy >> 8), y1 = std::min(src.height - 1, y0 + 1), wy = static_cast<int>(fy & 255);
        for (int x = 0; x < w; ++x) {
            long long fx = ((2LL * x + 1) * src.width * 256) / (2LL * w) - 128;
            if (fx < 0) fx = 0;
            int x0 = static_cast<int>(fx >> 8), x1 = std::min(src.width - 1, x0 + 1), wx = static_cast<int>(fx & 255);
            for (int c = 0; c < 3; ++c) {
                int a = src.pixel(x0, y0)[c], b = src.pixel(x1, y0)[c], cc = src.pixel(x0, y1)[c], d = src.pixel(x1, y1)[c];
                int top = a * (256 - wx) + b * wx, bot = cc * (256 - wx) + d * wx;
                out.pixel(x, y)[c] = static_cast<std::uint8_t>((top * (256 - wy) + bot * wy + 32768) >> 16);
            }
        }
    }
    return out;
}

Image generated_scene() {
    Image img(512, 512, 3);
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x) {
            int dx = x - 256, dy = y - 230;
            bool in = dx * dx * 9 + dy * dy * 5 < 150 * 150 * 5 || (x > 200 && x < 312 && y > 300);
            std::uint8_t* p = img.pixel(x, y);
            p[0] = static_cast<std::uint8_t>(in ? 190 - y / 10 : 50 + y / 20);
            p[1] = static_cast<std::uint8_t>(in ? 130 - y / 20 : 160 + x / 16);
            p[2] = static_cast<std::uint8_t>(in ? 110 : 65);
        }
    return img;
}

int run_segment(const std::vector<std::string>& args) {
    const int reps = std::stoi(arg(args, "--reps", "7"));
    std::string path = arg(args, "--image", "");
    if (path.empty()) {
        const char* env = std::getenv("FACETEX_SHARED_DATA");
        path = std::string(env ? env : "../shared/data") + "/captures/lps_lit/photos/front.png";
    }
    Image base;
    if (auto im = load_image(path, 3)) {
        base = std::move(*im);
    } else {
        std::printf("(%s not readable: using a generated scene)\n", path.c_str());
        path = "generated";
        base = generated_scene();
    }
    std::printf("segment (defaults + --despill + cut-out) of %s upscaled; median of %d; %d hardware threads\n",
                path.c_str(), reps, hardware_threads());
    row("", {"ms", "Mpixel/s", "vs OpenCV"});
    for (auto [w, h] : {std::pair<int, int>{4000, 3000}, {4096, 4096}}) {
        Image img = upscale(base, w, h);
        const double mpx = static_cast<double>(w) * h / 1e6;
        std::string size = std::to_string(w) + "x" + std::to_string(h);
        double peer[3] = {0, 0, 0};
#ifdef FACETEX_HAVE_OPENCV
        cv::Mat src(h, w, CV_8UC3, img.data.data()), hsv, ch, bin, labels, stats, cents, dil, ero;
        cv::Mat k5 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5));
        for (int t : {1, 2}) {
            cv::setNumThreads(t);
            peer[t] = median_ms([&] {
                cv::cvtColor(src, hsv, cv::COLOR_RGB2HSV);
                cv::extractChannel(hsv, ch, 0);
                cv::threshold(ch, bin, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
                cv::connectedComponentsWithStats(bin, labels, stats, cents, 8, CV_32S);
                cv::dilate(bin, dil, k5);
                cv::erode(bin, ero, k5);
            }, reps);
        }
#endif
        SegmentOptions o;
        o.despill = true;
        for (int t : {1, 2}) {
            o.threads = t;
            SegmentResult warm;
            Status st = segment_green_screen(img.view(), o, warm);
            if (!st) {
                std::printf("error: %s\n", st.error().to_string().c_str());
                return 1;
            }
            double ms = median_ms([&] { (void)segment_green_screen(img.view(), o, warm); }, reps);
            row("facetex segment " + size + ", " + std::to_string(t) + " thr, warm", {fmt(ms), fmt(mpx / ms * 1000.0, 0), peer[t] > 0 ? fmt(peer[t] / ms, 2) + "x" : "-"});
            double cold = median_ms([&] { SegmentResult fresh; (void)segment_green_screen(img.view(), o, fresh); }, std::max(1, reps / 2), 0);
            row("facetex segment " + size + ", " + std::to_string(t) + " thr, cold", {fmt(cold), fmt(mpx / cold * 1000.0, 0), peer[t] > 0 ? fmt(peer[t] / cold, 2) + "x" : "-"});
            if (t == 2)
                std::printf("  report: T=%d components=%d foreground=%.4f\n", warm.report.threshold, warm.report.components,
                            warm.report.foreground_fraction);
        }
#ifdef FACETEX_HAVE_OPENCV
        for (int t : {1, 2})
            row("OpenCV peer pipeline " + size + ", " + std::to_string(t) + " thr", {fmt(peer[t]), fmt(mpx / peer[t] * 1000.0, 0), "1.00x"});
#endif
    }
    return 0;
}

RegisterBenchmark reg_segment({"segment", "green-screen keying of 12 Mpixel and 4096x4096 photos, 1 and 2 threads", run_segment});

}  // namespace
}  // namespace facetex::bench
