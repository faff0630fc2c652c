// TextureJob ⇄ JSON (facetex/texture_job.hpp): the "job" member of report.json, from which `facetex view
// OUTDIR` runs the same bake again. Members are written in a fixed order; reading is strict (unknown members
// and wrong types are errors at their line:column) so a report from another version fails loudly instead of
// baking something else.
#include "facetex/texture_job.hpp"

#include "job_steps.hpp"

#include <cassert>
#include <climits>
#include <utility>
#include <unistd.h>

namespace facetex {

// ---- the job's modes: one word per value, the same in the CLI, the job record and report.json

namespace {

template <class E>
using ModeWord = std::pair<E, const char*>;

constexpr ModeWord<AlignMode> kAlignWords[] = {
    {AlignMode::none, "none"}, {AlignMode::landmarks, "landmarks"}, {AlignMode::silhouette, "silhouette"}};
constexpr ModeWord<DeformMode> kDeformWords[] = {
    {DeformMode::none, "none"}, {DeformMode::mesh, "mesh"}, {DeformMode::warp, "warp"}};
constexpr ModeWord<FocalMode> kFocalWords[] = {{FocalMode::shared, "shared"}, {FocalMode::per_view, "per-view"}};
constexpr ModeWord<CameraChecks> kCameraCheckWords[] = {{CameraChecks::error, "error"}, {CameraChecks::warn, "warn"}};
constexpr ModeWord<ProjectionMethod> kMethodWords[] = {
    {ProjectionMethod::pinhole, "pinhole"}, {ProjectionMethod::thesis, "thesis"}};
constexpr ModeWord<UvAtlas> kUvWords[] = {
    {UvAtlas::mesh, "mesh"}, {UvAtlas::cylindrical, "cylindrical"}, {UvAtlas::charts, "charts"}};
constexpr ModeWord<FigureMode> kFigureWords[] = {
    {FigureMode::none, "none"}, {FigureMode::sheet, "sheet"}, {FigureMode::all, "all"}};
// The bake's modes (texture.hpp), as the job record and report.json spell them.
constexpr ModeWord<ViewAssign> kAssignWords[] = {{ViewAssign::weighted, "weighted"}, {ViewAssign::best_view, "best-view"}};
constexpr ModeWord<GainMode> kGainWords[] = {{GainMode::automatic, "automatic"}, {GainMode::none, "none"}};
constexpr ModeWord<DelightMode> kDelightWords[] = {{DelightMode::automatic, "automatic"}, {DelightMode::none, "none"}};
constexpr ModeWord<SeamRule> kSeamWords[] = {{SeamRule::mrf, "mrf"}, {SeamRule::majority, "majority"}};
constexpr ModeWord<PhotoKernel> kKernelWords[] = {
    {PhotoKernel::bilinear, "bilinear"}, {PhotoKernel::bicubic, "bicubic"}, {PhotoKernel::lanczos3, "lanczos3"}};
constexpr ModeWord<ViewRegistration> kRegisterWords[] = {{ViewRegistration::automatic, "auto"},
                                                         {ViewRegistration::none, "none"}};

// Contract: every value of E is in the table.
template <class E, std::size_t N>
const char* word_of(const ModeWord<E> (&table)[N], E value) {
    for (const auto& [v, w] : table)
        if (v == value) return w;
    assert(false && "a mode value without its word");
    return table[0].second;
}

template <class E, std::size_t N>
std::optional<E> value_of(const ModeWord<E> (&table)[N], const std::string& word) {
    for (const auto& [v, w] : table)
        if (word == w) return v;
    return std::nullopt;
}

}  // namespace

const char* to_string(AlignMode m) { return word_of(kAlignWords, m); }
std::optional<AlignMode> parse_align_mode(const std::string& word) { return value_of(kAlignWords, word); }
const char* to_string(DeformMode m) { return word_of(kDeformWords, m); }
std::optional<DeformMode> parse_deform_mode(const std::string& word) { return value_of(kDeformWords, word); }
const char* to_string(FocalMode m) { return word_of(kFocalWords, m); }
std::optional<FocalMode> parse_focal_mode(const std::string& word) { return value_of(kFocalWords, word); }
const char* to_string(CameraChecks m) { return word_of(kCameraCheckWords, m); }
std::optional<CameraChecks> parse_camera_checks(const std::string& word) { return value_of(kCameraCheckWords, word); }
const char* to_string(ProjectionMethod m) { return word_of(kMethodWords, m); }
std::optional<ProjectionMethod> parse_projection_method(const std::string& word) { return value_of(kMethodWords, word); }
const char* to_string(UvAtlas m) { return word_of(kUvWords, m); }
std::optional<UvAtlas> parse_uv_atlas(const std::string& word) { return value_of(kUvWords, word); }
const char* to_string(FigureMode m) { return word_of(kFigureWords, m); }
std::optional<FigureMode> parse_figure_mode(const std::string& word) { return value_of(kFigureWords, word); }

namespace job_steps {

const char* assign_word(ViewAssign a) { return word_of(kAssignWords, a); }
const char* seam_rule_word(SeamRule r) { return word_of(kSeamWords, r); }
const char* kernel_word(PhotoKernel k) { return word_of(kKernelWords, k); }
std::optional<PhotoKernel> parse_kernel(const std::string& s) { return value_of(kKernelWords, s); }
const char* registration_word(ViewRegistration r) { return word_of(kRegisterWords, r); }
std::optional<ViewRegistration> parse_registration(const std::string& s) { return value_of(kRegisterWords, s); }
const char* gain_mode_word(GainMode g) { return word_of(kGainWords, g); }
const char* delight_mode_word(DelightMode m) { return word_of(kDelightWords, m); }

}  // namespace job_steps

namespace {

std::string absolute(const std::string& p) {
    if (p.empty() || p[0] == '/') return p;
    char buf[PATH_MAX];
    if (!::getcwd(buf, sizeof buf)) return p;
    return std::string(buf) + "/" + p;
}

Json strings(const std::vector<std::string>& v, bool paths) {
    Json a = Json::array();
    for (const auto& s : v) a.push(Json::string(paths ? absolute(s) : s));
    return a;
}

}  // namespace

Json texture_job_to_json(const TextureJob& job) {
    Json j = Json::object();
    j.set("mesh", Json::string(absolute(job.mesh_path)));
    j.set("views", strings(job.view_names, false));
    j.set("photos", strings(job.photo_paths, true));
    j.set("mattes", strings(job.matte_paths, true));
    j.set("cameras", Json::string(absolute(job.cameras_path)));
    j.set("align", Json::string(to_string(job.align)));
    j.set("focal", Json::string(to_string(job.focal)));
    if (job.deform) j.set("deform", Json::string(to_string(*job.deform)));  // absent: the default
    j.set("camera_checks", Json::string(to_string(job.camera_checks)));
    j.set("fovy_deg", Json::number(job.fovy_deg));
    j.set("search_fov", Json::boolean(job.search_fov));
    j.set("landmarks", Json::string(absolute(job.landmarks_path)));
    j.set("mesh_landmarks", Json::string(absolute(job.mesh_landmarks_path)));
    j.set("truth", Json::string(absolute(job.truth_dir)));
    j.set("truth_texture", Json::string(absolute(job.truth_texture_path)));
    j.set("method", Json::string(to_string(job.method)));
    j.set("config", Json::string(absolute(job.config_path)));
    j.set("uv", Json::string(to_string(job.uv)));
    j.set("gain_reference", Json::string(job.gain_reference));
    j.set("despill", Json::boolean(job.despill));
    j.set("turntable", Json::number(job.turntable));
    j.set("render_size", Json::number(job.render_size));
    j.set("figures", Json::string(to_string(job.figures)));
    const BakeOptions& b = job.bake;
    Json o = Json::object();
    o.set("texture_size", Json::number(b.texture_size));
    o.set("assign", Json::string(job_steps::assign_word(b.assign)));
    o.set("kernel", Json::string(job_steps::kernel_word(b.kernel)));
    o.set("registration", Json::string(job_steps::registration_word(b.registration)));
    o.set("footprint_weight", Json::boolean(b.footprint_weight));
    o.set("grazing_cos", Json::number(b.grazing_cos));
    o.set("cos_power", Json::number(b.cos_power));
    o.set("feather_px", Json::number(b.feather_px));
    o.set("matte_min", Json::number(b.matte_min));
    o.set("depth_tolerance", Json::number(b.depth_tolerance));
    o.set("gains", Json::string(job_steps::gain_mode_word(b.gains)));
    o.set("reference_view", Json::number(b.reference_view));
    Json mg = Json::array();
    for (double g : b.manual_gains) mg.push(Json::number(g));
    o.set("manual_gains", mg);
    o.set("blend_levels", Json::number(b.blend_levels));
    o.set("seam_rule", Json::string(job_steps::seam_rule_word(b.seam_rule)));
    o.set("smoothing_passes", Json::number(b.smoothing_passes));
    o.set("mrf_cycles", Json::number(b.mrf_cycles));
    o.set("mrf_data_weight", Json::number(b.mrf_data_weight));
    o.set("mrf_feature_weight", Json::number(b.mrf_feature_weight));
    o.set("mrf_feature_floor", Json::number(b.mrf_feature_floor));
    o.set("mrf_unseen_factor", Json::number(b.mrf_unseen_factor));
    Json regs = Json::array();
    for (const SeamRegion& sr : b.seam_regions) {
        Json rj = Json::object();
        rj.set("name", Json::string(sr.name));
        Json lo = Json::array(), hi = Json::array();
        for (int k = 0; k < 3; ++k) {
            lo.push(Json::number(sr.lo[k]));
            hi.push(Json::number(sr.hi[k]));
        }
        rj.set("lo", lo);
        rj.set("hi", hi);
        rj.set("uv", Json::boolean(sr.uv));
        regs.push(rj);
    }
    o.set("seam_regions", regs);
    o.set("gutter_px", Json::number(b.gutter_px));
    o.set("delight", Json::string(job_steps::delight_mode_word(b.delight)));
    j.set("bake", o);
    return j;
}

namespace {

struct Reader {
    const std::string& file;
    Error err;
    bool ok = true;

