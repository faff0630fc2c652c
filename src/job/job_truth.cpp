// The job's truth evaluation (job_steps.hpp, SPEC.md §6.9): the result rendered by the truth cameras against
// the truth photos; with a ground-truth texture also that texture and the upper bound of the bake.
#include "job_steps.hpp"

#include <cmath>

namespace facetex::job_steps {

namespace {

Result<std::vector<TruthView>> load_truth(const std::string& dir) {
    const std::string path = dir + "/truth_cameras.json";
    auto doc = load_json(path);
    if (!doc) return doc.error();
    auto cams = parse_cameras(*doc, path);
    if (!cams) return cams.error();
    const Json* views = doc->find("views");
    if (!views || !views->is_array() || views->size() != cams->size())
        return Error(path, "expected a \"views\" array with file and mask names");
    std::vector<TruthView> out;
    for (std::size_t i = 0; i < views->size(); ++i) {
        const Json& v = (*views)[i];
        const Json* f = v.find("file");
        const Json* m = v.find("mask");
        const Json* y = v.find("yaw_deg");
        if (!f || !f->is_string() || !m || !m->is_string())
            return Error(path, v.line, v.column, "truth view needs \"file\" and \"mask\" strings");
        TruthView t;
        t.name = (*cams)[i].name;
        t.file = dir + "/" + f->as_string();
        t.mask = dir + "/" + m->as_string();
        t.yaw = (y && y->is_number()) ? y->as_number() : 0.0;
        t.camera = (*cams)[i];
        out.push_back(std::move(t));
    }
    return out;
}

// PSNR of a textured render against each truth view (inside the truth mask eroded by 1 px).
Result<Json> evaluate_truth(const Mesh& mesh, const Texture& tex, const std::vector<TruthView>& truth, int threads,
                            ErrorStats& pooled_30, const std::string& label) {
    Json views = Json::array();
    for (const TruthView& t : truth) {
        auto img = load_image(t.file, 3);
        if (!img) return img.error();
        auto mask = load_image(t.mask, 1);
        if (!mask) return mask.error();
        if (img->width != t.camera.width || img->height != t.camera.height || mask->width != img->width ||
            mask->height != img->height)
            return Error(t.file, "truth image and mask must match the camera size");
        auto fb = render_textured(mesh, tex, t.camera, threads);
        if (!fb) return fb.error();
        Image r = rgba_to_rgb(fb->color);
        Image m = erode_mask(*mask, 1);
        ErrorStats s = error_stats(r.view(), img->view(), m.view(), 3);
        if (std::fabs(t.yaw) <= 30.0 + 1e-9) pooled_30.add(s);
        Json j = Json::object();
        j.set("name", Json::string(t.name));
        j.set("yaw_deg", num(t.yaw));
        j.set("pixels", num(static_cast<double>(s.pixels)));
        j.set("psnr_db", psnr_json(s));
        j.set("mae", num(s.mae(3)));
        j.set("share_off_by_10", num(s.pixels ? static_cast<double>(s.off_by_10) / static_cast<double>(s.pixels) : 0.0));
        j.set("what", Json::string(label));
        views.push(j);
    }
    return views;
}

// Ideal photos: the ground-truth texture rendered unlit by facetex from the views' cameras, gain 1, exact
// coverage mattes.
Result<std::vector<BakeView>> ideal_photos(const Mesh& source_mesh, const Texture& truth_texture,
                                           const std::vector<BakeView>& views, int threads) {
    std::vector<BakeView> ideal(views.size());
    for (std::size_t v = 0; v < views.size(); ++v) {
        auto fb = render_textured(source_mesh, truth_texture, views[v].camera, threads);
        if (!fb) return fb.error();
        ideal[v].name = views[v].name;
        ideal[v].camera = views[v].camera;
        ideal[v].photo = rgba_to_rgb(fb->color);
        ideal[v].matte = Image(fb->width(), fb->height(), 1);
        for (std::size_t i = 0; i < ideal[v].matte.data.size(); ++i)
            ideal[v].matte.data[i] = fb->color.data[i * 4 + 3] ? 255 : 0;
    }
    return ideal;
}

// The ground-truth texture itself, rendered the same way (measures the renderers' agreement), and the upper
// bound; their members appended to truth_json.
Status evaluate_ground_truth_texture(const TruthInputs& truth, const Mesh& mesh, const Mesh& source_mesh,
                                     const std::vector<BakeView>& views, const BakeOptions& options, int threads,
                                     Json& truth_json, Progress* progress, const Mesh& shape,
                                     const Mesh& shape_source) {
    ErrorStats gt;
    auto gv = evaluate_truth(source_mesh, truth.texture, truth.views, threads, gt, "ground-truth texture");
    if (!gv) return gv.error();
    truth_json.set("ground_truth_texture_views", *gv);
    truth_json.set("ground_truth_texture_pooled_psnr_db_yaw_pm30", psnr_json(gt));
    progress_advance(progress);
    // Upper bound: ideal photos baked with the same options through the same atlas. The gap between it and
    // the result is the error of segmentation, gains, noise and blending; what remains in it is the loss of
    // resampling through the photos' resolution.
    // --deform mesh: the ideal photos are of the fitted shape (what the cameras see), baked on it.
    auto ideal = ideal_photos(shape_source, truth.texture, views, threads);
    if (!ideal) return ideal.error();
    BakeOptions ib = options;
    ib.gains = GainMode::none;
    ib.manual_gains.clear();
    ib.delight = DelightMode::none;  // rendered unlit: there is no light to remove (§6.17)
    auto ub_tex = bake_texture(shape, *ideal, ib);
    if (!ub_tex) return ub_tex.error();
    progress_advance(progress);
    const Texture ubt = make_texture(ub_tex->texture.view());
    ErrorStats up;
    auto ub = evaluate_truth(mesh, ubt, truth.views, threads, up, "upper bound (ideal photos, same bake)");
    if (!ub) return ub.error();
    truth_json.set("upper_bound_views", *ub);
    truth_json.set("upper_bound_pooled_psnr_db_yaw_pm30", psnr_json(up));
    progress_advance(progress);
    return Status::success();
}

}  // namespace

Result<TruthInputs> load_truth_inputs(const TextureJob& job) {
    TruthInputs out;
    if (!job.truth_dir.empty()) {
        auto t = load_truth(job.truth_dir);
        if (!t) return t.error();
        out.views = std::move(*t);
    }
    if (!job.truth_texture_path.empty()) {
        auto img = load_image(job.truth_texture_path);
        if (!img) return img.error();
        out.texture = make_texture(img->view());
    }
    return out;
}

Result<Json> evaluate_against_truth(const TextureJob& job, const TruthInputs& truth, const Mesh& mesh,
                                    const Mesh& source_mesh, const Texture& texture,
                                    const std::vector<BakeView>& views, const BakeOptions& options,
                                    Progress* progress, const Mesh* shape, const Mesh* shape_source) {
    if (truth.views.empty()) return Json::null();
    Json truth_json = Json::object();
    ErrorStats pooled;
    auto per_view = evaluate_truth(mesh, texture, truth.views, job.threads, pooled, "result");
    if (!per_view) return per_view.error();
    truth_json.set("views", *per_view);
    truth_json.set("pooled_psnr_db_yaw_pm30", psnr_json(pooled));
    truth_json.set("pooled_mae_yaw_pm30", num(pooled.mae(3)));
    progress_advance(progress);
    if (!truth.texture.texels.empty()) {
        Status s = evaluate_ground_truth_texture(truth, mesh, source_mesh, views, options, job.threads, truth_json,
                                                 progress, shape ? *shape : mesh,
                                                 shape_source ? *shape_source : source_mesh);
        if (!s) return s.error();
    }
    return truth_json;
}

}  // namespace facetex::job_steps
