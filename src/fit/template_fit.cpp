// The non-rigid template fit (facetex/fit.hpp fit_template, SPEC.md §6.15): node displacements D (the basis of
// nodes.cpp), each view's pose and the focal length(s) minimise
//   E = Σ_views Σ_pins |π_v(P_pin(D)) − x_pin|²                       (pins, px²)
//     + λ_L s² Σ_nodes |D_j − mean_{k ∈ N(j)} D_k|²                    (smooth: the node graph's Laplacian)
//     + λ_0 s² Σ_nodes |D_j|²                                          (rest: the gauge, and no pin → no motion)
// by Levenberg–Marquardt on the dense normal equations (Gauss–Newton Hessian, Marquardt damping μ·diag H),
// binary64, every sum in the order written. s (px per model unit) makes the displacement terms pixels, so the
// weights do not depend on the mesh's units.
#include "facetex/fit.hpp"

#include "../camera/camera_internal.hpp"

#include "facetex/raster.hpp"
#include "facetex/texture.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace facetex {

using camera_detail::cayley_pose_step;
using camera_detail::cholesky_solve;

namespace {

// A pin in the basis: its rest point and the nodes that move it, with their coefficients.
struct BasisPin {
    glm::dvec3 rest{0.0};                                   // Σ_m bary[m]·p[vertex[m]]
    std::array<Index, 3 * kNodeInfluence> node{};           // distinct nodes, ascending
    std::array<double, 3 * kNodeInfluence> coef{};          // Σ over (m, n) with that node of bary[m]·w[vertex[m]][n]
    int n = 0;
    glm::dvec2 pixel{0.0};
};

BasisPin basis_pin(const std::vector<glm::vec3>& positions, const DeformBasis& b, const FitPin& pin) {
    BasisPin o;
    o.pixel = pin.pixel;
    for (int m = 0; m < 3; ++m) {
        const glm::vec3& p = positions[pin.vertex[static_cast<std::size_t>(m)]];
        const double w = pin.bary[static_cast<std::size_t>(m)];
        o.rest.x = o.rest.x + (w * static_cast<double>(p.x));
        o.rest.y = o.rest.y + (w * static_cast<double>(p.y));
        o.rest.z = o.rest.z + (w * static_cast<double>(p.z));
    }
    for (int m = 0; m < 3; ++m) {
        const Index v = pin.vertex[static_cast<std::size_t>(m)];
        const double bm = pin.bary[static_cast<std::size_t>(m)];
        if (bm == 0.0) continue;
        for (int k = 0; k < kNodeInfluence; ++k) {
            const double c = bm * b.weight[v][static_cast<std::size_t>(k)];
            if (c == 0.0) continue;
            const Index node = b.node[v][static_cast<std::size_t>(k)];
            int j = 0;
            while (j < o.n && o.node[static_cast<std::size_t>(j)] < node) ++j;
            if (j < o.n && o.node[static_cast<std::size_t>(j)] == node) {
                o.coef[static_cast<std::size_t>(j)] = o.coef[static_cast<std::size_t>(j)] + c;
                continue;
            }
            for (int q = o.n; q > j; --q) {
                o.node[static_cast<std::size_t>(q)] = o.node[static_cast<std::size_t>(q - 1)];
                o.coef[static_cast<std::size_t>(q)] = o.coef[static_cast<std::size_t>(q - 1)];
            }
            o.node[static_cast<std::size_t>(j)] = node;
            o.coef[static_cast<std::size_t>(j)] = c;
            ++o.n;
        }
    }
    return o;
}

// The pin's point under displacements D: rest + Σ_j coef_j·D[node_j] (j ascending), per coordinate.
glm::dvec3 moved(const BasisPin& p, const std::vector<glm::dvec3>& D) {
    glm::dvec3 x = p.rest;
    for (int j = 0; j < p.n; ++j) {
        const glm::dvec3& d = D[p.node[static_cast<std::size_t>(j)]];
        const double c = p.coef[static_cast<std::size_t>(j)];
        x.x = x.x + (c * d.x);
        x.y = x.y + (c * d.y);
        x.z = x.z + (c * d.z);
    }
    return x;
}

struct State {
    std::vector<glm::dvec3> D;         // per node
    std::vector<PinholeCamera> cams;   // per view
};

struct Energy {
    double pins = 0.0, smooth = 0.0, rest = 0.0, contour = 0.0;
    double total() const { return ((pins + smooth) + rest) + contour; }
};

// The Laplacian of node j: D_j − (Σ_{k ∈ N(j)} D_k) / |N(j)| (neighbours ascending); zero without neighbours.
glm::dvec3 laplacian(const DeformBasis& b, const std::vector<glm::dvec3>& D, std::size_t j) {
    const std::vector<Index>& nb = b.neighbours[j];
    if (nb.empty()) return glm::dvec3(0.0);
    glm::dvec3 s(0.0);
    for (Index k : nb) {
        s.x = s.x + D[k].x;
        s.y = s.y + D[k].y;
        s.z = s.z + D[k].z;
    }
    const double n = static_cast<double>(nb.size());
    return glm::dvec3(D[j].x - (s.x / n), D[j].y - (s.y / n), D[j].z - (s.z / n));
}

double sq3(const glm::dvec3& a) { return ((a.x * a.x) + (a.y * a.y)) + (a.z * a.z); }

// Each view's Σ |residual|² (u² + v² per pin, pins in order); +inf when a pin is not in front of its camera.
std::vector<double> pin_sums(const State& s, const std::vector<std::vector<BasisPin>>& pins) {
    std::vector<double> out(pins.size(), 0.0);
    for (std::size_t v = 0; v < pins.size(); ++v)
        for (const BasisPin& p : pins[v]) {
            const camera_detail::PointJacobian pj = camera_detail::point_jacobian(s.cams[v], moved(p, s.D), p.pixel);
            const glm::dvec3 X = pinhole_camera_from_world(s.cams[v], moved(p, s.D));
            if (!(X.z < 0.0)) {
                out[v] = std::numeric_limits<double>::infinity();
                break;
            }
            out[v] = out[v] + ((pj.res[0] * pj.res[0]) + (pj.res[1] * pj.res[1]));
        }
    return out;
}

Energy energy(const State& s, const DeformBasis& b, const std::vector<std::vector<BasisPin>>& pins, double wl,
              double w0) {
    Energy e;
    for (double v : pin_sums(s, pins)) e.pins = e.pins + v;
    for (std::size_t j = 0; j < s.D.size(); ++j) {
        e.smooth = e.smooth + sq3(laplacian(b, s.D, j));
        e.rest = e.rest + sq3(s.D[j]);
    }
    e.smooth = wl * e.smooth;
    e.rest = w0 * e.rest;
    return e;
}

std::vector<double> rms_of(const std::vector<double>& sums, const std::vector<std::vector<BasisPin>>& pins) {
    std::vector<double> out;
    for (std::size_t v = 0; v < sums.size(); ++v)
        out.push_back(pins[v].empty() ? 0.0 : std::sqrt(sums[v] / static_cast<double>(pins[v].size())));
    return out;
}

// ---- the contour term ----

// Bilinear sdf at the continuous pixel (x, y) (centres at i + ½) and its gradient; false outside the map.
bool sample_sdf(const ContourMap& m, double x, double y, double& f, double& gx, double& gy) {
    const double u = x - 0.5, v = y - 0.5;
    if (!(u >= 0.0 && v >= 0.0 && u < m.width - 1 && v < m.height - 1)) return false;
    const int i = static_cast<int>(u), j = static_cast<int>(v);
    const double a = u - i, b = v - j;
    const std::size_t W = static_cast<std::size_t>(m.width);
    const double f00 = m.sdf[static_cast<std::size_t>(j) * W + i], f10 = m.sdf[static_cast<std::size_t>(j) * W + i + 1];
    const double f01 = m.sdf[(static_cast<std::size_t>(j) + 1) * W + i], f11 = m.sdf[(static_cast<std::size_t>(j) + 1) * W + i + 1];
    f = (((1.0 - a) * (1.0 - b)) * f00 + (a * (1.0 - b)) * f10) + (((1.0 - a) * b) * f01 + (a * b) * f11);
    gx = ((1.0 - b) * (f10 - f00)) + (b * (f11 - f01));
    gy = ((1.0 - a) * (f01 - f00)) + (a * (f11 - f10));
    return true;
}

// The pixel of P through c (no residual): point_jacobian against (0, 0).
glm::dvec2 project_px(const PinholeCamera& c, const glm::dvec3& P) {
    const camera_detail::PointJacobian pj = camera_detail::point_jacobian(c, P, glm::dvec2(0.0));
    return glm::dvec2(pj.res[0], pj.res[1]);
}

// What the outline selection keeps between iterations: the shape as a Mesh (its triangles set once), a
// rasterizer and a framebuffer per view (reused: no allocation per iteration), and the open-boundary vertices.
struct OutlineScratch {
    Mesh shape;
    Rasterizer rast;
    std::vector<Framebuffer> fb;
    std::vector<std::uint8_t> boundary;
};

void init_outline_scratch(const std::vector<glm::vec3>& positions, const std::vector<FitView>& views,
                          const TemplateFitOptions& o, OutlineScratch& sc) {
    sc.shape.positions = positions;
    for (const auto& f : *o.faces) {
        Triangle t;
        t.p[0] = f[0];
        t.p[1] = f[1];
        t.p[2] = f[2];
        sc.shape.triangles.push_back(t);
    }
    for (const FitView& fv : views)
        sc.fb.emplace_back(fv.contour ? fv.contour->width : 1, fv.contour ? fv.contour->height : 1);
    // Vertices of an open boundary (an edge of one triangle only) are not on an outline of the surface: the
    // mesh ends there (a bust's cut), wherever the matte's outline runs. Edges sorted (vertex pairs, lower
    // first): a run of one is a boundary edge.
    sc.boundary.assign(positions.size(), 0);
    std::vector<std::array<Index, 2>> edges;
    for (const auto& f : *o.faces)
        for (int k = 0; k < 3; ++k) {
            Index a = f[static_cast<std::size_t>(k)], c2 = f[static_cast<std::size_t>((k + 1) % 3)];
            if (a > c2) std::swap(a, c2);
            edges.push_back({a, c2});
        }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        if (j - i == 1) sc.boundary[edges[i][0]] = sc.boundary[edges[i][1]] = 1;
        i = j;
    }
}

