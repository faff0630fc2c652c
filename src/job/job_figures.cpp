// The job's figures (job_steps.hpp, SPEC.md §6.10): figures/*.png, numbered after the thesis' figures, and
// figures/sheet.png, all of them labelled on one contact sheet.
#include "job_steps.hpp"

#include "facetex/progress.hpp"
#include "facetex/project.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace facetex::job_steps {

namespace {

// One figure: its file name (in figures/) and where its image comes from.
struct Figure {
    std::string name;
    std::function<Result<Image>()> make;  // makes the image (on one thread), or
    const Image* image = nullptr;         // the image exists already
    std::string same_as;                  // a file of OUTDIR with exactly this figure's bytes: copied, not encoded
    bool slow = false;                    // among the longest tasks: run first
};

// The figures in their fixed order (report.json "figures", the sheet's panels) and the sheet's thumbnails.
struct FigurePlan {
    std::vector<Figure> figures;
    std::vector<SheetPanel> panels;  // label and thumbnail (sheet_thumbnail) per figure

    void add(Figure f, const std::string& label) {
        figures.push_back(std::move(f));
        panels.push_back(SheetPanel{label, Image()});
    }
    void add(const std::string& name, const std::string& label, std::function<Result<Image>()> make,
             bool slow = false) {
        add(Figure{name, std::move(make), nullptr, "", slow}, label);
    }
    void add_image(const std::string& name, const std::string& label, const Image& img, std::string same_as = "") {
        add(Figure{name, nullptr, &img, std::move(same_as), false}, label);
    }
};

constexpr int kSheetCell = 320;  // the sheet's cells, 4 to a row

// The photo as loaded (before the despilled cut-out replaced it).
const Image& loaded_photo(const BakeView& view, const Image& original) {
    return original.empty() ? view.photo : original;
}

// 4.1: each view's photo, matte and (keyed) cut-out.
void photo_figures(FigurePlan& plan, const std::vector<BakeView>& views, const Segmentation& seg) {
    for (std::size_t v = 0; v < views.size(); ++v) {
        const std::string& n = views[v].name;
        plan.add_image("4.1_" + n + "_photo.png", "4.1 " + n + " photo", loaded_photo(views[v], seg.originals[v]));
        plan.add_image("4.1_" + n + "_matte.png", "4.1 " + n + " matte", views[v].matte);
        if (!seg.cutouts[v].empty()) plan.add_image("4.1_" + n + "_cutout.png", "4.1 " + n + " cut-out", seg.cutouts[v]);
    }
}

// 5.2 (thesis method): part k's planar mesh, mapped into its photo, drawn over it (as the thesis).
Image thesis_planar_mesh(const std::vector<BakeView>& views, const Segmentation& seg, const ThesisBake& thesis,
                         int k) {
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
    return over;
}

// 5.2: the mesh's visible edges, projected by the view's camera, over its photo.
Result<Image> projected_mesh(const Mesh& mesh, const BakeView& view, const Image& original) {
    Framebuffer fb(view.camera.width, view.camera.height, Rgba8{0, 0, 0, 0});
    RenderParams rp;
    rp.view = view.camera.view;
    rp.proj = view.camera.proj;
    rp.shade = Shade::flat;
    rp.flat_color = Rgba8{1, 2, 3, 255};
    rp.wireframe = true;
    rp.wire_color = Rgba8{255, 255, 0, 255};
    rp.threads = 1;
    Status st = render(mesh, rp, fb);
    if (!st) return st.error();
    Image over = loaded_photo(view, original);
    for (std::size_t i = 0, n = static_cast<std::size_t>(over.width) * over.height; i < n; ++i) {
        const std::uint8_t* c = &fb.color.data[i * 4];
        if (c[0] == 255 && c[1] == 255 && c[2] == 0) {
            over.data[i * 3] = 255;
            over.data[i * 3 + 1] = 255;
            over.data[i * 3 + 2] = 0;
        }
    }
    return over;
}

// 5.2: the thesis' planar meshes (--method thesis) or the projected meshes.
void mesh_figures(FigurePlan& plan, const Mesh& mesh, const std::vector<BakeView>& views, const Segmentation& seg,
                  const JobBake& bake, const Parametrization& param) {
    if (bake.options.thesis) {
        for (int k = 0; k < 3; ++k) {
            const std::string part = thesis_part_name(static_cast<ThesisPart>(k));
            plan.add("5.2_" + part + "_planar_mesh.png", "5.2 " + part + " planar mesh",
                     [&, k]() -> Result<Image> { return thesis_planar_mesh(views, seg, param.thesis, k); });
        }
        return;
    }
    for (std::size_t v = 0; v < views.size(); ++v)
        plan.add("5.2_" + views[v].name + "_projected_mesh.png", "5.2 " + views[v].name + " projected mesh",
                 [&, v] { return projected_mesh(mesh, views[v], seg.originals[v]); });
}

// The front camera's (the middle view's) render of the mesh with `tex`, on one thread.
Result<Image> front_render(const Mesh& mesh, const std::vector<BakeView>& views, const Texture& tex, bool wireframe) {
    auto fb = render_textured(mesh, tex, views[views.size() / 2].camera, 1, wireframe);
    if (!fb) return fb.error();
    return std::move(fb->color);
}

// 5.1: the mesh coloured by the view each texel is taken from (its parts), front camera; the source-view
// and weight maps themselves.
void source_figures(FigurePlan& plan, const Mesh& mesh, const std::vector<BakeView>& views, const BakeResult& B) {
    plan.add("5.1_mesh_parts.png", "5.1 mesh parts by source view",
             [&] { return front_render(mesh, views, make_texture(B.source_map.view()), true); });
    plan.add_image("source_view_map.png", "source view per texel", B.source_map);
    plan.add_image("weight_map.png", "largest view weight per texel", B.weight_map);
}

// 5.3: the same texture without multi-band blending (1 level = per-texel weighted mean, no gains), and with.
void blending_figures(FigurePlan& plan, const JobBake& bake) {
    plan.add("5.3_before_blending.png", "5.3 before: no gains, no bands", [&]() -> Result<Image> {
        BakeOptions raw = bake.options;
        raw.blend_levels = 1;
        raw.gains = GainMode::none;
        raw.manual_gains.clear();
        raw.threads = 1;
        auto before = finish_bake(*bake.cache, raw);
        if (!before) return before.error();
        return std::move(before->texture);
    }, true);
    plan.add_image("5.3_after_blending.png",
                   "5.3 after: gains + " + std::to_string(bake.result.report.blend_levels) + "-level blend",
                   bake.result.texture, "texture.png");  // the same image as texture.png
}

// De-lighting (SPEC.md §6.17), when applied: per view its shading s_v drawn from its camera (the view's shading
// atlas on the mesh: 255 = 1) and its photo divided by it where the mesh covers the pixel (⌊(c·255 + g/2) / g⌋,
// g = max(shading, 51), clamped); the albedo atlas (texture.png) beside the shaded one (texture × the samples'
// mean shading / 255, rounded: the light left in).
void delight_figures(FigurePlan& plan, const Mesh& mesh, const std::vector<BakeView>& views, const Segmentation& seg,
                     const BakeResult& B) {
    if (!B.report.delight.applied || B.view_shading.size() != views.size()) return;
    for (std::size_t v = 0; v < views.size(); ++v) {
        const std::string& n = views[v].name;
        auto shading_render = [&mesh, &views, &B, v]() -> Result<Image> {
            const Image& sh = B.view_shading[v];
            Image grey(sh.width, sh.height, 3);
            for (std::size_t i = 0; i < sh.data.size(); ++i)
                for (std::size_t k = 0; k < 3; ++k) grey.data[i * 3 + k] = sh.data[i];
            auto fb = render_textured(mesh, make_texture(grey.view()), views[v].camera, 1, false);
            if (!fb) return fb.error();
            return std::move(fb->color);
        };
        plan.add("delight_" + n + "_shading.png", "de-light: " + n + " shading", shading_render);
        plan.add("delight_" + n + "_delit.png", "de-light: " + n + " photo de-lit", [&views, &seg, v, shading_render]() -> Result<Image> {
            auto sh = shading_render();
            if (!sh) return sh.error();
            Image out = to_image(loaded_photo(views[v], seg.originals[v]).view());
            for (int y = 0; y < out.height; ++y)
                for (int x = 0; x < out.width; ++x) {
                    const std::uint8_t* s = sh->pixel(x, y);
                    if (s[3] == 0) continue;
                    const int g = std::max<int>(s[0], 51);
                    std::uint8_t* c = out.pixel(x, y);
                    for (int k = 0; k < 3; ++k) c[k] = static_cast<std::uint8_t>(std::min(255, (c[k] * 255 + g / 2) / g));
                }
            return out;
        });
    }
    plan.add_image("delight_albedo_atlas.png", "de-light: albedo atlas (texture.png)", B.texture, "texture.png");
    plan.add("delight_shaded_atlas.png", "de-light: atlas with the light left in",
             [&B]() -> Result<Image> { return shaded_atlas(B.texture, B.shading); });
}

// 5.4: the textured model from the front camera and from a novel view (yaw 30, pitch 10).
// `novel`: the mesh of the novel view (model.obj: the template with --deform mesh).
void model_figures(FigurePlan& plan, const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views,
                   const Outputs& out, const Mesh& novel) {
    // The same render as renders/view_NAME.png of the middle view (write_outputs): its bytes copied.
    plan.add(Figure{"5.4_textured_model.png", [&] { return front_render(mesh, views, out.texture, false); }, nullptr,
                    "renders/view_" + views[views.size() / 2].name + ".png", false},
             "5.4 textured model");
    plan.add("5.4_novel_view.png", std::string("5.4 novel view (yaw 30, pitch 10)") + (&novel != &mesh ? ", template" : ""), [&]() -> Result<Image> {
        const Camera c = orbit_camera(out.bmin, out.bmax, 30.0, 10.0, 0.0, 30.0, job.render_size, job.render_size);
        auto fb = render_textured(novel, out.texture, c, 1);
        if (!fb) return fb.error();
        return std::move(fb->color);
    });
}

// ---- --deform mesh: the template fit's figures (SPEC.md §6.15) ----

// A line from (x0, y0) to (x1, y1) (pixel coordinates, continuous) into an RGB image: max(|dx|, |dy|) + 1 dots
// at x0 + i·dx/n, y0 + i·dy/n (binary64), each the pixel floor() falls in, clipped.
void draw_line(Image& img, double x0, double y0, double x1, double y1, const std::uint8_t rgb[3]) {
    const double dx = x1 - x0, dy = y1 - y0;
    const double n = std::ceil(std::max(std::fabs(dx), std::fabs(dy)));
    const int steps = n > 4096.0 ? 4096 : static_cast<int>(n);
    for (int i = 0; i <= steps; ++i) {
        const double t = steps ? static_cast<double>(i) / static_cast<double>(steps) : 0.0;
        const double x = std::floor(x0 + (t * dx)), y = std::floor(y0 + (t * dy));
        if (!(x >= 0.0 && y >= 0.0 && x < img.width && y < img.height)) continue;
        std::uint8_t* p = &img.data[((static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width)) +
                                     static_cast<std::size_t>(x)) * 3];
        for (int c = 0; c < 3; ++c) p[c] = rgb[c];
    }
}

