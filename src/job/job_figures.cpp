// The job's figures (job_steps.hpp, SPEC.md §6.10): figures/*.png, numbered after the thesis' figures, and
// figures/sheet.png, all of them labelled on one contact sheet.
#include "job_steps.hpp"

#include "facetex/progress.hpp"
#include "facetex/project.hpp"

#include <algorithm>
#include <cmath>

namespace facetex::job_steps {

namespace {

// Saves figures into the staging directory, each listed for report.json and added to the sheet.
struct FigureWriter {
    FigureWriter(const OutputDir& s, Progress* p) : stage(s), progress(p) {}
    const OutputDir& stage;
    Progress* progress;  // one unit per file saved
    Json list = Json::array();  // report.json "figures"
    std::vector<SheetPanel> panels;

    Status save(const std::string& name, const Image& img, const std::string& label) {
        Status s = save_png(stage.path("figures/" + name), img.view());
        if (!s) return s;
        list.push(Json::string("figures/" + name));
        panels.push_back(SheetPanel{label, img});
        progress_advance(progress);
        return Status::success();
    }
    // figures/sheet.png: every figure so far, labelled, 4 to a row.
    Status save_sheet() {
        Image sheet = contact_sheet(panels, 4, 320, 320);
        Status s = save_png(stage.path("figures/sheet.png"), sheet.view());
        if (!s) return s;
        list.push(Json::string("figures/sheet.png"));
        progress_advance(progress);
        return Status::success();
    }
};

// The photo as loaded (before the despilled cut-out replaced it).
const Image& loaded_photo(const BakeView& view, const Image& original) {
    return original.empty() ? view.photo : original;
}

// 4.1: each view's photo, matte and (keyed) cut-out.
Status photo_figures(FigureWriter& w, const std::vector<BakeView>& views, const Segmentation& seg) {
    for (std::size_t v = 0; v < views.size(); ++v) {
        Status st = w.save("4.1_" + views[v].name + "_photo.png", loaded_photo(views[v], seg.originals[v]),
                           "4.1 " + views[v].name + " photo");
        if (!st) return st;
        st = w.save("4.1_" + views[v].name + "_matte.png", views[v].matte, "4.1 " + views[v].name + " matte");
        if (!st) return st;
        if (!seg.cutouts[v].empty()) {
            st = w.save("4.1_" + views[v].name + "_cutout.png", seg.cutouts[v], "4.1 " + views[v].name + " cut-out");
            if (!st) return st;
        }
    }
    return Status::success();
}

// 5.2 (thesis method): each part's planar mesh, mapped into its photo, drawn over it (as the thesis).
Status thesis_planar_mesh_figures(FigureWriter& w, const std::vector<BakeView>& views, const Segmentation& seg,
                                  const ThesisBake& thesis) {
    for (int k = 0; k < 3; ++k) {
        const std::size_t v = static_cast<std::size_t>(thesis.view_of_part[static_cast<std::size_t>(k)]);
        const ThesisPartMesh& pm = thesis.result.parts[static_cast<std::size_t>(k)];
        const std::array<double, 4>& a = thesis.affine[static_cast<std::size_t>(k)];
        Image over = loaded_photo(views[v], seg.originals[v]);
        auto plot = [&](int x, int y) {
            if (x < 0 || y < 0 || x >= over.width || y >= over.height) return;
            std::uint8_t* p = over.pixel(x, y);
            p[0] = 255;
            p[1] = 255;
            p[2] = 0;
        };
        // Edges as DDA lines with a fixed step count (max |dx|, |dy| in pixels), rounded half up.
        for (const auto& f : pm.faces)
            for (int e = 0; e < 3; ++e) {
                const glm::dvec2 p0 = pm.planar[f[static_cast<std::size_t>(e)]], p1 = pm.planar[f[static_cast<std::size_t>((e + 1) % 3)]];
                const double x0 = (a[0] * p0.x) + a[1], y0 = (a[2] * p0.y) + a[3];
                const double x1 = (a[0] * p1.x) + a[1], y1 = (a[2] * p1.y) + a[3];
                const int n = static_cast<int>(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
                if (n > 4096) continue;
                for (int i = 0; i <= n; ++i) {
                    const double t = static_cast<double>(i) / n;
                    plot(static_cast<int>(std::floor((x0 + ((x1 - x0) * t)) + 0.5)),
                         static_cast<int>(std::floor((y0 + ((y1 - y0) * t)) + 0.5)));
                }
            }
        Status st = w.save(std::string("5.2_") + thesis_part_name(static_cast<ThesisPart>(k)) + "_planar_mesh.png", over,
                           std::string("5.2 ") + thesis_part_name(static_cast<ThesisPart>(k)) + " planar mesh");
        if (!st) return st;
    }
    return Status::success();
}

// 5.2: the mesh's visible edges, projected by each camera, over its photo.
Status projected_mesh_figures(FigureWriter& w, const Mesh& mesh, const std::vector<BakeView>& views,
                              const Segmentation& seg, int threads) {
    for (std::size_t v = 0; v < views.size(); ++v) {
        Framebuffer fb(views[v].camera.width, views[v].camera.height, Rgba8{0, 0, 0, 0});
        RenderParams rp;
        rp.view = views[v].camera.view;
        rp.proj = views[v].camera.proj;
        rp.shade = Shade::flat;
        rp.flat_color = Rgba8{1, 2, 3, 255};
        rp.wireframe = true;
        rp.wire_color = Rgba8{255, 255, 0, 255};
        rp.threads = threads;
        Status st = render(mesh, rp, fb);
        if (!st) return st;
        Image over = loaded_photo(views[v], seg.originals[v]);
        for (std::size_t i = 0, n = static_cast<std::size_t>(over.width) * over.height; i < n; ++i) {
            const std::uint8_t* c = &fb.color.data[i * 4];
            if (c[0] == 255 && c[1] == 255 && c[2] == 0) {
                over.data[i * 3] = 255;
                over.data[i * 3 + 1] = 255;
                over.data[i * 3 + 2] = 0;
            }
        }
        st = w.save("5.2_" + views[v].name + "_projected_mesh.png", over, "5.2 " + views[v].name + " projected mesh");
        if (!st) return st;
    }
    return Status::success();
}

// 5.1: the mesh coloured by the view each texel is taken from (its parts), front camera; the source-view
// and weight maps themselves.
Status source_figures(FigureWriter& w, const Mesh& mesh, const std::vector<BakeView>& views, const BakeResult& B,
                      int threads) {
    const Texture src = make_texture(B.source_map.view());
    const Camera& c = views[views.size() / 2].camera;
    auto fb = render_textured(mesh, src, c, threads, true);
    if (!fb) return fb.error();
    Status st = w.save("5.1_mesh_parts.png", fb->color, "5.1 mesh parts by source view");
    if (!st) return st;
    st = w.save("source_view_map.png", B.source_map, "source view per texel");
    if (!st) return st;
    return w.save("weight_map.png", B.weight_map, "largest view weight per texel");
}

// 5.3: the same texture without multi-band blending (1 level = per-texel weighted mean, no gains), and with.
Status blending_figures(FigureWriter& w, const JobBake& bake) {
    BakeOptions raw = bake.options;
    raw.blend_levels = 1;
    raw.gains = GainMode::none;
    raw.manual_gains.clear();
    auto before = finish_bake(*bake.cache, raw);
    if (!before) return before.error();
    Status st = w.save("5.3_before_blending.png", before->texture, "5.3 before: no gains, no bands");
    if (!st) return st;
    return w.save("5.3_after_blending.png", bake.result.texture,
                  "5.3 after: gains + " + std::to_string(bake.result.report.blend_levels) + "-level blend");
}

// 5.4: the textured model from the front camera and from a novel view (yaw 30, pitch 10).
Status model_figures(FigureWriter& w, const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views,
                     const Outputs& out) {
    {
        const Camera& c = views[views.size() / 2].camera;
        auto fb = render_textured(mesh, out.texture, c, job.threads);
        if (!fb) return fb.error();
        Status st = w.save("5.4_textured_model.png", fb->color, "5.4 textured model");
        if (!st) return st;
    }
    const Camera c = orbit_camera(out.bmin, out.bmax, 30.0, 10.0, 0.0, 30.0, job.render_size, job.render_size);
    auto fb = render_textured(mesh, out.texture, c, job.threads);
    if (!fb) return fb.error();
    return w.save("5.4_novel_view.png", fb->color, "5.4 novel view (yaw 30, pitch 10)");
}

}  // namespace

Result<Json> write_figures(const TextureJob& job, const OutputDir& stage, const Mesh& mesh,
                           const std::vector<BakeView>& views, const Segmentation& seg,
                           const Parametrization& param, const JobBake& bake, const Outputs& out,
                           Progress* progress) {
    FigureWriter w(stage, progress);
    if (!job.figures) return w.list;
    Status st = photo_figures(w, views, seg);
    if (st && bake.options.thesis) st = thesis_planar_mesh_figures(w, views, seg, param.thesis);
    if (st && !bake.options.thesis) st = projected_mesh_figures(w, mesh, views, seg, job.threads);
    if (st) st = source_figures(w, mesh, views, bake.result, job.threads);
    if (st) st = blending_figures(w, bake);
    if (st) st = model_figures(w, job, mesh, views, out);
    if (st) st = w.save_sheet();
    if (!st) return st.error();
    return w.list;
}

}  // namespace facetex::job_steps
