// The job's inputs (job_steps.hpp): the checks that need no file, OUTDIR's rules, the mesh and the photos;
// and the small helpers every step shares.
#include "job_steps.hpp"

#include "facetex/obj.hpp"

#include <cmath>

namespace facetex::job_steps {

void Timings::stop(const char* key) { json.set(key, num(seconds_since(t0))); }

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

Json num(double v) { return Json::number(v); }

Json vec_json(const std::vector<double>& v) {
    Json a = Json::array();
    for (double x : v) a.push(num(x));
    return a;
}

Json psnr_json(const ErrorStats& s) { return std::isfinite(s.psnr(3)) ? num(s.psnr(3)) : Json::string("inf"); }

Image rgba_to_rgb(const Image& img) {
    Image out(img.width, img.height, 3);
    for (std::size_t i = 0, n = static_cast<std::size_t>(img.width) * img.height; i < n; ++i)
        for (int k = 0; k < 3; ++k) out.data[i * 3 + static_cast<std::size_t>(k)] = img.data[i * static_cast<std::size_t>(img.channels) + static_cast<std::size_t>(k)];
    return out;
}

Result<Framebuffer> render_textured(const Mesh& mesh, const Texture& tex, const Camera& cam, int threads,
                                    bool wireframe) {
    Framebuffer fb(cam.width, cam.height, Rgba8{0, 0, 0, 0});
    Status st = draw_textured(mesh, tex, cam, fb, threads, wireframe);
    if (!st) return st.error();
    return fb;
}

Status check_job(const TextureJob& job) {
    const std::size_t NV = job.photo_paths.size();
    if (NV == 0) return Error("no photos given");
    if (job.view_names.size() != NV) return Error("internal: view names and photos differ in count");
    if (!job.matte_paths.empty() && job.matte_paths.size() != NV) return Error("give a matte for every photo or none");
    if (job.out_dir.empty()) return Error("no output directory given (-o OUTDIR)");
    // A map is used by the best-view MRF (the face core) and by named pins (--align landmarks); a job that has
    // neither would take it and ignore it. (With --align landmarks, a map the pin file does not need is refused
    // once the file is read: job_cameras.cpp.)
    if (!job.mesh_landmarks_path.empty() && !face_core_rule(job) && job.align != AlignMode::landmarks)
        return Error("--mesh-landmarks is used by --assign best-view with --seam mrf (pinhole cameras), for the face "
                     "core, and by --align landmarks, for named pins, only");
    return Status::success();
}

bool face_core_rule(const TextureJob& job) {
    return job.bake.assign == ViewAssign::best_view && job.bake.seam_rule == SeamRule::mrf &&
           job.method != ProjectionMethod::thesis;
}

namespace {

// An OUTDIR written by facetex texture before output markers existed (io.hpp OutputDir): report.json names
// its renders and figures; with the fixed files that is everything it wrote (model.glb came after the
// markers, but an unmarked output of today's facetex, its marker lost, holds one too).
std::optional<std::vector<std::string>> unmarked_texture_output(const std::string& dir) {
    auto rep = load_json(dir + "/report.json");
    if (!rep) return std::nullopt;
    const Json* version = rep->find("facetex_version");
    const Json* job = rep->find("job");
    const Json* renders = rep->find("renders");
    const Json* figures = rep->find("figures");
    if (!version || !version->is_string() || !job || !job->is_object() || !renders || !renders->is_array() ||
        !figures || !figures->is_array())
        return std::nullopt;
    std::vector<std::string> files = {"model.obj",   "model.mtl", "model.glb", "texture.png",
                                      "report.json", "renders/", "figures/"};
    for (const Json* list : {renders, figures})
        for (const Json& f : list->items()) {
            if (!f.is_string()) return std::nullopt;
            const std::string& n = f.as_string();
            if (n.rfind("renders/", 0) != 0 && n.rfind("figures/", 0) != 0) return std::nullopt;
            files.push_back(n);
        }
    return files;
}

}  // namespace

OutputDirOptions texture_output_options(const TextureJob& job) {
    OutputDirOptions oo;
    oo.generator = "facetex texture";
    oo.force = job.force;
    oo.unmarked_files = unmarked_texture_output;
    return oo;
}

Result<Mesh> load_job_mesh(const TextureJob& job) {
    auto mesh_r = load_obj(job.mesh_path);
    if (!mesh_r) return mesh_r.error();
    Mesh mesh = std::move(*mesh_r);
    if (mesh.triangles.empty()) return Error(job.mesh_path, "mesh has no faces");
    return mesh;
}

Result<std::vector<BakeView>> load_photos(const TextureJob& job) {
    const std::size_t NV = job.photo_paths.size();
    // Decoded in parallel, one task per photo (stb_image keeps its failure reason per thread); then checked
    // in view order, so the error reported is the one the views give one after another.
    std::vector<Result<Image>> decoded(NV, Result<Image>(Image()));
    std::vector<std::function<Status()>> tasks;
    for (std::size_t v = 0; v < NV; ++v)
        tasks.push_back([&, v] {
            decoded[v] = load_image(job.photo_paths[v], 3);
            return Status::success();
        });
    if (Status s = run_tasks(tasks, job.threads); !s) return s.error();
    std::vector<BakeView> views(NV);
    for (std::size_t v = 0; v < NV; ++v) {
        views[v].name = job.view_names[v];
        if (!decoded[v]) return decoded[v].error();
        views[v].photo = std::move(*decoded[v]);
        if (v > 0 && (views[v].photo.width != views[0].photo.width || views[v].photo.height != views[0].photo.height))
            return Error(job.photo_paths[v], "photo is " + std::to_string(views[v].photo.width) + "x" +
                                                 std::to_string(views[v].photo.height) + " but " + job.photo_paths[0] +
                                                 " is " + std::to_string(views[0].photo.width) + "x" +
                                                 std::to_string(views[0].photo.height) + ": photos must have one size");
    }
    return views;
}

}  // namespace facetex::job_steps