// Per view with a contour map: the outline vertices at displacements D and cameras cams (as vertex pins), in
// vertex order — a vertex with a front- and a back-facing triangle (towards the camera centre −Rᵀt: the sign
// of n·(C − p0), n = (p1 − p0) × (p2 − p0)), not on an open boundary, whose projection q has a pixel not
// covered by the shape (its coverage through the camera, §5, drawn at binary32 positions) in the 3 × 3 pixels
// around ⌊q⌋, lies at least 2·band px inside the photo, and where |sdf(q)| < band.
std::vector<std::vector<BasisPin>> select_outline(const std::vector<glm::vec3>& positions, const DeformBasis& b,
                                                  const std::vector<FitView>& views, const TemplateFitOptions& o,
                                                  const std::vector<glm::dvec3>& D, const std::vector<PinholeCamera>& cams,
                                                  OutlineScratch& sc) {
    std::vector<std::vector<BasisPin>> out(views.size());
    const std::size_t NVx = positions.size();
    std::vector<glm::dvec3> P(NVx);
    for (std::size_t i = 0; i < NVx; ++i) {
        glm::dvec3 d(0.0);
        for (int m = 0; m < kNodeInfluence; ++m) {
            const double w = b.weight[i][static_cast<std::size_t>(m)];
            const glm::dvec3& Dn = D[b.node[i][static_cast<std::size_t>(m)]];
            d = glm::dvec3(d.x + (w * Dn.x), d.y + (w * Dn.y), d.z + (w * Dn.z));
        }
        P[i] = glm::dvec3(double(positions[i].x) + d.x, double(positions[i].y) + d.y, double(positions[i].z) + d.z);
        sc.shape.positions[i] = glm::vec3(static_cast<float>(P[i].x), static_cast<float>(P[i].y), static_cast<float>(P[i].z));
    }
    const BoundingSphere sph = bounding_sphere(sc.shape.positions);
    for (std::size_t v = 0; v < views.size(); ++v) {
        if (!views[v].contour) continue;
        const PinholeCamera& c = cams[v];
        const int W = views[v].contour->width, H = views[v].contour->height;
        PinholeCamera pc = c;
        pc.width = W;
        pc.height = H;
        const Camera cam = camera_from_pinhole(pc, sph.centre, sph.radius);
        RenderParams rp = coverage_render_params(cam, o.threads);  // the bake's and the silhouette fit's coverage
        rp.clear = true;
        Framebuffer& fb = sc.fb[v];
        if (!sc.rast.draw(sc.shape, rp, fb)) continue;
        auto on_outline = [&](const glm::dvec2& q) {
            const int x = static_cast<int>(std::floor(q.x)), y = static_cast<int>(std::floor(q.y));
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx < 0 || yy < 0 || xx >= W || yy >= H) return true;
                    if (fb.triangle_id[static_cast<std::size_t>(yy) * W + xx] == kNoIndex) return true;
                }
            return false;
        };
        // Camera centre C = −Rᵀt.
        glm::dvec3 C(0.0);
        for (int k = 0; k < 3; ++k) C[k] = -(((c.R[0][k] * c.t[0]) + (c.R[1][k] * c.t[1])) + (c.R[2][k] * c.t[2]));
        std::vector<std::uint8_t> facing(NVx, 0);  // bit 0: a front-facing triangle, bit 1: a back-facing one
        for (const auto& f : *o.faces) {
            const glm::dvec3 e1 = P[f[1]] - P[f[0]], e2 = P[f[2]] - P[f[0]];
            const glm::dvec3 n((e1.y * e2.z) - (e1.z * e2.y), (e1.z * e2.x) - (e1.x * e2.z), (e1.x * e2.y) - (e1.y * e2.x));
            const glm::dvec3 e = C - P[f[0]];
            const double dd = ((n.x * e.x) + (n.y * e.y)) + (n.z * e.z);
            const std::uint8_t bit = dd > 0.0 ? 1 : 2;
            for (int k = 0; k < 3; ++k) facing[f[static_cast<std::size_t>(k)]] |= bit;
        }
        const double margin = 2.0 * o.contour_band_px;
        for (std::size_t i = 0; i < NVx; ++i) {
            if (facing[i] != 3 || sc.boundary[i]) continue;
            const glm::dvec2 q = project_px(c, P[i]);
            if (q.x < margin || q.y < margin || q.x > W - margin || q.y > H - margin) continue;  // the frame's edge
            double f, gx, gy;
            if (!sample_sdf(*views[v].contour, q.x, q.y, f, gx, gy)) continue;
            if (!(std::fabs(f) < o.contour_band_px) || !on_outline(q)) continue;
            FitPin fp;
            fp.vertex = {static_cast<Index>(i), static_cast<Index>(i), static_cast<Index>(i)};
            out[v].push_back(basis_pin(positions, b, fp));
        }
    }
    return out;
}

