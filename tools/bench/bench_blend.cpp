// facetex bench blend   (options, through the benchmark binary: facetex-bench blend [--reps N] [--only a|b|c])
//   (a) pyr_down of a 4096x4096 RGB image                     vs cv::pyrDown
//   (b) 6-level Laplacian blend of two 2048x2048 RGB images   vs a cv::pyrDown/pyrUp float32 Laplacian blend
//       with a soft (ramp) mask
//   (c) three 2048x2048 RGB images with ramp masks on a       vs cv::detail::MultiBandBlender (CV_32F weights)
//       5120x2048 canvas (x = 0, 1536, 3072), 5 levels           with num_bands = 4 (= 5 levels: 4 pyrDowns)
// Each with 1 and 2 threads (OpenCV: cv::setNumThreads). Times are medians of --reps runs (3x that for (a)) after
// one warm-up; ratio = peer / facetex (> 1: facetex faster). Memory: peak RSS during one run minus the RSS before it (inputs already resident), per canvas pixel.
#include "bench.hpp"

#include "facetex/blend.hpp"
#include "facetex/parallel.hpp"
#include "facetex/pyramid.hpp"

#include <malloc.h>

#include <cstdio>
#include <fstream>
#include <string>

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/stitching/detail/blenders.hpp>
#endif