// A pin's template point under `positions`: Σ_m bary[m]·p[vertex[m]] (binary64, m in order).
glm::dvec3 pin_point(const std::vector<glm::vec3>& positions, const FitPin& pin) {
    glm::dvec3 x(0.0);
    for (int m = 0; m < 3; ++m) {
        const glm::vec3& p = positions[pin.vertex[static_cast<std::size_t>(m)]];
        const double w = pin.bary[static_cast<std::size_t>(m)];
        x = glm::dvec3(x.x + (w * static_cast<double>(p.x)), x.y + (w * static_cast<double>(p.y)),
                       x.z + (w * static_cast<double>(p.z)));
    }
    return x;
}

// fit_VIEW_pins.png: the photo with each pin's pixel (white cross), and its template point projected before the
// fit (the rigid cameras, the template; red) and after (the refined cameras, the fitted shape; green), each
// with its residual drawn as an arrow from the pixel, magnified kArrowScale times.
constexpr double kArrowScale = 8.0;
Image pins_figure(const BakeView& view, const Image& original, const JobFit& fit, const Mesh& template_mesh,
                  const Mesh& fitted, std::size_t v) {
    Image img = loaded_photo(view, original);
    const std::uint8_t white[3] = {255, 255, 255}, red[3] = {255, 40, 40}, green[3] = {40, 255, 40};
    for (const FitPin& pin : fit.pins[v]) {
        glm::dvec2 before(0.0), after(0.0);
        const bool b = pinhole_project(fit.start[v], pin_point(template_mesh.positions, pin), &before);
        const bool a = pinhole_project(fit.fit.cameras[v], pin_point(fitted.positions, pin), &after);
        const double x = pin.pixel.x, y = pin.pixel.y;
        if (b) draw_line(img, x, y, x + (kArrowScale * (before.x - x)), y + (kArrowScale * (before.y - y)), red);
        if (a) draw_line(img, x, y, x + (kArrowScale * (after.x - x)), y + (kArrowScale * (after.y - y)), green);
        draw_line(img, x - 2.0, y, x + 2.0, y, white);
        draw_line(img, x, y - 2.0, x, y + 2.0, white);
    }
    return img;
}