double contour_sum(const State& s, const std::vector<FitView>& views, const std::vector<std::vector<BasisPin>>& outline,
                   double wc, double band) {
    double e = 0.0;
    for (std::size_t v = 0; v < outline.size(); ++v)
        for (const BasisPin& p : outline[v]) {
            const glm::dvec2 q = project_px(s.cams[v], moved(p, s.D));
            double f, gx, gy;
            if (!sample_sdf(*views[v].contour, q.x, q.y, f, gx, gy)) f = 3.0 * band;  // left the map: three bands away
            e = e + (wc * (f * f));
        }
    return e;
}

// s: the mean over views with pins of f_v / (mean depth of the view's pins), px per model unit. Error: a pin
// behind its camera.
Result<double> pixels_per_unit(const std::vector<FitView>& views, const std::vector<std::vector<BasisPin>>& pins,
                               const std::vector<PinholeCamera>& cams) {
    double s_sum = 0.0;
    int s_n = 0;
    for (std::size_t v = 0; v < views.size(); ++v) {
        if (pins[v].empty()) continue;
        double depth = 0.0;
        for (const BasisPin& p : pins[v]) {
            const glm::dvec3 X = pinhole_camera_from_world(cams[v], p.rest);
            if (!(X.z < 0.0)) return Error("template fit: a pin of view \"" + views[v].name + "\" is behind its camera");
            depth = depth + (-X.z);
        }
        depth = depth / static_cast<double>(pins[v].size());
        s_sum = s_sum + (cams[v].fx / depth);
        ++s_n;
    }
    return s_sum / static_cast<double>(s_n);
}

