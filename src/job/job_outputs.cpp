// The job's bake and its outputs (job_steps.hpp): prepare_bake → (on_prepared) → finish_bake, then
// texture.png, model.obj + model.mtl, model.glb and renders/ into the staging directory.
#include "job_steps.hpp"

#include "facetex/gltf.hpp"
#include "facetex/image.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"
#include "facetex/progress.hpp"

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

// --mesh-landmarks: the map checked against the mesh and its face core (landmarks.hpp) into the bake options;
// the core's triangles are the mesh's own (every atlas keeps the mesh's triangle order).
// A map given for named pins only (a rule without a face term) gives no core.
Status set_face_core(const TextureJob& job, const Mesh& mesh, BakeOptions& bo) {
    if (job.mesh_landmarks_path.empty() || !face_core_rule(job)) return Status::success();
    auto map = load_mesh_landmarks(job.mesh_landmarks_path);
    if (!map) return map.error();
    if (Status s = check_mesh_landmarks(*map, mesh, job.mesh_landmarks_path); !s) return s;
    auto core = face_core(mesh, *map);
    if (!core) return Error(job.mesh_landmarks_path, core.error().message);
    bo.face_core = std::move(core->in_core);
    return Status::success();
}

// model.obj + model.mtl: the mesh (with the atlas it was baked into) with one material mapping texture.png.
// fitted.obj (--deform mesh): the same with the fitted positions, sharing model.mtl (only the OBJ is written).
Status write_model(const OutputDir& stage, const Mesh& mesh, bool fitted = false) {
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
    if (fitted) return write_file_atomic(stage.path("fitted.obj"), encode_obj(out_mesh, wo.mtl_name));
    return write_obj(stage.path("model.obj"), out_mesh, wo);
}

// A file of renders/: its name, the camera it is seen from and (--deform mesh) whether it shows the fitted shape.
struct Shot {
    std::string name;
    Camera camera;
    bool fitted = false;
};

// renders/: each input camera's view, then the turntable of job.turntable orbit cameras around the box.
std::vector<Shot> render_shots(const TextureJob& job, const std::vector<BakeView>& views, glm::vec3 bmin,
                               glm::vec3 bmax) {
    std::vector<Shot> shots;
    for (const BakeView& view : views) shots.push_back(Shot{"renders/view_" + view.name + ".png", view.camera, true});
    for (int i = 0; i < job.turntable; ++i) {
        const double yaw = -180.0 + (360.0 * i) / job.turntable;
        char name[64];
        std::snprintf(name, sizeof name, "renders/turntable_%02d.png", i);
        shots.push_back(Shot{name, orbit_camera(bmin, bmax, yaw, 0.0, 0.0, 30.0, job.render_size, job.render_size)});
    }
    return shots;
}

// renders/NAME.png of a camera's view of the textured mesh, on one thread (a task of write_outputs).
Status save_render(const OutputDir& stage, const Shot& shot, const Mesh& mesh, const Texture& tex, Progress* progress) {
    auto fb = render_textured(mesh, tex, shot.camera, 1);
    if (!fb) return fb.error();
    Status st = save_png(stage.path(shot.name), fb->color.view());
    if (st) progress_advance(progress);
    return st;
}

}  // namespace

Result<JobBake> bake_views(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views,
                           const ThesisBake& thesis, Progress* progress) {
    JobBake b;
    b.options = job.bake;
    b.options.threads = job.threads;
    if (job.method == ProjectionMethod::thesis) b.options.thesis = &thesis;
    if (Status s = set_gain_reference(job, views, b.options); !s) return s.error();
    if (Status s = set_face_core(job, mesh, b.options); !s) return s.error();
    BakeOptions counted = b.options;  // b.options (figures, the viewer) outlive the job's Progress
    counted.progress = progress;
    auto cache = prepare_bake(mesh, views, counted);
    if (!cache) return cache.error();
    b.cache = std::move(*cache);
    if (job.on_prepared && !job.on_prepared(PreparedBake{mesh, views, b.options, *b.cache})) {
        b.stopped = true;
        return b;
    }
    auto baked = finish_bake(*b.cache, counted);
    if (!baked) return baked.error();
    b.result = std::move(*baked);
    return b;
}

Result<Outputs> write_outputs(const TextureJob& job, OutputDir& stage, const Mesh& mesh,
                              const std::vector<BakeView>& views, const BakeResult& baked, Progress* progress,
                              const Mesh* fitted) {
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
    // another (run_tasks). model.glb embeds texture.png's bytes, so the texture's task writes both (decoding
    // the file again would cost more).
    std::vector<std::function<Status()>> tasks;
    tasks.push_back([&] {
        const std::vector<std::uint8_t> png = encode_png(baked.texture.view());
        Status t = write_file_atomic(stage.path("texture.png"), png.data(), png.size());
        if (t) t = write_glb(stage.path("model.glb"), mesh, png, job.mesh_path);  // facetex/gltf.hpp
        if (t) progress_advance(progress);
        return t;
    });
    tasks.push_back([&] {
        Status t = write_model(stage, mesh);
        if (t) progress_advance(progress);
        return t;
    });
    if (fitted)
        tasks.push_back([&] {
            Status t = write_model(stage, *fitted, true);
            if (t) progress_advance(progress);
            return t;
        });
    for (const Shot& shot : shots)
        tasks.push_back([&] {
            return save_render(stage, shot, fitted && shot.fitted ? *fitted : mesh, out.texture, progress);
        });
    if (progress) progress->begin("renders", static_cast<std::int64_t>(tasks.size()));
    if (Status s = run_tasks(tasks, job.threads); !s) return s.error();

    out.renders = Json::array();
    for (const Shot& shot : shots) out.renders.push(Json::string(shot.name));
    return out;
}

}  // namespace facetex::job_steps
