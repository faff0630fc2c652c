// Overlap statistics of blend layers for gain compensation (facetex/blend.hpp, SPEC.md 4.3): exact integer
// sums per channel and binary64 norm sums per row in x order, rows combined in y order.
#include "blend_internal.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace facetex {

using namespace blend_detail;

Result<std::vector<OverlapStat>> overlap_stats(const std::vector<BlendLayer>& layers, const BlendOptions& options) {
    BlendOptions o = options;
    o.levels = 1;
    o.gains.clear();
    auto setup = prepare(layers, o, false);
    if (!setup) return setup.error();
    const Setup& s = *setup;
    const int n = static_cast<int>(layers.size()), cn = s.cn, cc = std::min(cn, 3);
    std::vector<OverlapStat> out;
    for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) {
            const BlendLayer& a = layers[static_cast<std::size_t>(i)];
            const BlendLayer& b = layers[static_cast<std::size_t>(j)];
            const int x0 = std::max(a.x, b.x), x1 = std::min(a.x + a.image.width, b.x + b.image.width);
            const int y0 = std::max(a.y, b.y), y1 = std::min(a.y + a.image.height, b.y + b.image.height);
            if (x0 >= x1 || y0 >= y1) continue;
            // Per row: exact integer sums and a binary64 norm sum in x order; rows combined in y order.
            struct RowSums {
                std::uint64_t count = 0;
                std::uint64_t si[4] = {0, 0, 0, 0}, sj[4] = {0, 0, 0, 0};
                double ni = 0, nj = 0;
            };
            std::vector<RowSums> rows(static_cast<std::size_t>(y1 - y0));
            parallel_for(y1 - y0, options.threads, [&](std::int64_t r) {
                const int y = y0 + static_cast<int>(r);
                RowSums& rs = rows[static_cast<std::size_t>(r)];
                const std::uint8_t* vr = options.valid.data ? options.valid.row(y) : nullptr;
                for (int x = x0; x < x1; ++x) {
                    if (vr && vr[x] == 0) continue;
                    if (mask_weight(a, x - a.x, y - a.y) == 0 || mask_weight(b, x - b.x, y - b.y) == 0) continue;
                    const std::uint8_t* pa = a.image.pixel(x - a.x, y - a.y);
                    const std::uint8_t* pb = b.image.pixel(x - b.x, y - b.y);
                    ++rs.count;
                    for (int c = 0; c < cn; ++c) {
                        rs.si[c] += pa[c];
                        rs.sj[c] += pb[c];
                    }
                    if (cc == 3) {
                        rs.ni += std::sqrt(static_cast<double>(pa[0] * pa[0] + pa[1] * pa[1] + pa[2] * pa[2]));
                        rs.nj += std::sqrt(static_cast<double>(pb[0] * pb[0] + pb[1] * pb[1] + pb[2] * pb[2]));
                    } else {
                        rs.ni += static_cast<double>(pa[0]);
                        rs.nj += static_cast<double>(pb[0]);
                    }
                }
            });
            RowSums t;
            for (const RowSums& rs : rows) {
                t.count += rs.count;
                for (int c = 0; c < 4; ++c) {
                    t.si[c] += rs.si[c];
                    t.sj[c] += rs.sj[c];
                }
                t.ni += rs.ni;
                t.nj += rs.nj;
            }
            if (t.count == 0) continue;
            OverlapStat st;
            st.i = i;
            st.j = j;
            st.count = static_cast<double>(t.count);
            for (int c = 0; c < cn; ++c) {
                st.mean_i[static_cast<std::size_t>(c)] = static_cast<double>(t.si[c]) / st.count;
                st.mean_j[static_cast<std::size_t>(c)] = static_cast<double>(t.sj[c]) / st.count;
            }
            st.norm_mean_i = t.ni / st.count;
            st.norm_mean_j = t.nj / st.count;
            out.push_back(st);
        }
    return out;
}

}  // namespace facetex
