// The job's bake and its outputs (job_steps.hpp): prepare_bake → (on_prepared) → finish_bake, then
// texture.png, model.obj + model.mtl and renders/ into the staging directory.
#include "job_steps.hpp"

#include "facetex/obj.hpp"

#include <cstdio>

namespace facetex::job_steps {

namespace {

// The view whose automatic gain is 1: job.gain_reference by name ("none": no view); when neither it nor
// the bake options name one, "front" if there is such a view.
Status set_gain_reference(const TextureJob& job, const std::vector<BakeView>& views, BakeOptions& bo) {
    if (bo.reference_view < 0 && job.gain_reference.empty()) {
        for (std::size_t v = 0; v < views.size(); ++v)
            if (views[v].name == "front") bo.reference_view = static_cast<int>(v);
    } else if (!job.gain_reference.empty() && job.gain_reference != "none") {
        for (std::size_t v = 0; v < views.size(); ++v)
            if (views[v].name == job.gain_reference) bo.reference_view = static_cast<int>(v);
        if (bo.reference_view < 0) return Error("--gain-reference: no view named \"" + job.gain_reference + "\"");
    }
    return Status::success();
}

// model.obj + model.mtl: the mesh (with the atlas it was baked into) with one material mapping texture.png.
Status write_model(const OutputDir& stage, const Mesh& mesh) {
    Mesh out_mesh = mesh;
    Material mat;
    mat.name = "facetex";
    mat.Kd = glm::vec3(1.0f, 1.0f, 1.0f);
    mat.has_Kd = true;
    mat.illum = 1;
    mat.maps.emplace_back("map_Kd", "texture.png");
    out_mesh.materials = {mat};
    for (Triangle& t : out_mesh.triangles) t.material = 0;
    ObjWriteOptions wo;
    wo.mtl_name = "model.mtl";
    return write_obj(stage.path("model.obj"), out_mesh, wo);
}

// A file of renders/: its name and the camera it is seen from.
struct Shot {
    std::string name;
    Camera camera;
};

// renders/: each input camera's view, then the turntable of job.turntable orbit cameras around the box.
std::vector<Shot> render_shots(const TextureJob& job, const std::vector<BakeView>& views, glm::vec3 bmin,
                               glm::vec3 bmax) {
    std::vector<Shot> shots;
    for (const BakeView& view : views) shots.push_back(Shot{"renders/view_" + view.name + ".png", view.camera});
    for (int i = 0; i < job.turntable; ++i) {
        const double yaw = -180.0 + (360.0 * i) / job.turntable;
        char name[64];
        std::snprintf(name, sizeof name, "renders/turntable_%02d.png", i);
        shots.push_back(Shot{name, orbit_camera(bmin, bmax, yaw, 0.0, 0.0, 30.0, job.render_size, job.render_size)});
    }
    return shots;
}

// renders/NAME.png of a camera's view of the textured mesh, on one thread (a task of write_outputs).
Status save_render(const OutputDir& stage, const Shot& shot, const Mesh& mesh, const Texture& tex) {
    auto fb = render_textured(mesh, tex, shot.camera, 1);
    if (!fb) return fb.error();
    return save_png(stage.path(shot.name), fb->color.view());
}

}  // namespace

Result<JobBake> bake_views(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views,
                           const ThesisBake& thesis) {
    JobBake b;
    b.options = job.bake;
    b.options.threads = job.threads;
    if (job.method == ProjectionMethod::thesis) b.options.thesis = &thesis;
    if (Status s = set_gain_reference(job, views, b.options); !s) return s.error();
    auto cache = prepare_bake(mesh, views, b.options);
    if (!cache) return cache.error();
    b.cache = std::move(*cache);
    if (job.on_prepared && !job.on_prepared(PreparedBake{mesh, views, b.options, *b.cache})) {
        b.stopped = true;
        return b;
    }
    auto baked = finish_bake(*b.cache, b.options);
    if (!baked) return baked.error();
    b.result = std::move(*baked);
    return b;
}

Result<Outputs> write_outputs(const TextureJob& job, OutputDir& stage, const Mesh& mesh,
                              const std::vector<BakeView>& views, const BakeResult& baked) {
    Status st = stage.stage();
    for (const char* sub : {"renders", "figures"})
        if (st) st = make_directories(stage.path(sub));
    if (!st) return st.error();

    Outputs out;
    out.texture = make_texture(baked.texture.view());
    glm::vec3 bmin(1e30f), bmax(-1e30f);
    for (const auto& p : mesh.positions) {
        bmin = glm::min(bmin, p);
        bmax = glm::max(bmax, p);
    }
    out.bmin = bmin;
    out.bmax = bmax;
    const std::vector<Shot> shots = render_shots(job, views, bmin, bmax);

    // One task per file, texture.png (the largest encode) first; each file's bytes are the same as one after
    // another (run_tasks).
    std::vector<std::function<Status()>> tasks;
    tasks.push_back([&] { return save_png(stage.path("texture.png"), baked.texture.view()); });
    tasks.push_back([&] { return write_model(stage, mesh); });
    for (const Shot& shot : shots) tasks.push_back([&] { return save_render(stage, shot, mesh, out.texture); });
    if (Status s = run_tasks(tasks, job.threads); !s) return s.error();

    out.renders = Json::array();
    for (const Shot& shot : shots) out.renders.push(Json::string(shot.name));
    return out;
}

}  // namespace facetex::job_steps
