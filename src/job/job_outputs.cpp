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
Status set_face_core(const TextureJob& job, const Mesh& mesh, BakeOptions& bo) {
    if (job.mesh_landmarks_path.empty()) return Status::success();
    auto map = load_mesh_landmarks(job.mesh_landmarks_path);
    if (!map) return map.error();
    if (Status s = check_mesh_landmarks(*map, mesh, job.mesh_landmarks_path); !s) return s;
    auto core = face_core(mesh, *map);
    if (!core) return Error(job.mesh_landmarks_path, core.error().message);
    bo.face_core = std::move(core->in_core);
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

// renders/NAME.png of a camera's view of the textured mesh; the name appended to `renders`.
Status save_render(const OutputDir& stage, const std::string& name, const Mesh& mesh, const Texture& tex,
                   const Camera& cam, int threads, Json& renders, Progress* progress) {
    auto fb = render_textured(mesh, tex, cam, threads);
    if (!fb) return fb.error();
    Status st = save_png(stage.path(name), fb->color.view());
    if (!st) return st;
    renders.push(Json::string(name));
    progress_advance(progress);
    return Status::success();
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
                              const std::vector<BakeView>& views, const BakeResult& baked, Progress* progress) {
    Status st = stage.stage();
    for (const char* sub : {"renders", "figures"})
        if (st) st = make_directories(stage.path(sub));
    if (!st) return st.error();
    // texture.png's bytes are kept for model.glb, which embeds them (decoding the file again would cost more).
    const std::vector<std::uint8_t> png = encode_png(baked.texture.view());
    st = write_file_atomic(stage.path("texture.png"), png.data(), png.size());
    if (!st) return st.error();
    progress_advance(progress);
    st = write_model(stage, mesh);
    if (!st) return st.error();
    // model.glb: the same mesh with texture.png's bytes embedded (facetex/gltf.hpp).
    st = write_glb(stage.path("model.glb"), mesh, png, job.mesh_path);
    if (!st) return st.error();
    progress_advance(progress);

    Outputs out;
    out.texture = make_texture(baked.texture.view());
    out.renders = Json::array();
    for (const BakeView& view : views) {
        st = save_render(stage, "renders/view_" + view.name + ".png", mesh, out.texture, view.camera, job.threads,
                         out.renders, progress);
        if (!st) return st.error();
    }
    glm::vec3 bmin(1e30f), bmax(-1e30f);
    for (const auto& p : mesh.positions) {
        bmin = glm::min(bmin, p);
        bmax = glm::max(bmax, p);
    }
    out.bmin = bmin;
    out.bmax = bmax;
    for (int i = 0; i < job.turntable; ++i) {
        const double yaw = -180.0 + (360.0 * i) / job.turntable;
        Camera c = orbit_camera(bmin, bmax, yaw, 0.0, 0.0, 30.0, job.render_size, job.render_size);
        char name[64];
        std::snprintf(name, sizeof name, "renders/turntable_%02d.png", i);
        st = save_render(stage, name, mesh, out.texture, c, job.threads, out.renders, progress);
        if (!st) return st.error();
    }
    return out;
}

}  // namespace facetex::job_steps
