// The triangulator of the OBJ reader (SPEC.md 1.4): fan when convex, ear clipping otherwise. Emits triangles
// as (prev, ear, next) of the current ring so the writer can undo it.
#include "obj_internal.hpp"

#include <cmath>

namespace facetex::obj_detail {

namespace {

inline double cross3(const P2& a, const P2& b, const P2& c) {
    return ((b.x - a.x) * (c.y - b.y)) - ((b.y - a.y) * (c.x - b.x));
}

}  // namespace

bool triangulate(const glm::vec3* pos, int n, std::vector<int>& out, std::vector<P2>& pts, std::vector<int>& rem) {
    out.clear();
    if (n == 3) {
        out.insert(out.end(), {0, 1, 2});
        return false;
    }
    // Newell normal in double, corners in order.
    double nx = 0.0, ny = 0.0, nz = 0.0;
    for (int i = 0; i < n; ++i) {
        const glm::vec3& a = pos[i];
        const glm::vec3& b = pos[(i + 1) % n];
        const double ax = a.x, ay = a.y, az = a.z, bx = b.x, by = b.y, bz = b.z;
        nx = nx + ((ay - by) * (az + bz));
        ny = ny + ((az - bz) * (ax + bx));
        nz = nz + ((ax - bx) * (ay + by));
    }
    const double anx = std::fabs(nx), any = std::fabs(ny), anz = std::fabs(nz);
    auto fan = [&](const std::vector<int>& r) {
        for (std::size_t i = 1; i + 1 < r.size(); ++i) out.insert(out.end(), {r[0], r[i], r[i + 1]});
    };
    rem.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) rem[static_cast<std::size_t>(i)] = i;
    if (!(anx > 0.0 || any > 0.0 || anz > 0.0)) {  // degenerate (zero area) or NaN: fan
        fan(rem);
        return false;
    }
    int axis = 2;  // the dropped axis: largest |N| component, ties to the lower axis
    double nd = nz;
    if (anx >= any && anx >= anz) { axis = 0; nd = nx; }
    else if (any >= anz) { axis = 1; nd = ny; }
    const double s = nd < 0.0 ? -1.0 : 1.0;  // orientation sign: s * cross > 0 is a left (convex) turn
    pts.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const glm::vec3& a = pos[i];
        P2 q{};
        if (axis == 0) q = P2{a.y, a.z};
        else if (axis == 1) q = P2{a.z, a.x};
        else q = P2{a.x, a.y};
        pts[static_cast<std::size_t>(i)] = q;
    }
    // Convex: no right turn, and the edge directions' x and y signs change at most twice each.
    bool convex = true;
    int xchanges = 0, ychanges = 0, lastx = 0, lasty = 0, firstx = 0, firsty = 0;
    for (int i = 0; i < n && convex; ++i) {
        const P2& a = pts[static_cast<std::size_t>((i + n - 1) % n)];
        const P2& b = pts[static_cast<std::size_t>(i)];
        const P2& c = pts[static_cast<std::size_t>((i + 1) % n)];
        if (s * cross3(a, b, c) < 0.0) convex = false;
        const double dx = c.x - b.x, dy = c.y - b.y;
        const int sx = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0), sy = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
        if (sx != 0) {
            if (lastx != 0 && sx != lastx) ++xchanges;
            if (firstx == 0) firstx = sx;
            lastx = sx;
        }
        if (sy != 0) {
            if (lasty != 0 && sy != lasty) ++ychanges;
            if (firsty == 0) firsty = sy;
            lasty = sy;
        }
    }
    if (convex) {
        if (lastx != 0 && firstx != lastx) ++xchanges;  // cyclic wrap
        if (lasty != 0 && firsty != lasty) ++ychanges;
        if (xchanges <= 2 && ychanges <= 2) {
            fan(rem);
            return false;
        }
    }
    if (n > kEarClipMaxCorners) {
        fan(rem);
        return true;
    }
    // Ear clipping: the first ear at or after position k (cyclically) is clipped; the search resumes there.
    std::size_t k = 0;
    while (rem.size() > 3) {
        const std::size_t m = rem.size();
        bool found = false;
        for (std::size_t step = 0; step < m; ++step) {
            const std::size_t ki = (k + step) % m;
            const int ip = rem[(ki + m - 1) % m], ie = rem[ki], in = rem[(ki + 1) % m];
            const P2 &a = pts[static_cast<std::size_t>(ip)], &b = pts[static_cast<std::size_t>(ie)],
                     &c = pts[static_cast<std::size_t>(in)];
            if (!(s * cross3(a, b, c) > 0.0)) continue;
            bool empty = true;
            for (std::size_t j = 0; j < m && empty; ++j) {
                const int iq = rem[j];
                if (iq == ip || iq == ie || iq == in) continue;
                const P2& q = pts[static_cast<std::size_t>(iq)];
                if ((q.x == a.x && q.y == a.y) || (q.x == b.x && q.y == b.y) || (q.x == c.x && q.y == c.y)) continue;
                if (s * cross3(a, b, q) >= 0.0 && s * cross3(b, c, q) >= 0.0 && s * cross3(c, a, q) >= 0.0)
                    empty = false;
            }
            if (!empty) continue;
            out.insert(out.end(), {ip, ie, in});
            rem.erase(rem.begin() + static_cast<std::ptrdiff_t>(ki));
            k = ki % rem.size();
            found = true;
            break;
        }
        if (!found) {  // no ear (self-intersecting or degenerate ring): fan the rest
            fan(rem);
            return false;
        }
    }
    out.insert(out.end(), {rem[0], rem[1], rem[2]});
    return false;
}

}  // namespace facetex::obj_detail