// The regulariser's Hessian, constant: per coordinate the K x K matrix A = λ_L s² LᵀL + λ_0 s² I (L the node
// Laplacian), summed row j of L by row j (ascending), within a row over its support {j} ∪ N(j).
std::vector<double> regulariser_hessian(const DeformBasis& basis, double wl, double w0) {
    const std::size_t K = basis.node_vertex.size();
    std::vector<double> A(K * K, 0.0);
    for (std::size_t j = 0; j < K; ++j) {
        const std::vector<Index>& nb = basis.neighbours[j];
        if (nb.empty()) continue;
        std::vector<Index> sup;
        std::vector<double> val;
        const double inv = -1.0 / static_cast<double>(nb.size());
        bool placed = false;
        for (Index k : nb) {
            if (!placed && k > j) {
                sup.push_back(static_cast<Index>(j));
                val.push_back(1.0);
                placed = true;
            }
            sup.push_back(k);
            val.push_back(inv);
        }
        if (!placed) {
            sup.push_back(static_cast<Index>(j));
            val.push_back(1.0);
        }
        for (std::size_t a = 0; a < sup.size(); ++a)
            for (std::size_t c = 0; c < sup.size(); ++c)
                A[(sup[a] * K) + sup[c]] = A[(sup[a] * K) + sup[c]] + (wl * (val[a] * val[c]));
    }
    for (std::size_t j = 0; j < K; ++j) A[(j * K) + j] = A[(j * K) + j] + w0;

    return A;
}