// A grey Lambert render of `mesh` (its own area-weighted vertex normals, texture.hpp vertex_normals) from `cam`.
Result<Image> shape_render(const Mesh& mesh, const Camera& cam) {
    Mesh m = mesh;
    const std::vector<glm::dvec3> n = vertex_normals(mesh);
    m.normals.clear();
    for (const glm::dvec3& d : n)
        m.normals.push_back(glm::vec3(static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)));
    for (Triangle& t : m.triangles)
        for (int k = 0; k < 3; ++k) t.n[k] = t.p[k];
    m.texcoords.clear();
    for (Triangle& t : m.triangles)
        for (int k = 0; k < 3; ++k) t.t[k] = kNoIndex;
    Framebuffer fb(cam.width, cam.height, Rgba8{0, 0, 0, 255});
    RenderParams rp;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.shade = Shade::lambert;
    rp.flat_color = Rgba8{200, 200, 200, 255};
    rp.light_dir = glm::vec3(0.3f, 0.4f, 1.0f);
    rp.threads = 1;
    if (Status st = render(m, rp, fb); !st) return st.error();
    return rgba_to_rgb(fb.color);
}

// fit_shape.png: the template (left) and the fitted shape (right), the same orbit camera (yaw 30, pitch 10)
// around the template's box.
Result<Image> shape_figure(const TextureJob& job, const Mesh& template_mesh, const Mesh& fitted, const Outputs& out) {
    const int S = job.render_size;
    const Camera c = orbit_camera(out.bmin, out.bmax, 30.0, 10.0, 0.0, 30.0, S, S);
    auto a = shape_render(template_mesh, c);
    if (!a) return a.error();
    auto b = shape_render(fitted, c);
    if (!b) return b.error();
    Image img(2 * S, S, 3);
    for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x)
            for (int k = 0; k < 3; ++k) {
                const std::size_t i = ((static_cast<std::size_t>(y) * S) + static_cast<std::size_t>(x)) * 3 + k;
                img.data[((static_cast<std::size_t>(y) * 2 * S) + static_cast<std::size_t>(x)) * 3 + k] = a->data[i];
                img.data[((static_cast<std::size_t>(y) * 2 * S) + S + static_cast<std::size_t>(x)) * 3 + k] = b->data[i];
            }
    return img;
}

