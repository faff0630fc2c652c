// Seam-aware view labelling (SPEC.md §6.7): alpha-expansion with its own max-flow, on graphs small enough
// that the best labelling is known by hand or by brute force.
#include "test_support.hpp"

#include "facetex/json.hpp"
#include "facetex/texture.hpp"
#include "facetex/texture_job.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

using namespace facetex;

namespace {

using Edges = std::vector<std::array<std::uint32_t, 2>>;

Edges chain(std::uint32_t n) {
    Edges e;
    for (std::uint32_t i = 0; i + 1 < n; ++i) e.push_back({{i, i + 1}});
    return e;
}

std::int64_t energy(const std::vector<std::int64_t>& data, int labels, const Edges& edges,
                    const std::function<std::int64_t(std::size_t, int, int)>& pw, const std::vector<std::int32_t>& l) {
    std::int64_t e = 0;
    for (std::size_t p = 0; p < l.size(); ++p) e += data[p * static_cast<std::size_t>(labels) + static_cast<std::size_t>(l[p])];
    for (std::size_t k = 0; k < edges.size(); ++k)
        if (l[edges[k][0]] != l[edges[k][1]]) e += pw(k, l[edges[k][0]], l[edges[k][1]]);
    return e;
}

}  // namespace

// A strip of 10 triangles (a chain of edge neighbours): the first three can only take view 0, the last three
// only view 1, the four between see both equally well. The seam must cross the strip once; the edge
// costs between triangles 2..7 are 50, 40, 10, 40, 50, so the cheapest seam is the edge between
// triangles 4 and 5 (cost 10), whatever the start.
TEST_CASE("alpha_expansion puts the seam of a strip on its cheapest edge", "[texture]") {
    const std::int64_t X = kMrfInfinity;
    const std::vector<std::int64_t> data = {0, X, 0, X, 0, X, 0, 0, 0, 0, 0, 0, 0, 0, X, 0, X, 0, X, 0};
    const Edges edges = chain(10);
    const std::int64_t cost[9] = {90, 90, 50, 40, 10, 40, 50, 90, 90};
    auto pw = [&](std::size_t e, int, int) { return cost[e]; };
    for (int start_seam : {3, 7}) {
        std::vector<std::int32_t> l(10);
        for (int i = 0; i < 10; ++i) l[static_cast<std::size_t>(i)] = i < start_seam ? 0 : 1;
        const MrfStats st = alpha_expansion(10, 2, data, edges, pw, l, 4);
        INFO("start seam before triangle " << start_seam);
        CHECK(l == std::vector<std::int32_t>{0, 0, 0, 0, 0, 1, 1, 1, 1, 1});
        CHECK(st.energy_final == 10);
        CHECK(st.energy_initial == 50);
        CHECK(st.cycles <= 2);
    }
}

// Three views along a strip: a feature (a high seam cost) makes the middle view's region grow to contain
// it instead of being cut, when the data cost of doing so is lower than the cut.
TEST_CASE("alpha_expansion: a seam detours around a costly feature when that is cheaper", "[texture]") {
    // 12 triangles; data prefers view 0 on 0..3, view 1 on 4..7, view 2 on 8..11, by 5 per triangle.
    std::vector<std::int64_t> data(12 * 3, 5);
    for (std::size_t p = 0; p < 12; ++p) data[p * 3 + p / 4] = 0;
    data[7 * 3 + 2] = 6;  // so that moving the seam left instead (triangle 7 to view 2) costs more
    const Edges edges = chain(12);
    // Edge 7 (between triangles 7 and 8) crosses a feature: seam cost 100 there, 1 elsewhere.
    auto pw = [&](std::size_t e, int, int) -> std::int64_t { return e == 7 ? 100 : 1; };
    std::vector<std::int32_t> l(12);
    for (std::size_t p = 0; p < 12; ++p) l[p] = static_cast<std::int32_t>(p / 4);
    const MrfStats st = alpha_expansion(12, 3, data, edges, pw, l, 4);
    // Moving the 1|2 seam one triangle right (triangle 8 to view 1) costs 5 and saves 99.
    CHECK(l == std::vector<std::int32_t>{0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2});
    CHECK(st.energy_initial == 101);
    CHECK(st.energy_final == 7);
}

