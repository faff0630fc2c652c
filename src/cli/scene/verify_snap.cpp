// Coverage and candidate triangles for a port with fewer sub-pixel bits (SPEC.md §7.4 "Fewer sub-pixel bits");
// the argument is in verify_snap.hpp. Every test here is in binary64 on values exact from binary32 corners,
// with a margin of 2^-20 px on the side that loosens the verdict (a centre that close to a tie is treated as
// either), so the classification does not hinge on the last bit of a product.
#include "verify_snap.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

namespace facetex::verify {

namespace {

constexpr double kMarginPx = 1.0 / 1048576.0;  // 2^-20 px
// The port's binary32 depth: interpolation and clamping, 2^-20 of the [0, 1] range.
constexpr double kDepthSlack = 1.0 / 1048576.0;

// Edge k runs from corner k+1 to corner k+2 (opposite corner k); f_k(c) = (x1 − cx)(y2 − cy) − (x2 − cx)(y1 − cy)
// with (1, 2) = (k+1, k+2): > 0 inside a counter-clockwise triangle. ∂f/∂cx = y1 − y2, ∂f/∂cy = x2 − x1.
double edge_f(const SnapIndex::Geom& g, int k, double cx, double cy) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    return (g.x[a] - cx) * (g.y[b] - cy) - (g.x[b] - cx) * (g.y[a] - cy);
}
double edge_reach(const SnapIndex::Geom& g, int k, double d) {  // max |Δf| over the box B(c, d)
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    return d * (std::fabs(g.y[a] - g.y[b]) + std::fabs(g.x[b] - g.x[a]));
}
double edge_len1(const SnapIndex::Geom& g, int k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    return std::fabs(g.y[a] - g.y[b]) + std::fabs(g.x[b] - g.x[a]);
}

// Box B(c, d) meets / lies inside the triangle (separating axes: x, y — the pixel range — and the three edge
// normals). Orientation-free: the sign of `cross` orients the edge functions.
bool box_meets(const SnapIndex::Geom& g, double cx, double cy, double d) {
    if (g.cross == 0.0) return true;  // a segment: its bounding box met (the caller's range) is enough
    const double s = g.cross > 0.0 ? 1.0 : -1.0;
    for (int k = 0; k < 3; ++k)
        if (s * edge_f(g, k, cx, cy) + edge_reach(g, k, d) < -kMarginPx * edge_len1(g, k)) return false;
    return true;
}
bool box_inside(const SnapIndex::Geom& g, double cx, double cy, double d) {
    if (!g.robust) return false;
    const double s = g.cross > 0.0 ? 1.0 : -1.0;
    for (int k = 0; k < 3; ++k)
        if (!(s * edge_f(g, k, cx, cy) - edge_reach(g, k, d) > kMarginPx * edge_len1(g, k))) return false;
    return true;
}
// Segment a→b meets the box: bounding boxes overlap and the box's corners are not all on one side of the line.
bool segment_meets_box(double ax, double ay, double bx, double by, double cx, double cy, double d) {
    const double e = d + kMarginPx;
    if (std::max(ax, bx) < cx - e || std::min(ax, bx) > cx + e || std::max(ay, by) < cy - e || std::min(ay, by) > cy + e)
        return false;
    const double nx = by - ay, ny = ax - bx;
    return std::fabs(nx * (cx - ax) + ny * (cy - ay)) <= e * (std::fabs(nx) + std::fabs(ny));
}

double pixel_wx(std::size_t pixel, int W) { return double(pixel % std::size_t(W)) + 0.5; }
double pixel_wy(std::size_t pixel, int W, int H) { return double(H - 1 - int(pixel / std::size_t(W))) + 0.5; }

// The watertight-patch rule of verify_snap.hpp over the robust, drawn triangles `P` whose box test passed:
// every edge of theirs that meets the box has its reverse (same binary32 corners, opposite direction once each
// triangle is oriented counter-clockwise) in another of them.
// Triangles with an unpartnered crossing edge are dropped until none is left to drop (a closed surface at the
// centre still counts when an unrelated silhouette edge of the same facing also crosses the box); what remains
// satisfies the rule by itself, so the centre is covered when anything remains. P is reordered/shrunk.
bool patch_covers(const SnapIndex& x, const std::vector<AttributeExport::Primitive>& prims,
                  std::vector<std::uint32_t>& P, double cx, double cy) {
    if (P.empty()) return false;
    struct E {
        float ax, ay, bx, by;
    };
    auto edge_of = [&](std::uint32_t p, int k) {
        const auto& pr = prims[p];
        const bool ccw = x.geom[p].cross > 0.0;
        int a = (k + 1) % 3, b = (k + 2) % 3;
        if (!ccw) std::swap(a, b);
        return E{pr.x[a], pr.y[a], pr.x[b], pr.y[b]};
    };
    auto same = [](float u, float v) { return std::memcmp(&u, &v, sizeof u) == 0; };
    auto partnered = [&](std::uint32_t p) {
        for (int k = 0; k < 3; ++k) {
            const E e = edge_of(p, k);
            if (!segment_meets_box(e.ax, e.ay, e.bx, e.by, cx, cy, x.d)) continue;
            bool shared = false;
            for (std::uint32_t q : P) {
                if (q == p) continue;
                for (int j = 0; j < 3 && !shared; ++j) {
                    const E f = edge_of(q, j);
                    shared = same(f.ax, e.bx) && same(f.ay, e.by) && same(f.bx, e.ax) && same(f.by, e.ay);
                }
                if (shared) break;
            }
            if (!shared) return false;
        }
        return true;
    };
    for (bool dropped = true; dropped && !P.empty();) {
        dropped = false;
        for (std::size_t i = 0; i < P.size(); ++i)
            if (!partnered(P[i])) {
                P.erase(P.begin() + std::ptrdiff_t(i));
                dropped = true;
                break;
            }
    }
    return !P.empty();
}

// The depth range the port may give primitive p at the centre: its plane over B(c, d), ± kDepthSlack, clamped.
void depth_range(const SnapIndex& x, std::uint32_t p, double cx, double cy, double* lo, double* hi) {
    const SnapIndex::Geom& g = x.geom[p];
    if (!g.robust) {
        *lo = 0.0, *hi = 1.0;
        return;
    }
    const double z = g.z0 + g.zx * (cx - g.x[0]) + g.zy * (cy - g.y[0]);
    const double r = x.d * (std::fabs(g.zx) + std::fabs(g.zy)) + kDepthSlack;
    *lo = std::min(std::max(z - r, 0.0), 1.0);
    *hi = std::min(std::max(z + r, 0.0), 1.0);
}

}  // namespace