void deform_figures(FigurePlan& plan, const TextureJob& job, const std::vector<BakeView>& views,
                    const Segmentation& seg, const JobFit& fit, const Mesh& template_mesh, const Mesh& fitted,
                    const Outputs& out) {
    for (std::size_t v = 0; v < views.size(); ++v)
        plan.add("fit_" + views[v].name + "_pins.png",
                 "fit " + views[v].name + " pins: before red, after green (x8)",
                 [&, v]() -> Result<Image> { return pins_figure(views[v], seg.originals[v], fit, template_mesh, fitted, v); });
    plan.add("fit_shape.png", "fit: template | fitted shape",
             [&]() -> Result<Image> { return shape_figure(job, template_mesh, fitted, out); });
}

// Figure i as a task: its image made, its thumbnail kept for the sheet and (FigureMode::all) its file written
// (encoded, or copied from the output with the same bytes); the full image is freed when the task ends.
Status figure_task(const TextureJob& job, const OutputDir& stage, FigurePlan& plan, std::size_t i) {
    const Figure& f = plan.figures[i];
    Image made;
    const Image* img = f.image;
    if (!img) {
        auto r = f.make();
        if (!r) return r.error();
        made = std::move(*r);
        img = &made;
    }
    if (!img->empty()) plan.panels[i].image = sheet_thumbnail(img->view(), kSheetCell, kSheetCell);
    if (job.figures != FigureMode::all) return Status::success();
    const std::string path = stage.path("figures/" + f.name);
    if (f.same_as.empty()) return save_png(path, img->view());
    auto bytes = read_file(stage.path(f.same_as));
    if (!bytes) return bytes.error();
    return write_file_atomic(path, bytes->data(), bytes->size());
}