// Every vertex: p + Σ_m w[m]·D[node[m]] (m ascending), and its displacement's length (the largest kept).
void fitted_positions(const std::vector<glm::vec3>& positions, const DeformBasis& basis, const std::vector<glm::dvec3>& D,
                      TemplateFit& out) {
    out.positions.resize(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
        glm::dvec3 d(0.0);
        for (int m = 0; m < kNodeInfluence; ++m) {
            const double w = basis.weight[i][static_cast<std::size_t>(m)];
            const glm::dvec3& Dn = D[basis.node[i][static_cast<std::size_t>(m)]];
            d.x = d.x + (w * Dn.x);
            d.y = d.y + (w * Dn.y);
            d.z = d.z + (w * Dn.z);
        }
        out.positions[i] = glm::dvec3(static_cast<double>(positions[i].x) + d.x, static_cast<double>(positions[i].y) + d.y,
                                      static_cast<double>(positions[i].z) + d.z);
        const double len = std::sqrt(sq3(d));
        if (len > out.max_displacement) {
            out.max_displacement = len;
            out.max_displacement_vertex = static_cast<Index>(i);
        }
    }
}

// The Gauss–Newton normal equations at st into H (np × np) and g: the pins' rows, then (outline given) the
// contour rows, then the regulariser A (K × K per coordinate). P0, F0: the pose and focal columns (fit_template).
void normal_equations(const std::vector<FitView>& views, const std::vector<std::vector<BasisPin>>& pins,
                      const std::vector<std::vector<BasisPin>>* outline, const TemplateFitOptions& options,
                      const State& st, const std::vector<double>& A, std::size_t K, std::size_t P0, std::size_t F0,
                      std::size_t np, std::vector<double>& H, std::vector<double>& g) {
    const std::size_t V = views.size();
    // Gauss–Newton normal equations at st: H = JᵀJ, g = Jᵀr (pins: views in order, pins in order, the u row
    // before the v row; each row's nonzero columns ascending), then the regulariser (A·D per coordinate).
    H.assign(np * np, 0.0);
    g.assign(np, 0.0);
    for (std::size_t v = 0; v < V; ++v) {
        const PinholeCamera& c = st.cams[v];
        const std::size_t npin = pins[v].size();
        for (std::size_t pi = 0; pi < npin + (outline ? (*outline)[v].size() : 0); ++pi) {
            const bool is_contour = pi >= npin;
            const BasisPin& p = is_contour ? (*outline)[v][pi - npin] : pins[v][pi];
            const glm::dvec3 P = moved(p, st.D);
            camera_detail::PointJacobian pj = camera_detail::point_jacobian(c, P, p.pixel);
            const glm::dvec3 X = pinhole_camera_from_world(c, P);
            const double w = -X.z;
            // d res / d P = d res / d X · R: du/dX = (fx/w, 0, fx X/w²), dv/dX = (0, −fy/w, −fy Y/w²).
            const double du[3] = {c.fx / w, 0.0, (c.fx * X.x) / (w * w)};
            const double dv[3] = {0.0, -(c.fy / w), -((c.fy * X.y) / (w * w))};
            const double* dd[2] = {du, dv};
            double dP[2][3];
            for (int r = 0; r < 2; ++r)
                for (int k = 0; k < 3; ++k)
                    dP[r][k] = ((dd[r][0] * c.R[0][k]) + (dd[r][1] * c.R[1][k])) + (dd[r][2] * c.R[2][k]);
            // The row's nonzero columns, ascending: the nodes' coordinates, the pose, the focal length.
            std::size_t col[3 * 3 * kNodeInfluence + 7];
            double val[2][3 * 3 * kNodeInfluence + 7];
            int nc = 0;
            for (int j = 0; j < p.n; ++j)
                for (int k = 0; k < 3; ++k) {
                    col[nc] = (3 * static_cast<std::size_t>(p.node[static_cast<std::size_t>(j)])) + static_cast<std::size_t>(k);
                    for (int r = 0; r < 2; ++r) val[r][nc] = p.coef[static_cast<std::size_t>(j)] * dP[r][k];
                    ++nc;
                }
            if (options.fit_cameras) {
                for (int k = 0; k < 6; ++k) {
                    col[nc] = P0 + (6 * v) + static_cast<std::size_t>(k);
                    for (int r = 0; r < 2; ++r) val[r][nc] = pj.pose[r][k];
                    ++nc;
                }
                col[nc] = F0 + (options.shared_focal ? 0 : v);
                val[0][nc] = pj.dfx;
                val[1][nc] = pj.dfy;
                ++nc;
            }
            int rows = 2;
            if (is_contour) {
                // One row: √λ_c·sdf(π(P)), its derivative √λ_c·(∂sdf/∂x·∂u + ∂sdf/∂y·∂v).
                double f, gx, gy;
                if (!sample_sdf(*views[v].contour, pj.res[0], pj.res[1], f, gx, gy)) continue;
                const double sw = std::sqrt(options.contour_weight);
                for (int a = 0; a < nc; ++a) val[0][a] = sw * ((gx * val[0][a]) + (gy * val[1][a]));
                pj.res[0] = sw * f;
                rows = 1;
            }
            for (int r = 0; r < rows; ++r)
                for (int a = 0; a < nc; ++a) {
                    g[col[a]] = g[col[a]] + (val[r][a] * pj.res[r]);
                    for (int b2 = 0; b2 < nc; ++b2)
                        H[(col[a] * np) + col[b2]] = H[(col[a] * np) + col[b2]] + (val[r][a] * val[r][b2]);
                }
        }
    }
    for (std::size_t a = 0; a < K; ++a)
        for (std::size_t c = 0; c < K; ++c) {
            const double x = A[(a * K) + c];
            if (x == 0.0) continue;
            for (std::size_t k = 0; k < 3; ++k) {
                H[(((3 * a) + k) * np) + ((3 * c) + k)] = H[(((3 * a) + k) * np) + ((3 * c) + k)] + x;
                g[(3 * a) + k] = g[(3 * a) + k] + (x * st.D[c][static_cast<int>(k)]);
            }
        }
}

}  // namespace

