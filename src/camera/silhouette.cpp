// Silhouette camera alignment (facetex/texture.hpp, SPEC.md §6.2): an orbit camera searched so the mesh's
// rendered silhouette matches the matte, coarse to fine, by deterministic coordinate descent.
#include "facetex/texture.hpp"

#include "facetex/detmath.hpp"
#include "facetex/progress.hpp"
#include "facetex/raster.hpp"

#include <algorithm>
#include <cmath>

namespace facetex {

namespace {

// Box-filters a matte by an integer factor k (sizes rounded down), rounding (Σ + n/2) / n.
Image shrink(const Image& m, int k) {
    const int w = m.width / k, h = m.height / k;
    Image out(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int s = 0;
            for (int dy = 0; dy < k; ++dy)
                for (int dx = 0; dx < k; ++dx) s += m.pixel(x * k + dx, y * k + dy)[0];
            out.pixel(x, y)[0] = static_cast<std::uint8_t>((s + (k * k) / 2) / (k * k));
        }
    return out;
}

struct Pose {
    double p[7];  // yaw°, pitch°, roll°, distance, target x, target y, vertical field of view°
};

Camera pose_camera(const Pose& q, double target_z, double radius, int w, int h) {
    const double fovy = q.p[6];
    const glm::dvec3 target(q.p[4], q.p[5], target_z);
    const glm::dvec3 eye = orbit_eye(target, q.p[3], q.p[0], q.p[1]);
    // Roll: the up vector turned about the viewing direction, u' = cos r · u + sin r · (f × u).
    glm::dvec3 f = target - eye;
    const double fl = std::sqrt(((f.x * f.x) + (f.y * f.y)) + (f.z * f.z));
    f = glm::dvec3(f.x / fl, f.y / fl, f.z / fl);
    const glm::dvec3 u(0.0, 1.0, 0.0);
    const glm::dvec3 fxu((f.y * u.z) - (f.z * u.y), (f.z * u.x) - (f.x * u.z), (f.x * u.y) - (f.y * u.x));
    const double c = det_cos_deg(q.p[2]), s = det_sin_deg(q.p[2]);
    const glm::dvec3 up((c * u.x) + (s * fxu.x), (c * u.y) + (s * fxu.y), (c * u.z) + (s * fxu.z));
    const double near = std::max(q.p[3] - (1.5 * radius), q.p[3] / 100.0), far = q.p[3] + (1.5 * radius);
    return make_camera(eye, target, up, fovy, near, far, w, h);
}

// Progress units of one step halving at level k: the level's pixels relative to the coarsest (k = 8).
std::int64_t level_units(int k) { return (8 / k) * (8 / k); }

}  // namespace

std::int64_t silhouette_progress_units(const SilhouetteOptions& o) {
    std::int64_t units = 0;
    for (int k : {8, 4, 2, 1}) units += level_units(k) * std::max(0, o.halvings_per_level);
    return units;
}

Result<SilhouetteFit> align_silhouette(const Mesh& mesh, const Image& matte, const SilhouetteOptions& o) {
    if (matte.channels != 1 || matte.empty()) return Error("silhouette: the matte must be one channel");
    if (mesh.triangles.empty()) return Error("silhouette: mesh has no faces");
    const BoundingSphere sphere = bounding_sphere(mesh.positions);
    const glm::dvec3 centre = sphere.centre, half = sphere.half;
    const double radius = sphere.radius;
    // Start: the given yaw, level, distance so that the mesh's height fills the matte's foreground height.
    int y0 = matte.height, y1 = -1;
    for (int y = 0; y < matte.height; ++y)
        for (int x = 0; x < matte.width; ++x)
            if (matte.pixel(x, y)[0] >= 128) {
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
    if (y1 < y0) return Error("silhouette: the matte has no foreground");
    const double frac = static_cast<double>(y1 - y0 + 1) / static_cast<double>(matte.height);
    const double t = det_tan_deg(o.fovy_deg / 2.0);
    Pose q{{o.yaw_deg, o.pitch_deg, 0.0, (half.y / frac) / t + half.z, centre.x, centre.y, o.fovy_deg}};
    // A zero step leaves the field of view as given.
    const double initial[7] = {8.0, 6.0, 4.0, 0.1 * q.p[3], 0.05 * radius, 0.05 * radius, o.search_fov ? 4.0 : 0.0};
    double step[7];
    for (int i = 0; i < 7; ++i) step[i] = initial[i];
    const int full_w = matte.width, full_h = matte.height;
    SilhouetteFit fit;
    Framebuffer fb;
    for (int k : {8, 4, 2, 1}) {
        if (full_w / k < 16 || full_h / k < 16) {
            progress_advance(o.progress, level_units(k) * std::max(0, o.halvings_per_level));
            continue;
        }
        const Image target = shrink(matte, k);
        const int w = target.width, h = target.height;
        // Coverage rendered 2×2 supersampled, so the objective moves with sub-pixel changes.
        const int ss = 2;
        fb = Framebuffer(w * ss, h * ss);
        auto cost = [&](const Pose& pq) -> std::uint64_t {
            Camera c = pose_camera(pq, centre.z, radius, w * ss, h * ss);
            fb.clear(Rgba8{0, 0, 0, 0});
            if (!render(mesh, coverage_render_params(c, o.threads), fb)) return ~0ull;
            ++fit.evaluations;
            std::uint64_t e = 0;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    int cov = 0;
                    for (int dy = 0; dy < ss; ++dy)
                        for (int dx = 0; dx < ss; ++dx) cov += fb.color.pixel(x * ss + dx, y * ss + dy)[3] ? 1 : 0;
                    const int a = (cov * 255 + 2) / (ss * ss);
                    e += static_cast<std::uint64_t>(std::abs(a - int(target.pixel(x, y)[0])));
                }
            return e;
        };
        // Each finer level may undo what a coarser one could not see: its steps restart at 4× where the
        // previous level ended (never larger than the initial steps).
        if (k != 8)
            for (int i = 0; i < 7; ++i) step[i] = std::min(step[i] * 4.0, initial[i]);
        std::uint64_t best = cost(q);
        for (int halvings = 0; halvings < o.halvings_per_level;) {
            bool improved = false;
            for (int i = 0; i < 7; ++i) {
                if (step[i] == 0.0) continue;
                for (int sgn : {1, -1}) {
                    if (i == 6 && !(q.p[6] + (sgn * step[i]) > 1.0 && q.p[6] + (sgn * step[i]) < 120.0)) continue;
                    Pose c = q;
                    c.p[i] = c.p[i] + (sgn * step[i]);
                    // A field-of-view move keeps the image size of the target: the distance is rescaled by
                    // tan(old/2) / tan(new/2), so the search walks along the fov–distance ridge instead of
                    // across it.
                    if (i == 6) c.p[3] = q.p[3] * (det_tan_deg(q.p[6] / 2.0) / det_tan_deg(c.p[6] / 2.0));
                    const std::uint64_t e = cost(c);
                    if (e < best) {
                        best = e;
                        q = c;
                        improved = true;
                        break;
                    }
                }
            }
            if (!improved) {
                for (double& s : step) s = s * 0.5;
                ++halvings;
                progress_advance(o.progress, level_units(k));
            }
        }
        fit.cost = static_cast<double>(best) / (255.0 * static_cast<double>(w) * static_cast<double>(h));
    }
    fit.camera = pose_camera(q, centre.z, radius, full_w, full_h);
    fit.fovy_deg = q.p[6];
    fit.yaw_deg = q.p[0];
    fit.pitch_deg = q.p[1];
    fit.roll_deg = q.p[2];
    fit.distance = q.p[3];
    // Final IoU at full resolution (coverage at pixel centres vs matte >= 128).
    Framebuffer f1(full_w, full_h);
    Status st = render(mesh, coverage_render_params(fit.camera, o.threads), f1);
    if (!st) return st.error();
    std::uint64_t inter = 0, uni = 0;
    for (std::size_t i = 0, n = static_cast<std::size_t>(full_w) * full_h; i < n; ++i) {
        const bool a = f1.color.data[i * 4 + 3] != 0, b = matte.data[i] >= 128;
        inter += (a && b) ? 1 : 0;
        uni += (a || b) ? 1 : 0;
    }
    fit.iou = uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
    return fit;
}

}  // namespace facetex