namespace facetex::bench {
namespace {

Image test_image(int w, int h, int c, std::uint32_t seed) {
    Image img(w, h, c);
    std::uint32_t s = seed;
    for (int y = 0; y < h; ++y) {
        std::uint8_t* r = img.row(y);
        for (int x = 0; x < w * c; ++x) {
            s = s * 1664525u + 1013904223u;
            r[x] = static_cast<std::uint8_t>(((x / c) * 7 + y * 3 + (x % c) * 50) / 16 + (s >> 28));
        }
    }
    return img;
}

// Ramp from 0 to 255 over [x0, x1) and 255 after it, 0 before; mirrored ramp on the right when r0 < r1.
Image ramp_mask(int w, int h, int l0, int l1, int r0, int r1) {
    Image m(w, h, 1);
    for (int x = 0; x < w; ++x) {
        int v = 255;
        if (l1 > l0) v = x < l0 ? 0 : x < l1 ? (x - l0) * 255 / (l1 - l0) : 255;
        if (r1 > r0 && x >= r0) v = std::min(v, x >= r1 ? 0 : (r1 - x) * 255 / (r1 - r0));
        for (int y = 0; y < h; ++y) m.pixel(x, y)[0] = static_cast<std::uint8_t>(v);
    }
    return m;
}

std::uint64_t rss_now() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024ull;
    return 0;
}

// Peak RSS increase of one call of fn, in bytes (0 when the kernel does not allow resetting the peak).
std::uint64_t peak_delta(const std::function<void()>& fn) {
    malloc_trim(0);
    if (!reset_peak_rss()) return 0;
    const std::uint64_t before = rss_now();
    fn();
    const std::uint64_t peak = peak_rss_bytes();
    return peak > before ? peak - before : 0;
}

void set_peer_threads(int t) {
#ifdef FACETEX_HAVE_OPENCV
    cv::setNumThreads(t);
#else
    (void)t;
#endif
}

void report(const std::string& label, double ours, double peer) {
    if (peer > 0)
        row(label, {fmt(ours, 2) + " ms", fmt(peer, 2) + " ms", fmt(peer / ours, 2) + "x"});
    else
        row(label, {fmt(ours, 2) + " ms", "-", "-"});
}

#ifdef FACETEX_HAVE_OPENCV
// Float Laplacian blend with OpenCV primitives: Laplacian pyramids of both images, Gaussian pyramid of the
// mask (0..1), per-level lerp, collapse. The textbook construction a user would write with OpenCV.
cv::Mat cv_laplacian_blend(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, int levels) {
    std::vector<cv::Mat> la, lb, gm;
    cv::Mat ca, cb, cm;
    a.convertTo(ca, CV_32F);
    b.convertTo(cb, CV_32F);
    mask.convertTo(cm, CV_32F, 1.0 / 255.0);
    cv::cvtColor(cm, cm, cv::COLOR_GRAY2BGR);
    for (int k = 0; k + 1 < levels; ++k) {
        cv::Mat da, db, dm, ua, ub;
        cv::pyrDown(ca, da);
        cv::pyrDown(cb, db);
        cv::pyrDown(cm, dm);
        cv::pyrUp(da, ua, ca.size());
        cv::pyrUp(db, ub, cb.size());
        la.push_back(ca - ua);
        lb.push_back(cb - ub);
        gm.push_back(cm);
        ca = da;
        cb = db;
        cm = dm;
    }
    la.push_back(ca);
    lb.push_back(cb);
    gm.push_back(cm);
    cv::Mat r;
    for (int k = levels - 1; k >= 0; --k) {
        const std::size_t i = static_cast<std::size_t>(k);
        cv::Mat one_minus = cv::Scalar::all(1.0) - gm[i];
        cv::Mat band = la[i].mul(gm[i]) + lb[i].mul(one_minus);
        if (r.empty()) {
            r = band;
        } else {
            cv::Mat up;
            cv::pyrUp(r, up, band.size());
            r = up + band;
        }
    }
    cv::Mat out;
    r.convertTo(out, CV_8U);
    return out;
}
#endif

int run_blend(const std::vector<std::string>& args) {
    const int reps = std::stoi(arg(args, "--reps", "3"));
    const std::string only = arg(args, "--only", "");
#ifdef FACETEX_HAVE_OPENCV
    const bool have_peer = true;
#else
    const bool have_peer = false;
#endif
    std::printf("facetex bench blend (reps %d, median; ratio = peer time / facetex time)\n", reps);
    row("case", {"facetex", have_peer ? "OpenCV 4.6" : "peer", "ratio"});

    if (only.empty() || only == "a") {
        const Image img = test_image(4096, 4096, 3, 1);
        for (int t : {1, 2}) {
            const int ra = 3 * reps;  // ~10 ms each: more repetitions for a stable median
            const double ours = median_ms([&] { volatile auto r = pyr_down(img.view(), t).data[0]; (void)r; }, ra);
            double peer = 0;
#ifdef FACETEX_HAVE_OPENCV
            set_peer_threads(t);
            cv::Mat m(4096, 4096, CV_8UC3, const_cast<std::uint8_t*>(img.data.data())), d;
            peer = median_ms([&] { cv::pyrDown(m, d); }, ra);
#endif
            report("(a) pyrDown 4096^2 8UC3, " + std::to_string(t) + " thread(s)", ours, peer);
        }
    }

    if (only.empty() || only == "b") {
        const Image a = test_image(2048, 2048, 3, 2), b = test_image(2048, 2048, 3, 3);
        const Image ma = ramp_mask(2048, 2048, 0, 0, 768, 1280);
        Image mb(2048, 2048, 1);
        for (std::size_t i = 0; i < mb.data.size(); ++i) mb.data[i] = static_cast<std::uint8_t>(255 - ma.data[i]);
        std::vector<BlendLayer> layers(2);
        layers[0].image = a.view();
        layers[0].mask8 = ma.view();
        layers[1].image = b.view();
        layers[1].mask8 = mb.view();
        for (int t : {1, 2}) {
            BlendOptions o;
            o.levels = 6;
            o.threads = t;
            const double ours = median_ms([&] { (void)blend_multiband(layers, o); }, reps);
            double peer = 0;
#ifdef FACETEX_HAVE_OPENCV
            set_peer_threads(t);
            cv::Mat ca(2048, 2048, CV_8UC3, const_cast<std::uint8_t*>(a.data.data()));
            cv::Mat cb(2048, 2048, CV_8UC3, const_cast<std::uint8_t*>(b.data.data()));
            cv::Mat cm(2048, 2048, CV_8UC1, const_cast<std::uint8_t*>(ma.data.data()));
            peer = median_ms([&] { (void)cv_laplacian_blend(ca, cb, cm, 6); }, reps);
#endif
            report("(b) 6-level blend 2x 2048^2, " + std::to_string(t) + " thread(s)", ours, peer);
        }
    }

    if (only.empty() || only == "c") {
        const int cw = 5120, ch = 2048;
        std::vector<Image> imgs, masks;
        for (int i = 0; i < 3; ++i) {
            imgs.push_back(test_image(2048, 2048, 3, static_cast<std::uint32_t>(10 + i)));
            // Overlaps of 512 px between neighbours, feathered over them.
            masks.push_back(ramp_mask(2048, 2048, i == 0 ? 0 : 0, i == 0 ? 0 : 512, i == 2 ? 2048 : 1536,
                                      i == 2 ? 2048 : 2048));
        }
        std::vector<BlendLayer> layers(3);
        for (int i = 0; i < 3; ++i) {
            const std::size_t k = static_cast<std::size_t>(i);
            layers[k].image = imgs[k].view();
            layers[k].mask8 = masks[k].view();
            layers[k].x = 1536 * i;
        }
        const double px = double(cw) * double(ch);
        double mem_ours = 0, mem_peer = 0;
        for (int t : {1, 2}) {
            BlendOptions o;
            o.canvas_width = cw;
            o.canvas_height = ch;
            o.levels = 5;
            o.threads = t;
            const double ours = median_ms([&] { (void)blend_multiband(layers, o); }, reps);
            if (t == 1) mem_ours = double(peak_delta([&] { (void)blend_multiband(layers, o); })) / px;
            double peer = 0;
#ifdef FACETEX_HAVE_OPENCV
            set_peer_threads(t);
            auto run_mbb = [&] {
                cv::detail::MultiBandBlender mbb(false, 4, CV_32F);
                mbb.prepare(cv::Rect(0, 0, cw, ch));
                for (int i = 0; i < 3; ++i) {
                    const std::size_t k = static_cast<std::size_t>(i);
                    cv::Mat img(2048, 2048, CV_8UC3, imgs[k].data.data());
                    cv::Mat m(2048, 2048, CV_8U, masks[k].data.data());
                    mbb.feed(img, m, cv::Point(1536 * i, 0));
                }
                cv::Mat out, out_mask;
                mbb.blend(out, out_mask);
            };
            peer = median_ms(run_mbb, reps);
            if (t == 1) mem_peer = double(peak_delta(run_mbb)) / px;
#endif
            report("(c) 3x 2048^2 on 5120x2048, 5 lv, " + std::to_string(t) + " thread(s)", ours, peer);
        }
        row("(c) peak RSS increase per canvas pixel", {fmt(mem_ours, 2) + " B", have_peer ? fmt(mem_peer, 2) + " B" : "-", "target <= 12"});
        const double inputs = double(3 * (2048 * 2048 * 4)) / px;
        row("(c)   (inputs resident before: per canvas px)", {fmt(inputs, 2) + " B", "", ""});
    }
    return 0;
}

RegisterBenchmark reg_blend({"blend", "pyrDown, Laplacian blends and MultiBandBlender-style canvas blend vs OpenCV", run_blend});

}  // namespace
}  // namespace facetex::bench