// Every figure's task (the slow ones first, so no thread is left with one at the end; each task writes only
// its own file and thumbnail), then figures/sheet.png from the thumbnails. Returns report.json "figures".
// progress: the "figures" stage, one unit per figure made (written or, with --figures sheet, only
// thumbnailed) and one for the sheet.
Result<Json> save_figures(const TextureJob& job, const OutputDir& stage, FigurePlan& plan, Progress* progress) {
    std::vector<std::function<Status()>> tasks;
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t i = 0; i < plan.figures.size(); ++i)
            if (plan.figures[i].slow == (pass == 0))
                tasks.push_back([&, i] {
                    Status t = figure_task(job, stage, plan, i);
                    if (t) progress_advance(progress);
                    return t;
                });
    if (progress) progress->begin("figures", static_cast<std::int64_t>(tasks.size()) + 1);
    if (Status st = run_tasks(tasks, job.threads); !st) return st.error();
    const Image sheet = contact_sheet(plan.panels, 4, kSheetCell, kSheetCell);
    if (Status st = save_png(stage.path("figures/sheet.png"), sheet.view()); !st) return st.error();
    progress_advance(progress);
    Json list = Json::array();
    if (job.figures == FigureMode::all)
        for (const Figure& f : plan.figures) list.push(Json::string("figures/" + f.name));
    list.push(Json::string("figures/sheet.png"));
    return list;
}

}  // namespace

Result<Json> write_figures(const TextureJob& job, const OutputDir& stage, const Mesh& mesh,
                           const std::vector<BakeView>& views, const Segmentation& seg,
                           const Parametrization& param, const JobBake& bake, const Outputs& out,
                           Progress* progress, const JobFit* fit, const Mesh* template_mesh) {
    if (job.figures == FigureMode::none) return Json::array();
    FigurePlan plan;
    photo_figures(plan, views, seg);
    mesh_figures(plan, mesh, views, seg, bake, param);
    source_figures(plan, mesh, views, bake.result);
    blending_figures(plan, bake);
    delight_figures(plan, mesh, views, seg, bake.result);
    model_figures(plan, job, mesh, views, out, template_mesh ? *template_mesh : mesh);
    if (fit && template_mesh) deform_figures(plan, job, views, seg, *fit, *template_mesh, mesh, out);
    return save_figures(job, stage, plan, progress);
}

}  // namespace facetex::job_steps