void candidate_depth(const SnapIndex& x, std::uint32_t prim, std::size_t pixel, double* lo, double* hi) {
    depth_range(x, prim, pixel_wx(pixel, x.width), pixel_wy(pixel, x.width, x.height), lo, hi);
}

void build_snap_index(SnapIndex& x, const std::vector<AttributeExport::Primitive>& prims,
                      const std::vector<std::uint32_t>& prim_part, const std::vector<Shading>& shadings, int width,
                      int height, double d) {
    assert(prims.size() == prim_part.size());
    x.d = d, x.width = width, x.height = height;
    x.all_tested = x.all_off = true;
    for (const Shading& s : shadings) {
        x.all_tested = x.all_tested && s.depth_func != DepthFunc::always && s.depth_write;
        x.all_off = x.all_off && s.depth_func == DepthFunc::always;
    }
    x.geom.assign(prims.size(), SnapIndex::Geom{});
    for (std::size_t p = 0; p < prims.size(); ++p) {
        SnapIndex::Geom& g = x.geom[p];
        for (int c = 0; c < 3; ++c) g.x[c] = double(prims[p].x[c]), g.y[c] = double(prims[p].y[c]);
        const double ux = g.x[1] - g.x[0], uy = g.y[1] - g.y[0], vx = g.x[2] - g.x[0], vy = g.y[2] - g.y[0];
        g.cross = ux * vy - vx * uy;
        // Each difference moves by ≤ 2d: |Δcross| ≤ 2d·(|ux| + |vy| + |vx| + |uy|) + 2·(2d)².
        const double flip = 2.0 * d * (std::fabs(ux) + std::fabs(vy) + std::fabs(vx) + std::fabs(uy)) + 8.0 * d * d;
        g.robust = std::isfinite(g.cross) && std::fabs(g.cross) > flip;
        const Cull cull = shadings[prim_part[p]].cull;
        const bool front = g.cross > 0.0;
        g.drawn = !g.robust || cull == Cull::none || (cull == Cull::back) == front;
        if (g.robust) {
            const double z0 = double(prims[p].z[0]), dz1 = double(prims[p].z[1]) - z0, dz2 = double(prims[p].z[2]) - z0;
            g.z0 = z0;
            g.zx = (dz1 * vy - dz2 * uy) / g.cross;
            g.zy = (ux * dz2 - vx * dz1) / g.cross;
        }
    }
    // Two passes over every drawn primitive's pixel range (centres within d of its bounding box): count, fill.
    const std::size_t n = std::size_t(width) * std::size_t(height);
    x.first.assign(n + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<std::uint32_t> next;
        if (pass == 1) {
            for (std::size_t i = 1; i <= n; ++i) x.first[i] += x.first[i - 1];
            x.entries.resize(x.first[n]);
            next.assign(x.first.begin(), x.first.end() - 1);
        }
        for (std::size_t p = 0; p < prims.size(); ++p) {
            const SnapIndex::Geom& g = x.geom[p];
            if (!g.drawn) continue;
            const double x0 = std::min({g.x[0], g.x[1], g.x[2]}) - d - kMarginPx, x1 = std::max({g.x[0], g.x[1], g.x[2]}) + d + kMarginPx;
            const double y0 = std::min({g.y[0], g.y[1], g.y[2]}) - d - kMarginPx, y1 = std::max({g.y[0], g.y[1], g.y[2]}) + d + kMarginPx;
            if (!(x1 >= 0.5 && x0 <= width - 0.5 && y1 >= 0.5 && y0 <= height - 0.5)) continue;  // NaN skips too
            const int px0 = std::max(0, int(std::ceil(x0 - 0.5))), px1 = std::min(width - 1, int(std::floor(x1 - 0.5)));
            const int py0 = std::max(0, int(std::ceil(y0 - 0.5))), py1 = std::min(height - 1, int(std::floor(y1 - 0.5)));
            for (int py = py0; py <= py1; ++py)
                for (int px = px0; px <= px1; ++px) {
                    const double cx = px + 0.5, cy = py + 0.5;
                    if (!box_meets(g, cx, cy, d)) continue;
                    const std::size_t i = std::size_t(height - 1 - py) * std::size_t(width) + std::size_t(px);
                    if (pass == 0) {
                        ++x.first[i + 1];
                    } else {
                        x.entries[next[i]++] = SnapIndex::Entry{std::uint32_t(p), box_inside(g, cx, cy, d)};
                    }
                }
        }
    }
}

