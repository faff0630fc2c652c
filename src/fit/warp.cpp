// The photo warp of --deform warp (facetex/warp.hpp, SPEC.md §6.16): a regularised thin-plate spline through
// the pin residuals and zero-displacement contour anchors, evaluated on a coarse grid, the photo resampled
// through it. binary64 in the order written; only det_log for the kernel; the samples in 8-bit fixed point.
#include "facetex/warp.hpp"

#include "facetex/detmath.hpp"

#include <cassert>
#include <cmath>
#include <cstdint>

namespace facetex {

namespace {

double dist2(const glm::dvec2& a, const glm::dvec2& b) {
    const double dx = a.x - b.x, dy = a.y - b.y;
    return (dx * dx) + (dy * dy);
}

// rne(v) as int32 for v clamped to [−2^30, 2^30]; NaN → −2^30 (the sampler's rule, in binary64).
std::int32_t round_clamped(double v) {
    const double lim = 1073741824.0;
    if (!(v > -lim)) v = -lim;
    if (v > lim) v = lim;
    return static_cast<std::int32_t>(std::nearbyint(v));  // default rounding mode: to nearest, ties to even
}

// floor(s / 256) for any int32 s, biased so that no negative value is shifted (SPEC.md §5.8).
std::int32_t floor256(std::int32_t s) {
    return static_cast<std::int32_t>(((static_cast<std::int64_t>(s) + 2147483648LL) >> 8) - 8388608LL);
}

int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

}  // namespace

double tps_kernel(double s) { return s > 0.0 ? s * det_log(s) : 0.0; }

bool solve_dense(int n, std::vector<double>& a, std::vector<double>& b, int nrhs) {
    assert(a.size() == std::size_t(n) * std::size_t(n) && b.size() == std::size_t(n) * std::size_t(nrhs));
    const auto A = [&](int r, int c) -> double& { return a[std::size_t(r) * std::size_t(n) + std::size_t(c)]; };
    const auto B = [&](int r, int c) -> double& { return b[std::size_t(r) * std::size_t(nrhs) + std::size_t(c)]; };
    for (int k = 0; k < n; ++k) {
        int piv = k;
        double best = std::fabs(A(k, k));
        for (int r = k + 1; r < n; ++r)
            if (std::fabs(A(r, k)) > best) {  // strictly larger: ties keep the lowest row
                best = std::fabs(A(r, k));
                piv = r;
            }
        if (!(best > 0.0) || !std::isfinite(best)) return false;
        if (piv != k) {
            for (int c = 0; c < n; ++c) std::swap(A(k, c), A(piv, c));
            for (int c = 0; c < nrhs; ++c) std::swap(B(k, c), B(piv, c));
        }
        const double p = A(k, k);
        for (int i = k + 1; i < n; ++i) {
            const double m = A(i, k) / p;
            if (m == 0.0) continue;  // subtracting 0·x changes nothing (x finite): skipped for speed
            for (int j = k; j < n; ++j) A(i, j) -= m * A(k, j);
            for (int c = 0; c < nrhs; ++c) B(i, c) -= m * B(k, c);
        }
    }
    for (int i = n - 1; i >= 0; --i)
        for (int c = 0; c < nrhs; ++c) {
            double s = B(i, c);
            for (int j = i + 1; j < n; ++j) s -= A(i, j) * B(j, c);
            B(i, c) = s / A(i, i);
        }
    return true;
}

Result<ThinPlateSpline> fit_tps(const std::vector<glm::dvec2>& points, const std::vector<glm::dvec2>& values,
                                double lambda, double scale) {
    assert(points.size() == values.size() && scale > 0.0 && lambda >= 0.0);
    const int n = static_cast<int>(points.size());
    if (n < 3) return Error("thin-plate spline: " + std::to_string(n) + " control points, need at least 3");
    ThinPlateSpline t;
    t.scale = scale;
    for (const glm::dvec2& p : points) t.centres.push_back(glm::dvec2(p.x / scale, p.y / scale));
    const int N = n + 3;
    std::vector<double> a(std::size_t(N) * std::size_t(N), 0.0), b(std::size_t(N) * 2, 0.0);
    for (int i = 0; i < n; ++i) {
        double* row = &a[std::size_t(i) * std::size_t(N)];
        for (int j = 0; j < n; ++j) row[j] = tps_kernel(dist2(t.centres[std::size_t(i)], t.centres[std::size_t(j)]));
        row[i] = row[i] + lambda;
        row[n] = 1.0;
        row[n + 1] = t.centres[std::size_t(i)].x;
        row[n + 2] = t.centres[std::size_t(i)].y;
        a[std::size_t(n) * std::size_t(N) + std::size_t(i)] = 1.0;
        a[std::size_t(n + 1) * std::size_t(N) + std::size_t(i)] = t.centres[std::size_t(i)].x;
        a[std::size_t(n + 2) * std::size_t(N) + std::size_t(i)] = t.centres[std::size_t(i)].y;
        b[std::size_t(i) * 2] = values[std::size_t(i)].x;
        b[std::size_t(i) * 2 + 1] = values[std::size_t(i)].y;
    }
    if (!solve_dense(N, a, b, 2))
        return Error("thin-plate spline: singular system (" + std::to_string(n) +
                     " control points: coincident, or collinear without regularisation)");
    for (int i = 0; i < n; ++i) t.weights.push_back(glm::dvec2(b[std::size_t(i) * 2], b[std::size_t(i) * 2 + 1]));
    t.a0 = glm::dvec2(b[std::size_t(n) * 2], b[std::size_t(n) * 2 + 1]);
    t.a1 = glm::dvec2(b[std::size_t(n + 1) * 2], b[std::size_t(n + 1) * 2 + 1]);
    t.a2 = glm::dvec2(b[std::size_t(n + 2) * 2], b[std::size_t(n + 2) * 2 + 1]);
    return t;
}

glm::dvec2 eval_tps(const ThinPlateSpline& t, const glm::dvec2& x) {
    const glm::dvec2 u(x.x / t.scale, x.y / t.scale);
    double fx = (t.a0.x + (t.a1.x * u.x)) + (t.a2.x * u.y);
    double fy = (t.a0.y + (t.a1.y * u.x)) + (t.a2.y * u.y);
    for (std::size_t j = 0; j < t.centres.size(); ++j) {
        const double k = tps_kernel(dist2(u, t.centres[j]));
        fx += t.weights[j].x * k;
        fy += t.weights[j].y * k;
    }
    return {fx, fy};
}

void scan_extremes(const Image& mask, int lines, std::vector<glm::dvec2>& pos, std::vector<bool>& found) {
    assert(mask.channels == 1 && lines >= 1);
    const int W = mask.width, H = mask.height;
    const auto fg = [&](int x, int y) { return mask.data[std::size_t(y) * std::size_t(W) + std::size_t(x)] >= 128; };
    pos.assign(std::size_t(4) * std::size_t(lines), glm::dvec2(0.0));
    found.assign(std::size_t(4) * std::size_t(lines), false);
    for (int k = 0; k < lines; ++k) {
        const int y = static_cast<int>((std::int64_t(2 * k + 1) * H) / (2 * std::int64_t(lines)));
        int lo = -1, hi = -1;
        for (int x = 0; x < W; ++x)
            if (fg(x, y)) {
                if (lo < 0) lo = x;
                hi = x;
            }
        if (lo >= 0) {
            pos[std::size_t(2 * k)] = glm::dvec2(lo + 0.5, y + 0.5);
            pos[std::size_t(2 * k + 1)] = glm::dvec2(hi + 0.5, y + 0.5);
            found[std::size_t(2 * k)] = found[std::size_t(2 * k + 1)] = true;
        }
    }
    for (int k = 0; k < lines; ++k) {
        const int x = static_cast<int>((std::int64_t(2 * k + 1) * W) / (2 * std::int64_t(lines)));
        int lo = -1, hi = -1;
        for (int y = 0; y < H; ++y)
            if (fg(x, y)) {
                if (lo < 0) lo = y;
                hi = y;
            }
        if (lo >= 0) {
            const std::size_t i = std::size_t(2 * lines + 2 * k);
            pos[i] = glm::dvec2(x + 0.5, lo + 0.5);
            pos[i + 1] = glm::dvec2(x + 0.5, hi + 0.5);
            found[i] = found[i + 1] = true;
        }
    }
}

std::vector<WarpControl> contour_anchors(const Image& matte, const Image* silhouette, int lines, double pin_gap,
                                         double anchor_gap, const std::vector<glm::dvec2>& avoid) {
    std::vector<glm::dvec2> mp, tp;
    std::vector<bool> mf, tf;
    scan_extremes(matte, lines, mp, mf);
    if (silhouette) {
        assert(silhouette->width == matte.width && silhouette->height == matte.height);
        scan_extremes(*silhouette, lines, tp, tf);
    }
    std::vector<WarpControl> cand;
    for (std::size_t i = 0; i < mp.size(); ++i) {
        if (!mf[i]) continue;
        if (!silhouette) {
            cand.push_back(WarpControl{mp[i], glm::dvec2(0.0)});
            continue;
        }
        if (!tf[i]) continue;
        const bool row = i < std::size_t(2 * lines);
        cand.push_back(WarpControl{tp[i], row ? glm::dvec2(mp[i].x - tp[i].x, 0.0) : glm::dvec2(0.0, mp[i].y - tp[i].y)});
    }
    const double pg2 = pin_gap * pin_gap, ag2 = anchor_gap * anchor_gap;
    std::vector<WarpControl> kept;
    for (const WarpControl& c : cand) {
        bool ok = true;
        for (const glm::dvec2& q : avoid)
            if (dist2(c.at, q) < pg2) ok = false;
        for (const WarpControl& q : kept)
            if (dist2(c.at, q.at) < ag2) ok = false;
        if (ok) kept.push_back(c);
    }
    return kept;
}

DisplacementGrid tps_grid(const ThinPlateSpline& tps, int width, int height, int cell) {
    assert(cell >= 1 && width >= 1 && height >= 1);
    DisplacementGrid g;
    g.cell = cell;
    g.nx = (width + cell - 1) / cell + 1;
    g.ny = (height + cell - 1) / cell + 1;
    g.d.resize(std::size_t(g.nx) * std::size_t(g.ny));
    for (int gy = 0; gy < g.ny; ++gy)
        for (int gx = 0; gx < g.nx; ++gx)
            g.d[std::size_t(gy) * std::size_t(g.nx) + std::size_t(gx)] =
                eval_tps(tps, glm::dvec2(double(cell) * gx, double(cell) * gy));
    return g;
}

glm::dvec2 grid_displacement(const DisplacementGrid& g, const glm::dvec2& x) {
    const double C = g.cell;
    const int gx = clampi(static_cast<int>(std::floor(x.x / C)), 0, g.nx - 2);
    const int gy = clampi(static_cast<int>(std::floor(x.y / C)), 0, g.ny - 2);
    const double tx = (x.x - (C * gx)) / C, ty = (x.y - (C * gy)) / C;
    const std::size_t i00 = std::size_t(gy) * std::size_t(g.nx) + std::size_t(gx);
    const glm::dvec2 d00 = g.d[i00], d10 = g.d[i00 + 1], d01 = g.d[i00 + std::size_t(g.nx)],
                     d11 = g.d[i00 + std::size_t(g.nx) + 1];
    glm::dvec2 out;
    for (int c = 0; c < 2; ++c) {
        const double top = (d00[c] * (1.0 - tx)) + (d10[c] * tx);
        const double bottom = (d01[c] * (1.0 - tx)) + (d11[c] * tx);
        out[c] = (top * (1.0 - ty)) + (bottom * ty);
    }
    return out;
}

std::vector<std::int32_t> warp_coords(const DisplacementGrid& g, int W, int H) {
    std::vector<std::int32_t> st(std::size_t(W) * std::size_t(H) * 2);
    // grid_displacement's arithmetic with its per-column and per-row parts hoisted (the same operations on the
    // same operands: the same results).
    const double C = g.cell;
    std::vector<int> gxs(static_cast<std::size_t>(W));
    std::vector<double> txs(static_cast<std::size_t>(W));
    for (int i = 0; i < W; ++i) {
        const double x = i + 0.5;
        gxs[std::size_t(i)] = clampi(static_cast<int>(std::floor(x / C)), 0, g.nx - 2);
        txs[std::size_t(i)] = (x - (C * gxs[std::size_t(i)])) / C;
    }
    for (int j = 0; j < H; ++j) {
        const double y = j + 0.5;
        const int gy = clampi(static_cast<int>(std::floor(y / C)), 0, g.ny - 2);
        const double ty = (y - (C * gy)) / C;
        std::int32_t* o = &st[std::size_t(j) * std::size_t(W) * 2];
        for (int i = 0; i < W; ++i) {
            const int gx = gxs[std::size_t(i)];
            const double tx = txs[std::size_t(i)];
            const std::size_t i00 = std::size_t(gy) * std::size_t(g.nx) + std::size_t(gx);
            const glm::dvec2 d00 = g.d[i00], d10 = g.d[i00 + 1], d01 = g.d[i00 + std::size_t(g.nx)],
                             d11 = g.d[i00 + std::size_t(g.nx) + 1];
            const double p[2] = {i + 0.5, y};
            for (int c = 0; c < 2; ++c) {
                const double top = (d00[c] * (1.0 - tx)) + (d10[c] * tx);
                const double bottom = (d01[c] * (1.0 - tx)) + (d11[c] * tx);
                const double d = (top * (1.0 - ty)) + (bottom * ty);
                o[2 * i + c] = round_clamped((p[c] + d) * 256.0) - 128;
            }
        }
    }
    return st;
}

namespace {

// resample for CH channels (CH = 0: img.channels at run time): the same arithmetic, the channel loop unrolled.
template <int CH>
void resample_rows(const Image& img, const std::vector<std::int32_t>& st, Image& out) {
    const int W = img.width, H = img.height;
    const std::size_t ch = CH > 0 ? std::size_t(CH) : std::size_t(img.channels);
    const std::uint8_t* src = img.data.data();
    for (std::size_t k = 0; k < std::size_t(W) * std::size_t(H); ++k) {
        const std::int32_t S = st[2 * k], T = st[2 * k + 1];
        const std::int32_t x0 = floor256(S), y0 = floor256(T);
        const std::uint32_t fx = static_cast<std::uint32_t>(S - x0 * 256), fy = static_cast<std::uint32_t>(T - y0 * 256);
        const std::size_t xa = std::size_t(clampi(x0, 0, W - 1)) * ch, xb = std::size_t(clampi(x0 + 1, 0, W - 1)) * ch;
        const std::size_t ya = std::size_t(clampi(y0, 0, H - 1)), yb = std::size_t(clampi(y0 + 1, 0, H - 1));
        const std::uint8_t* r0 = src + ya * std::size_t(W) * ch;
        const std::uint8_t* r1 = src + yb * std::size_t(W) * ch;
        std::uint8_t* o = &out.data[k * ch];
        for (std::size_t c = 0; c < ch; ++c) {
            const std::uint32_t top = (std::uint32_t(r0[xa + c]) * (256u - fx) + std::uint32_t(r0[xb + c]) * fx + 128u) >> 8;
            const std::uint32_t bot = (std::uint32_t(r1[xa + c]) * (256u - fx) + std::uint32_t(r1[xb + c]) * fx + 128u) >> 8;
            o[c] = static_cast<std::uint8_t>((top * (256u - fy) + bot * fy + 128u) >> 8);
        }
    }
}

}  // namespace

Image resample(const Image& img, const std::vector<std::int32_t>& st) {
    assert(st.size() == std::size_t(img.width) * std::size_t(img.height) * 2);
    Image out(img.width, img.height, img.channels);
    if (img.channels == 3) resample_rows<3>(img, st, out);
    else if (img.channels == 1) resample_rows<1>(img, st, out);
    else resample_rows<0>(img, st, out);
    return out;
}

Image warp_image(const Image& img, const DisplacementGrid& g) { return resample(img, warp_coords(g, img.width, img.height)); }

bool warp_is_identity(const std::vector<glm::dvec2>& template_px, const std::vector<glm::dvec2>& photo_px,
                      const WarpParams& p) {
    assert(template_px.size() == photo_px.size());
    for (std::size_t i = 0; i < template_px.size(); ++i) {
        const double dx = photo_px[i].x - template_px[i].x, dy = photo_px[i].y - template_px[i].y;
        if (!(std::fabs(dx) <= p.identity_px && std::fabs(dy) <= p.identity_px)) return false;
    }
    return true;
}

Result<PhotoWarpResult> warp_photo(Image& photo, Image& matte, const Image* silhouette,
                                   const std::vector<glm::dvec2>& template_px, const std::vector<glm::dvec2>& photo_px,
                                   const WarpParams& p) {
    assert(template_px.size() == photo_px.size());
    assert(photo.width == matte.width && photo.height == matte.height && matte.channels == 1);
    PhotoWarpResult r;
    // The pins, a repeated template position left out (the system would be singular at λ = 0).
    std::vector<glm::dvec2> q, v, ph;
    for (std::size_t i = 0; i < template_px.size(); ++i) {
        bool dup = false;
        for (const glm::dvec2& e : q)
            if (e.x == template_px[i].x && e.y == template_px[i].y) dup = true;
        if (dup) continue;
        q.push_back(template_px[i]);
        ph.push_back(photo_px[i]);
        v.push_back(photo_px[i] - template_px[i]);
    }
    r.pins = static_cast<int>(q.size());
    const bool identity = warp_is_identity(template_px, photo_px, p);
    double ss = 0.0;
    for (const glm::dvec2& d : v) ss += (d.x * d.x) + (d.y * d.y);
    r.rms_before_px = q.empty() ? 0.0 : std::sqrt(ss / double(q.size()));
    if (identity) {
        r.rms_after_px = r.rms_before_px;
        return r;
    }
    const int W = photo.width, H = photo.height;
    const double D = W > H ? W : H;
    const std::vector<WarpControl> anchors =
        contour_anchors(matte, silhouette, p.contour_lines, p.anchor_pin_gap * D, p.anchor_anchor_gap * D, q);
    r.anchors = static_cast<int>(anchors.size());
    std::vector<glm::dvec2> pts = q, vals = v;
    for (const WarpControl& a : anchors) {
        pts.push_back(a.at);
        vals.push_back(a.value);
    }
    auto tps = fit_tps(pts, vals, p.lambda, D);
    if (!tps) return tps.error();
    const int Wi = W > H ? W : H, cell = Wi / p.grid_cells > 1 ? Wi / p.grid_cells : 1;
    r.grid_cell_px = cell;
    const DisplacementGrid g = tps_grid(*tps, W, H, cell);
    // The largest displacement on the person: over the nodes whose pixel (the node's position, clamped to the
    // image) is matte foreground (far outside every control point the spline's extrapolation means nothing).
    double m2 = 0.0;
    for (int gy = 0; gy < g.ny; ++gy)
        for (int gx = 0; gx < g.nx; ++gx) {
            const int x = clampi(g.cell * gx, 0, W - 1), y = clampi(g.cell * gy, 0, H - 1);
            if (matte.data[std::size_t(y) * std::size_t(W) + std::size_t(x)] < 128) continue;
            const glm::dvec2 d = g.d[std::size_t(gy) * std::size_t(g.nx) + std::size_t(gx)];
            const double l2 = (d.x * d.x) + (d.y * d.y);
            if (l2 > m2) m2 = l2;
        }
    r.max_displacement_px = std::sqrt(m2);
    ss = 0.0;
    for (std::size_t i = 0; i < q.size(); ++i) {
        const glm::dvec2 d = grid_displacement(g, q[i]);
        const double ex = (q[i].x + d.x) - ph[i].x, ey = (q[i].y + d.y) - ph[i].y;
        ss += (ex * ex) + (ey * ey);
    }
    r.rms_after_px = std::sqrt(ss / double(q.size()));
    const std::vector<std::int32_t> st = warp_coords(g, W, H);  // once for both images
    photo = resample(photo, st);
    matte = resample(matte, st);
    r.grid = g;
    r.warped = true;
    return r;
}

}  // namespace facetex