ContourMap contour_map(const std::uint8_t* matte, int width, int height) {
    ContourMap m;
    m.width = width;
    m.height = height;
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    m.sdf.assign(n, 0.0f);
    // For each side: the 3-4 chamfer distance to the nearest pixel of the other side (two raster scans).
    auto chamfer = [&](bool inside_side) {
        const int big = 3 * (width + height) + 8;
        std::vector<int> d(n);
        for (std::size_t i = 0; i < n; ++i) d[i] = ((matte[i] >= 128) == inside_side) ? big : 0;
        auto at = [&](int x, int y) -> int& { return d[static_cast<std::size_t>(y) * width + x]; };
        auto relax = [&](int x, int y, int nx, int ny, int c) {
            if (nx < 0 || ny < 0 || nx >= width || ny >= height) return;
            if (at(nx, ny) + c < at(x, y)) at(x, y) = at(nx, ny) + c;
        };
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                relax(x, y, x - 1, y, 3);
                relax(x, y, x - 1, y - 1, 4);
                relax(x, y, x, y - 1, 3);
                relax(x, y, x + 1, y - 1, 4);
            }
        for (int y = height - 1; y >= 0; --y)
            for (int x = width - 1; x >= 0; --x) {
                relax(x, y, x + 1, y, 3);
                relax(x, y, x + 1, y + 1, 4);
                relax(x, y, x, y + 1, 3);
                relax(x, y, x - 1, y + 1, 4);
            }
        return d;
    };
    const std::vector<int> din = chamfer(true), dout = chamfer(false);
    for (std::size_t i = 0; i < n; ++i) {
        if (matte[i] >= 128) m.sdf[i] = -static_cast<float>((static_cast<double>(din[i]) / 3.0) - 0.5);
        else m.sdf[i] = static_cast<float>((static_cast<double>(dout[i]) / 3.0) - 0.5);
    }
    return m;
}