void snap_pixel(const SnapIndex& x, const std::vector<AttributeExport::Primitive>& prims,
                const std::vector<std::uint32_t>& prim_part, std::size_t pixel, bool blending, SnapPixel& out) {
    out.may = out.must = false;
    out.cands.clear();
    const double cx = pixel_wx(pixel, x.width), cy = pixel_wy(pixel, x.width, x.height);
    std::vector<std::uint32_t>& patch = out.patch;
    patch.clear();
    for (std::uint32_t k = x.first[pixel]; k < x.first[pixel + 1]; ++k) {
        const SnapIndex::Entry& e = x.entries[k];
        out.may = true;
        out.must = out.must || e.inside;
        if (x.geom[e.prim].robust) patch.push_back(e.prim);
        const std::uint32_t part = prim_part[e.prim], tri = prims[e.prim].triangle;
        if (!out.cands.empty() && out.cands.back().part == part && out.cands.back().triangle == tri) {
            // Another fan triangle of the same one (one plane): it stands for both when it certainly covers
            // the centre, or is the better conditioned (larger area) of two that do not.
            SnapPixel::Cand& c = out.cands.back();
            if ((e.inside && !c.inside) ||
                (e.inside == c.inside && std::fabs(x.geom[e.prim].cross) > std::fabs(x.geom[c.prim].cross)))
                c.prim = e.prim;
            c.inside = c.inside || e.inside;
            continue;
        }
        out.cands.push_back(SnapPixel::Cand{part, tri, e.prim, e.inside});
    }
    // Robust triangles of one orientation only form a patch (a fold between a front and a back face is an edge).
    bool patch_must = false;
    if (!out.must && !patch.empty()) {
        out.front.clear(), out.back.clear();
        for (std::uint32_t p : patch) (x.geom[p].cross > 0.0 ? out.front : out.back).push_back(p);
        patch_must = patch_covers(x, prims, out.front, cx, cy) || patch_covers(x, prims, out.back, cx, cy);
        out.must = patch_must;
    }
    // Depth (every part tested, less / lequal, with depth writes): a candidate certainly farther than one that
    // certainly covers the centre is never the last writer, and, blending, never passes after it. Every part
    // with the test off: nothing drawn before the last certain writer survives it. Anything else: no filter.
    const bool tested = x.all_tested, off = x.all_off;
    if (out.cands.size() <= 1 || (!tested && !off)) return;
    std::vector<SnapPixel::Cand>& keep = out.keep;
    keep.clear();
    if (tested && blending) {  // only a certain writer drawn earlier rejects a fragment
        double cap = 1.0;
        for (const SnapPixel::Cand& c : out.cands) {
            double lo, hi;
            depth_range(x, c.prim, cx, cy, &lo, &hi);
            if (lo <= cap) keep.push_back(c);
            if (c.inside) cap = std::min(cap, hi);
        }
    } else if (tested) {
        double cap = 1.0;
        for (const SnapPixel::Cand& c : out.cands)
            if (c.inside) {
                double lo, hi;
                depth_range(x, c.prim, cx, cy, &lo, &hi);
                cap = std::min(cap, hi);
            }
        if (patch_must) {  // one of the patch's triangles covers the centre: the nearest is at most its farthest
            double far = 0.0;
            for (std::uint32_t p : out.front.empty() ? out.back : out.front) {
                double lo, hi;
                depth_range(x, p, cx, cy, &lo, &hi);
                far = std::max(far, hi);
            }
            cap = std::min(cap, far);
        }
        for (const SnapPixel::Cand& c : out.cands) {
            double lo, hi;
            depth_range(x, c.prim, cx, cy, &lo, &hi);
            if (lo <= cap) keep.push_back(c);
        }
    } else {
        std::size_t last = 0;
        for (std::size_t k = 0; k < out.cands.size(); ++k)
            if (out.cands[k].inside && !blending) last = k;
        keep.assign(out.cands.begin() + std::ptrdiff_t(last), out.cands.end());
    }
    out.cands.swap(keep);
}