    bool fail(const Json& at, const std::string& msg) {
        if (ok) err = Error(file, at.line, at.column, msg);
        ok = false;
        return false;
    }
    bool str(const Json& v, const std::string& name, std::string& out) {
        if (!v.is_string()) return fail(v, "\"" + name + "\" must be a string");
        out = v.as_string();
        return true;
    }
    bool boolean(const Json& v, const std::string& name, bool& out) {
        if (!v.is_bool()) return fail(v, "\"" + name + "\" must be true or false");
        out = v.as_bool();
        return true;
    }
    bool integer(const Json& v, const std::string& name, int lo, int hi, int& out) {
        if (!v.is_number() || !(v.as_number() >= lo) || !(v.as_number() <= hi) ||
            static_cast<double>(static_cast<int>(v.as_number())) != v.as_number())
            return fail(v, "\"" + name + "\" must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
        out = static_cast<int>(v.as_number());
        return true;
    }
    bool number(const Json& v, const std::string& name, double& out) {
        if (!v.is_number()) return fail(v, "\"" + name + "\" must be a number");
        out = v.as_number();
        return true;
    }
    bool list(const Json& v, const std::string& name, std::vector<std::string>& out) {
        if (!v.is_array()) return fail(v, "\"" + name + "\" must be an array of strings");
        out.clear();
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (!v[i].is_string()) return fail(v[i], "\"" + name + "\" must be an array of strings");
            out.push_back(v[i].as_string());
        }
        return true;
    }
    // A mode word: `parse` gives its value; any other word fails with "NAME must be EXPECTED".
    template <class E>
    bool mode(const Json& v, const std::string& name, std::optional<E> (*parse)(const std::string&),
              const std::string& expected, E& out) {
        std::string s;
        if (!str(v, name, s)) return false;
        const std::optional<E> m = parse(s);
        if (!m) return fail(v, "\"" + name + "\" must be " + expected);
        out = *m;
        return true;
    }
};

std::optional<ViewAssign> parse_assign(const std::string& s) { return value_of(kAssignWords, s); }
std::optional<GainMode> parse_gains(const std::string& s) { return value_of(kGainWords, s); }
std::optional<DelightMode> parse_delight(const std::string& s) { return value_of(kDelightWords, s); }
std::optional<SeamRule> parse_seam_rule(const std::string& s) { return value_of(kSeamWords, s); }

// "seam_regions": [{"name": S, "lo": [x, y, z], "hi": [x, y, z], "uv": B}, ...] into b.seam_regions.
void read_seam_regions(Reader& r, const Json& bv, std::vector<SeamRegion>& out) {
    if (!bv.is_array()) r.fail(bv, "\"seam_regions\" must be an array");
    out.clear();
    for (std::size_t i = 0; r.ok && i < bv.size(); ++i) {
        const Json& rj = bv[i];
        SeamRegion sr;
        const Json* nm = rj.is_object() ? rj.find("name") : nullptr;
        const Json* lo = rj.is_object() ? rj.find("lo") : nullptr;
        const Json* hi = rj.is_object() ? rj.find("hi") : nullptr;
        if (!nm || !lo || !hi || !lo->is_array() || !hi->is_array() || lo->size() != 3 || hi->size() != 3) {
            r.fail(rj, "a seam region is {\"name\": S, \"lo\": [x, y, z], \"hi\": [x, y, z]}");
            break;
        }
        r.str(*nm, "name", sr.name);
        for (std::size_t c = 0; r.ok && c < 3; ++c) {
            r.number((*lo)[c], "lo", sr.lo[static_cast<int>(c)]);
            r.number((*hi)[c], "hi", sr.hi[static_cast<int>(c)]);
        }
        if (const Json* uvj = rj.find("uv")) r.boolean(*uvj, "uv", sr.uv);
        out.push_back(sr);
    }
}

// The "bake" member into b, stopping at the first error (r.ok false).
void read_bake_options(Reader& r, const Json& v, BakeOptions& b) {
    if (!v.is_object()) {
        r.fail(v, "\"bake\" must be an object");
        return;
    }
    for (const auto& [bk, bv] : v.members()) {
        if (bk == "texture_size") r.integer(bv, bk, 16, 8192, b.texture_size);
        else if (bk == "assign") r.mode(bv, bk, parse_assign, "\"weighted\" or \"best-view\"", b.assign);
        else if (bk == "kernel")
            r.mode(bv, bk, job_steps::parse_kernel, "\"bilinear\", \"bicubic\" or \"lanczos3\"", b.kernel);
        else if (bk == "registration") r.mode(bv, bk, job_steps::parse_registration, "\"auto\" or \"none\"", b.registration);
        else if (bk == "footprint_weight") r.boolean(bv, bk, b.footprint_weight);
        else if (bk == "grazing_cos") r.number(bv, bk, b.grazing_cos);
        else if (bk == "cos_power") r.integer(bv, bk, 0, 64, b.cos_power);
        else if (bk == "feather_px") r.integer(bv, bk, 0, 1000, b.feather_px);
        else if (bk == "matte_min") r.integer(bv, bk, 0, 255, b.matte_min);
        else if (bk == "depth_tolerance") r.number(bv, bk, b.depth_tolerance);
        else if (bk == "gains") r.mode(bv, bk, parse_gains, "\"automatic\" or \"none\"", b.gains);
        else if (bk == "reference_view") r.integer(bv, bk, -1, 1 << 20, b.reference_view);
        else if (bk == "manual_gains") {
            if (!bv.is_array()) r.fail(bv, "\"manual_gains\" must be an array of numbers");
            b.manual_gains.clear();
            for (std::size_t i = 0; r.ok && i < bv.size(); ++i) {
                double g = 0.0;
                if (r.number(bv[i], bk, g)) b.manual_gains.push_back(g);
            }
        } else if (bk == "blend_levels") r.integer(bv, bk, 0, 16, b.blend_levels);
        else if (bk == "smoothing_passes") r.integer(bv, bk, 0, 1000, b.smoothing_passes);
        else if (bk == "seam_rule") r.mode(bv, bk, parse_seam_rule, "\"mrf\" or \"majority\"", b.seam_rule);
        else if (bk == "mrf_cycles") r.integer(bv, bk, 0, 1000, b.mrf_cycles);
        else if (bk == "mrf_data_weight") r.integer(bv, bk, 0, 1 << 24, b.mrf_data_weight);
        else if (bk == "mrf_feature_weight") r.integer(bv, bk, 0, 1 << 10, b.mrf_feature_weight);
        else if (bk == "mrf_feature_floor") r.integer(bv, bk, 0, 1 << 12, b.mrf_feature_floor);
        else if (bk == "mrf_unseen_factor") r.integer(bv, bk, 0, 64, b.mrf_unseen_factor);
        else if (bk == "seam_regions") read_seam_regions(r, bv, b.seam_regions);
        else if (bk == "gutter_px") r.integer(bv, bk, 0, 1000, b.gutter_px);
        else if (bk == "delight") r.mode(bv, bk, parse_delight, "\"automatic\" or \"none\"", b.delight);
        else r.fail(bv, "unknown bake option \"" + bk + "\"");
        if (!r.ok) break;
    }
}

}  // namespace

Result<TextureJob> texture_job_from_json(const Json& doc, const std::string& file) {
    if (!doc.is_object()) return Error(file, doc.line, doc.column, "expected a job object");
    TextureJob job;
    Reader r{file, Error(), true};
    for (const auto& [k, v] : doc.members()) {
        if (k == "mesh") r.str(v, k, job.mesh_path);
        else if (k == "views") r.list(v, k, job.view_names);
        else if (k == "photos") r.list(v, k, job.photo_paths);
        else if (k == "mattes") r.list(v, k, job.matte_paths);
        else if (k == "cameras") r.str(v, k, job.cameras_path);
        else if (k == "align") r.mode(v, k, parse_align_mode, "\"none\", \"landmarks\" or \"silhouette\"", job.align);
        else if (k == "focal") r.mode(v, k, parse_focal_mode, "\"shared\" or \"per-view\"", job.focal);
        else if (k == "deform") {
            DeformMode d = DeformMode::none;
            if (r.mode(v, k, parse_deform_mode, "\"mesh\", \"warp\" or \"none\"", d)) job.deform = d;
        }
        else if (k == "camera_checks") r.mode(v, k, parse_camera_checks, "\"error\" or \"warn\"", job.camera_checks);
        else if (k == "fovy_deg") {
            // The CLI's --fovy range: the silhouette fit divides by tan(fovy/2).
            if (r.number(v, k, job.fovy_deg) && !(job.fovy_deg >= 1.0 && job.fovy_deg <= 170.0))
                r.fail(v, "\"fovy_deg\" must be a number in 1..170");
        }
        else if (k == "search_fov") r.boolean(v, k, job.search_fov);
        else if (k == "landmarks") r.str(v, k, job.landmarks_path);
        else if (k == "mesh_landmarks") r.str(v, k, job.mesh_landmarks_path);
        else if (k == "truth") r.str(v, k, job.truth_dir);
        else if (k == "truth_texture") r.str(v, k, job.truth_texture_path);
        else if (k == "method") r.mode(v, k, parse_projection_method, "\"pinhole\" or \"thesis\"", job.method);
        else if (k == "config") r.str(v, k, job.config_path);
        else if (k == "uv") r.mode(v, k, parse_uv_atlas, "\"mesh\", \"cylindrical\" or \"charts\"", job.uv);
        else if (k == "gain_reference") r.str(v, k, job.gain_reference);
        else if (k == "despill") r.boolean(v, k, job.despill);
        else if (k == "turntable") r.integer(v, k, 0, 360, job.turntable);
        else if (k == "render_size") r.integer(v, k, 16, 8192, job.render_size);
        else if (k == "figures") {
            // A record written before the figure modes existed says true (all) or false (none).
            if (v.is_bool()) job.figures = v.as_bool() ? FigureMode::all : FigureMode::none;
            else r.mode(v, k, parse_figure_mode, "\"none\", \"sheet\" or \"all\"", job.figures);
        }
        else if (k == "bake") read_bake_options(r, v, job.bake);
        else r.fail(v, "unknown job member \"" + k + "\"");
        if (!r.ok) break;
    }
    if (!r.ok) return r.err;
    if (job.mesh_path.empty() || job.photo_paths.empty() || job.view_names.size() != job.photo_paths.size())
        return Error(file, doc.line, doc.column, "job needs \"mesh\" and one \"photos\" entry per \"views\" name");
    return job;
}

}  // namespace facetex