Result<TemplateFit> fit_template(const std::vector<glm::vec3>& positions, const std::vector<FitView>& views,
                                 const TemplateFitOptions& options) {
    assert(!positions.empty());
    std::size_t total_pins = 0;
    for (const FitView& fv : views) total_pins += fv.pins.size();
    if (total_pins == 0) return Error("template fit: no pins");

    // The pinned vertices: every vertex of a pin with a non-zero barycentric weight.
    std::vector<Index> pinned;
    for (const FitView& fv : views)
        for (const FitPin& p : fv.pins)
            for (int m = 0; m < 3; ++m)
                if (p.bary[static_cast<std::size_t>(m)] != 0.0) pinned.push_back(p.vertex[static_cast<std::size_t>(m)]);
    const DeformBasis basis = make_deform_basis(positions, options.nodes, pinned, options.pinned_nodes);
    const std::size_t K = basis.node_vertex.size();
    const std::size_t V = views.size();
    std::vector<std::vector<BasisPin>> pins(V);
    for (std::size_t v = 0; v < V; ++v)
        for (const FitPin& p : views[v].pins) pins[v].push_back(basis_pin(positions, basis, p));

    State st;
    st.D.assign(K, glm::dvec3(0.0));
    for (const FitView& fv : views) st.cams.push_back(fv.camera);

    auto scale = pixels_per_unit(views, pins, st.cams);
    if (!scale) return scale.error();
    const double s = *scale;
    const double wl = (options.smooth_weight * s) * s, w0 = (options.rest_weight * s) * s;

    TemplateFit out;
    out.nodes = static_cast<int>(K);
    out.pixels_per_unit = s;
    const std::vector<double> sums0 = pin_sums(st, pins);
    out.rms_before_px = rms_of(sums0, pins);
    Energy e = energy(st, basis, pins, wl, w0);
    out.energy_pins_before = e.pins;
    out.energy_smooth_before = e.smooth;
    out.energy_rest_before = e.rest;
    bool exact = true;
    for (double r : out.rms_before_px) exact = exact && r <= options.skip_rms_px;
    out.skipped = exact;

    // Parameter layout: node j's (x, y, z) at 3 j .. 3 j + 2; then (fit_cameras) view v's pose (ω, t) at
    // P0 + 6 v .. P0 + 6 v + 5, P0 = 3 K; then the focal length(s): one at F0 = P0 + 6 V (shared), or F0 + v.
    const std::size_t P0 = 3 * K;
    const std::size_t F0 = P0 + (options.fit_cameras ? 6 * V : 0);
    const std::size_t nf = options.fit_cameras ? (options.shared_focal ? 1 : V) : 0;
    const std::size_t np = F0 + nf;

    // The regulariser's Hessian, constant (regulariser_hessian).
    const std::vector<double> A = regulariser_hessian(basis, wl, w0);

    double mu = 1e-4;
    std::vector<double> H, g, delta(np);
    int rejections = 0;
    const bool contour = options.contour_weight > 0.0 && options.faces;
    std::vector<std::vector<BasisPin>> outline(V);
    OutlineScratch scratch;
    if (contour) init_outline_scratch(positions, views, options, scratch);
    while (!out.skipped && out.iterations < options.max_iterations && rejections < options.max_rejections) {
        // The contour term's vertices, chosen again at this state; E with them.
        if (contour) {
            outline = select_outline(positions, basis, views, options, st.D, st.cams, scratch);
            e.contour = contour_sum(st, views, outline, options.contour_weight, options.contour_band_px);
            if (out.iterations == 0 && out.rejected == 0) out.energy_contour_before = e.contour;
        }
        normal_equations(views, pins, contour ? &outline : nullptr, options, st, A, K, P0, F0, np, H, g);
        // Steps at increasing damping until one lowers E (or max_rejections in a row).
        bool accepted = false;
        while (!accepted && rejections < options.max_rejections) {
            std::vector<double> Hd = H, rhs(np);
            for (std::size_t i = 0; i < np; ++i) {
                const double d = H[(i * np) + i];
                Hd[(i * np) + i] = d > 0.0 ? d + (mu * d) : 1.0;  // a column no term touches: step 0
                rhs[i] = -g[i];
            }
            State trial = st;
            bool ok = cholesky_solve(static_cast<int>(np), Hd.data(), rhs.data(), delta.data());
            if (ok) {
                for (std::size_t j = 0; j < K; ++j) {
                    trial.D[j].x = st.D[j].x + delta[3 * j];
                    trial.D[j].y = st.D[j].y + delta[(3 * j) + 1];
                    trial.D[j].z = st.D[j].z + delta[(3 * j) + 2];
                }
                if (options.fit_cameras)
                    for (std::size_t v = 0; v < V; ++v) {
                        if (pins[v].empty()) continue;
                        trial.cams[v] = cayley_pose_step(st.cams[v], &delta[P0 + (6 * v)]);
                        double f = st.cams[v].fx + delta[F0 + (options.shared_focal ? 0 : v)];
                        if (options.f_max > 0.0) f = f < options.f_min ? options.f_min : (f > options.f_max ? options.f_max : f);
                        trial.cams[v].fx = f;
                        trial.cams[v].fy = f;
                    }
                Energy et = energy(trial, basis, pins, wl, w0);
                if (contour) et.contour = contour_sum(trial, views, outline, options.contour_weight, options.contour_band_px);
                ok = et.total() < e.total();
                if (ok) {
                    const double gain = e.total() - et.total();
                    st = std::move(trial);
                    const double before = e.total();
                    e = et;
                    ++out.iterations;
                    rejections = 0;
                    mu = mu * 0.1;
                    if (mu < 1e-12) mu = 1e-12;
                    accepted = true;
                    // Converged: the step gained at most 1e-10 of E.
                    if (gain <= 1e-10 * before) rejections = options.max_rejections;
                    break;
                }
            }
            ++out.rejected;
            ++rejections;
            mu = mu * 10.0;
        }
    }

    out.cameras = st.cams;
    out.outline_vertices.assign(V, 0);
    if (contour && !out.skipped) {
        outline = select_outline(positions, basis, views, options, st.D, st.cams, scratch);
        out.energy_contour = contour_sum(st, views, outline, options.contour_weight, options.contour_band_px);
        for (std::size_t v = 0; v < V; ++v) out.outline_vertices[v] = static_cast<int>(outline[v].size());
    }
    out.rms_after_px = rms_of(pin_sums(st, pins), pins);
    out.energy_pins = e.pins;
    out.energy_smooth = e.smooth;
    out.energy_rest = e.rest;
    fitted_positions(positions, basis, st.D, out);
    return out;
}

}  // namespace facetex