// With two labels one expansion move is the exact binary minimum cut: compare with brute force over every
// labelling of small random graphs (a fixed linear congruential generator), Potts and colour-metric
// (|c_a − c_b| per edge) pairwise terms.
TEST_CASE("alpha_expansion with two labels reaches the brute-force minimum", "[texture]") {
    std::uint64_t seed = 12345;
    auto rnd = [&](int n) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        return static_cast<int>((seed >> 33) % static_cast<std::uint64_t>(n));
    };
    for (int trial = 0; trial < 40; ++trial) {
        const std::uint32_t n = 11;
        std::vector<std::int64_t> data(n * 2);
        for (auto& d : data) d = rnd(50);
        Edges edges;
        for (std::uint32_t a = 0; a < n; ++a)
            for (std::uint32_t b = a + 1; b < n; ++b)
                if (rnd(3) == 0) edges.push_back({{a, b}});
        std::vector<std::int64_t> w(edges.size()), c0(edges.size()), c1(edges.size());
        for (std::size_t k = 0; k < edges.size(); ++k) {
            w[k] = rnd(30);
            c0[k] = rnd(20);
            c1[k] = rnd(20);
        }
        auto pw = [&](std::size_t e, int a, int b) -> std::int64_t {
            const std::int64_t ca = a == 0 ? c0[e] : c1[e], cb = b == 0 ? c0[e] : c1[e];
            return w[e] + (ca > cb ? ca - cb : cb - ca);
        };
        std::int64_t best = -1;
        for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
            std::vector<std::int32_t> l(n);
            for (std::uint32_t p = 0; p < n; ++p) l[p] = static_cast<std::int32_t>((mask >> p) & 1u);
            const std::int64_t e = energy(data, 2, edges, pw, l);
            if (best < 0 || e < best) best = e;
        }
        std::vector<std::int32_t> l(n, 0);
        const MrfStats st = alpha_expansion(n, 2, data, edges, pw, l, 4);
        INFO("trial " << trial);
        CHECK(st.energy_final == best);
        CHECK(energy(data, 2, edges, pw, l) == best);
    }
}

TEST_CASE("segment_length_in_box clips a segment to a box", "[texture]") {
    const glm::dvec3 lo(0.0, 0.0, 0.0), hi(1.0, 1.0, 1.0);
    CHECK(segment_length_in_box({-1.0, 0.5, 0.5}, {2.0, 0.5, 0.5}, lo, hi) == Approx(1.0));
    CHECK(segment_length_in_box({0.25, 0.5, 0.5}, {0.75, 0.5, 0.5}, lo, hi) == Approx(0.5));
    CHECK(segment_length_in_box({-1.0, 2.0, 0.5}, {2.0, 2.0, 0.5}, lo, hi) == 0.0);
    CHECK(segment_length_in_box({0.5, -1.0, 0.5}, {0.5, 0.5, 0.5}, lo, hi) == Approx(0.5));
    CHECK(segment_length_in_box({0.0, 0.0, 0.0}, {2.0, 2.0, 0.0}, lo, hi) == Approx(std::sqrt(2.0)));
}

TEST_CASE("the seam options round-trip through the job record", "[texture]") {
    TextureJob j;
    j.mesh_path = "/m.obj";
    j.view_names = {"left", "front"};
    j.photo_paths = {"/l.png", "/f.png"};
    j.cameras_path = "/c.json";
    j.bake.assign = ViewAssign::best_view;
    j.bake.seam_rule = SeamRule::majority;
    j.bake.mrf_cycles = 3;
    j.bake.mrf_data_weight = 1000;
    j.bake.mrf_feature_weight = 7;
    j.bake.mrf_feature_floor = 3;
    j.bake.mrf_unseen_factor = 9;
    j.bake.seam_regions.push_back(SeamRegion{"mouth", {-1.0, -0.5, 1.0}, {1.0, 0.25, 2.5}, false});
    j.bake.seam_regions.push_back(SeamRegion{"eye", {0.25, 0.5, 0.0}, {0.5, 0.75, 0.0}, true});
    const std::string a = texture_job_to_json(j).dump();
    auto doc = parse_json(a);
    REQUIRE(doc);
    auto back = texture_job_from_json(*doc, "r.json");
    INFO((back ? std::string() : back.error().to_string()));
    REQUIRE(back);
    CHECK(texture_job_to_json(*back).dump() == a);
    CHECK(back->bake.seam_rule == SeamRule::majority);
    CHECK(back->bake.mrf_feature_weight == 7);
    CHECK(back->bake.mrf_feature_floor == 3);
    CHECK(back->bake.mrf_unseen_factor == 9);
    REQUIRE(back->bake.seam_regions.size() == 2);
    CHECK(back->bake.seam_regions[0].name == "mouth");
    CHECK(back->bake.seam_regions[0].hi.z == 2.5);
    CHECK(back->bake.seam_regions[1].uv);
    CHECK(back->bake.seam_regions[1].hi.y == 0.75);
}
