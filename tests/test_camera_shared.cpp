// The pinhole convention against the shared captures (an independent OpenGL renderer): cameras.json read as
// it is, the LPS vertices projected with it land on the true mattes. Skips when the shared data is absent.
#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/project.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace facetex;

namespace {

// Only the "v x y z" lines (the OBJ stage owns real parsing; the test needs positions only).
std::vector<glm::dvec3> obj_positions(const std::string& path) {
    std::vector<glm::dvec3> v;
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("v ", 0) != 0) continue;
        std::istringstream s(line.substr(2));
        float x = 0, y = 0, z = 0;
        s >> x >> y >> z;
        v.push_back(glm::dvec3(x, y, z));
    }
    return v;
}

double num(const Json& j, const char* key) {
    const Json* v = j.find(key);
    REQUIRE(v);
    return v->as_number();
}

glm::dvec3 vec3(const Json& j, const char* key) {
    const Json* v = j.find(key);
    REQUIRE(v);
    REQUIRE(v->size() == 3);
    return glm::dvec3((*v)[0].as_number(), (*v)[1].as_number(), (*v)[2].as_number());
}

}  // namespace

TEST_CASE("pinhole: captures/lps_flat cameras.json and the LPS mesh agree with the true mattes", "[project]") {
    auto data = facetex::test::shared_data_or_skip("captures/lps_flat and meshes/lee_perry_smith");
    if (!data) return;
    const std::string dir = *data + "/captures/lps_flat/photos/";
    auto cams = load_json(dir + "cameras.json");
    REQUIRE(cams.ok());
    const auto world = obj_positions(*data + "/meshes/lee_perry_smith/LeePerrySmith.obj");
    REQUIRE(world.size() == 9279);
    const Json* views = cams->find("views");
    REQUIRE(views);
    REQUIRE(views->size() == 3);
    for (std::size_t vi = 0; vi < views->size(); ++vi) {
        const Json& v = (*views)[vi];
        const Json* vm = v.find("view");
        REQUIRE(vm);
        REQUIRE(vm->size() == 16);
        double m[16];
        for (int i = 0; i < 16; ++i) m[i] = (*vm)[static_cast<std::size_t>(i)].as_number();
        const int w = static_cast<int>(num(v, "width")), h = static_cast<int>(num(v, "height"));
        const PinholeCamera c = pinhole_from_gl_view(m, num(v, "fx_px"), num(v, "fy_px"), num(v, "cx_px"),
                                                     num(v, "cy_px"), w, h);
        // The same camera from eye / target / up / fovy (values in the file are rounded to 9 digits).
        auto la = pinhole_look_at(vec3(v, "eye"), vec3(v, "target"), vec3(v, "up"), num(v, "fovy_deg"), w, h);
        REQUIRE(la.ok());
        for (int r = 0; r < 3; ++r) {
            for (int k = 0; k < 3; ++k) CHECK(la->R[r][k] == Approx(c.R[r][k]).margin(1e-8));
            CHECK(la->t[r] == Approx(c.t[r]).margin(1e-5));
        }
        CHECK(la->fx == Approx(c.fx).epsilon(1e-8));

        const Json* mf = v.find("matte");
        REQUIRE(mf);
        auto matte = load_image(dir + mf->as_string(), 1);
        REQUIRE(matte.ok());
        std::size_t inside = 0;
        double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
        for (const auto& p : world) {
            glm::dvec2 q;
            REQUIRE(pinhole_project(c, p, &q));
            x0 = std::min(x0, q.x);
            x1 = std::max(x1, q.x);
            y0 = std::min(y0, q.y);
            y1 = std::max(y1, q.y);
            const int xi = static_cast<int>(q.x), yi = static_cast<int>(q.y);
            if (xi >= 0 && yi >= 0 && xi < w && yi < h && matte->pixel(xi, yi)[0] >= 128) ++inside;
        }
        int mx0 = w, mx1 = -1, my0 = h, my1 = -1;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (matte->pixel(x, y)[0] >= 128) {
                    mx0 = std::min(mx0, x);
                    mx1 = std::max(mx1, x + 1);
                    my0 = std::min(my0, y);
                    my1 = std::max(my1, y + 1);
                }
        INFO("view " << vi << ": projected x " << x0 << ".." << x1 << " y " << y0 << ".." << y1 << ", matte x " << mx0
                     << ".." << mx1 << " y " << my0 << ".." << my1);
        // Vertices on the silhouette sit on the matte's half-covered edge pixels, so ~1% fall just outside.
        CHECK(static_cast<double>(inside) > 0.985 * static_cast<double>(world.size()));
        // The silhouette extremes (continuous coordinates) match the matte's bounding box to within a pixel.
        CHECK(std::fabs(x0 - mx0) < 1.0);
        CHECK(std::fabs(x1 - mx1) < 1.0);
        CHECK(std::fabs(y0 - my0) < 1.0);
        CHECK(std::fabs(y1 - my1) < 1.0);
    }
}