bool primitive_attributes(const AttributeExport::Primitive& p, double wx, double wy, float out[15]) {
    double x[3], y[3];
    for (int c = 0; c < 3; ++c) x[c] = double(p.x[c]), y[c] = double(p.y[c]);
    const double A = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    if (!(A != 0.0) || !std::isfinite(A)) return false;
    double W[3], Wx[3], Wy[3];
    for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const double lam = ((x[a] - wx) * (y[b] - wy) - (x[b] - wx) * (y[a] - wy)) / A;  // barycentric of corner k
        const double q = double(p.q[k]);
        W[k] = lam * q;
        Wx[k] = (y[a] - y[b]) / A * q;
        Wy[k] = (x[b] - x[a]) / A * q;
    }
    const double S = (W[0] + W[1]) + W[2];
    if (!(S > 0.0)) return false;
    for (int j = 0; j < 5; ++j) {
        const double aj = ((W[0] * double(p.a[0][j]) + W[1] * double(p.a[1][j])) + W[2] * double(p.a[2][j])) / S;
        double gx = 0.0, gy = 0.0;
        for (int k = 0; k < 3; ++k) {
            gx = gx + Wx[k] * (double(p.a[k][j]) - aj);
            gy = gy + Wy[k] * (double(p.a[k][j]) - aj);
        }
        out[j] = float(aj);
        out[5 + j] = float(gx / S);
        out[10 + j] = float(gy / S);
    }
    return true;
}

}  // namespace facetex::verify
