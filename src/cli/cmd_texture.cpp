// facetex texture --mesh M.obj --left L --front F --right R --cameras C.json -o OUTDIR [options]
#include "cli.hpp"

#include "facetex/json.hpp"
#include "facetex/progress.hpp"
#include "facetex/texture_job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

namespace facetex::cli {
namespace {

// "left=1.1,front=1,right=0.95" (names) or "1.1,1,0.95" (view order) → one multiplier per view.
std::vector<double> parse_gains(const std::string& s, const std::vector<std::string>& names) {
    std::vector<double> g(names.size(), 1.0);
    if (s.find('=') == std::string::npos) {
        auto v = parse_double_list(s);
        if (!v || v->size() != names.size())
            throw UsageError("--gain: expected auto, none, or " + std::to_string(names.size()) + " numbers");
        g = *v;
    } else {
        std::size_t start = 0;
        while (start <= s.size()) {
            std::size_t comma = s.find(',', start);
            std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
            auto eq = item.find('=');
            if (eq == std::string::npos) throw UsageError("--gain: expected NAME=VALUE, got '" + item + "'");
            std::string name = item.substr(0, eq);
            auto val = parse_double(item.substr(eq + 1));
            if (!val) throw UsageError("--gain: bad number in '" + item + "'");
            bool found = false;
            for (std::size_t i = 0; i < names.size(); ++i)
                if (names[i] == name) {
                    g[i] = *val;
                    found = true;
                }
            if (!found) throw UsageError("--gain: unknown view '" + name + "'");
            if (comma == std::string::npos) break;
            start = comma + 1;
        }
    }
    for (double v : g)
        if (!(v > 0.0) || v > 16.0) throw UsageError("--gain: gains must be in (0, 16]");
    return g;
}

// --seam-regions "NAME=x0,y0,z0,x1,y1,z1;NAME=u0,v0,u1,v1;..." (report only: seam length inside each).
std::vector<SeamRegion> parse_seam_regions(const std::string& regs) {
    std::vector<SeamRegion> out;
    std::size_t p = 0;
    while (p < regs.size()) {
        std::size_t q = regs.find(';', p);
        if (q == std::string::npos) q = regs.size();
        const std::string item = regs.substr(p, q - p);
        p = q + 1;
        if (item.empty()) continue;
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos || eq == 0) throw UsageError("--seam-regions: expected NAME=x0,y0,z0,x1,y1,z1 or NAME=u0,v0,u1,v1, got '" + item + "'");
        SeamRegion sr;
        sr.name = item.substr(0, eq);
        // 6 numbers: a box in mesh coordinates; 4: a rectangle u0,v0,u1,v1 in texture coordinates.
        const int count = static_cast<int>(std::count(item.begin() + static_cast<std::ptrdiff_t>(eq), item.end(), ',')) + 1;
        if (count != 6 && count != 4) throw UsageError("--seam-regions: expected 6 or 4 numbers in '" + item + "'");
        double c[6] = {0, 0, 0, 0, 0, 0};
        std::size_t at = eq + 1;
        for (int k = 0; k < count; ++k) {
            std::size_t used = 0;
            try {
                c[k] = std::stod(item.substr(at), &used);
            } catch (...) {
                throw UsageError("--seam-regions: bad number in '" + item + "'");
            }
            at += used;
            if (k < count - 1) {
                if (at >= item.size() || item[at] != ',') throw UsageError("--seam-regions: expected 6 numbers in '" + item + "'");
                ++at;
            }
        }
        if (at != item.size()) throw UsageError("--seam-regions: expected 6 numbers in '" + item + "'");
        if (count == 6) {
            sr.lo = glm::dvec3(c[0], c[1], c[2]);
            sr.hi = glm::dvec3(c[3], c[4], c[5]);
        } else {
            sr.uv = true;
            sr.lo = glm::dvec3(c[0], c[1], 0.0);
            sr.hi = glm::dvec3(c[2], c[3], 0.0);
        }
        out.push_back(sr);
    }
    return out;
}

// The command line as read: the job, and what is applied to it after the options are all read.
struct TextureArgs {
    TextureJob job;
    std::optional<std::string> mattes_dir;  // --mattes DIR: DIR/NAME.png per view
    std::string gain = "auto";              // --gain auto|none|gains
    std::optional<std::string> gain_adjust, gains_file;
    bool json = false;                      // --json: print report.json
    ProgressMode progress = ProgressMode::automatic;  // --progress auto|json|none
};

// The inputs: --mesh, the photos, --mattes, --config, --landmarks, --fovy, --search-fov, --cameras, --truth,
// --truth-texture, -o, --force.
void parse_inputs(Args& args, TextureArgs& a) {
    TextureJob& job = a.job;
    job.mesh_path = args.option_or("--mesh", "");
    const char* names[3] = {"left", "front", "right"};
    for (const char* n : names) {
        auto p = args.option(std::string("--") + n);
        if (p) {
            job.view_names.push_back(n);
            job.photo_paths.push_back(*p);
        }
    }
    a.mattes_dir = args.option("--mattes");
    job.config_path = args.option_or("--config", "");
    job.landmarks_path = args.option_or("--landmarks", "");
    job.mesh_landmarks_path = args.option_or("--mesh-landmarks", "");
    job.fovy_deg = args.option_double("--fovy", 1.0, 170.0).value_or(30.0);
    job.contour_weight = args.option_double("--contour-weight", 0.0, 10.0).value_or(0.1);
    job.search_fov = args.flag("--search-fov");
    job.cameras_path = args.option_or("--cameras", "");
    job.truth_dir = args.option_or("--truth", "");
    job.truth_texture_path = args.option_or("--truth-texture", "");
    job.out_dir = args.option_or("-o", args.option_or("--output", ""));
    job.force = args.flag("--force");
    // --force also accepts implausible fitted cameras (SPEC.md §3.7), as warnings.
    job.camera_checks = job.force ? CameraChecks::warn : CameraChecks::error;
}

// The bake's options, --texture-size to --no-despill (--gain's word kept in a.gain).
void parse_bake_options(Args& args, TextureArgs& a) {
    TextureJob& job = a.job;
    job.bake.texture_size = static_cast<int>(args.option_int("--texture-size", 16, 8192).value_or(2048));
    const std::string assign = args.option_or("--assign", "weighted");
    if (assign == "weighted") job.bake.assign = ViewAssign::weighted;
    else if (assign == "best-view") job.bake.assign = ViewAssign::best_view;
    else throw UsageError("--assign: expected weighted or best-view, got '" + assign + "'");
    const std::string kernel = args.option_or("--kernel", "bicubic");
    if (kernel == "bicubic") job.bake.kernel = PhotoKernel::bicubic;
    else if (kernel == "lanczos3") job.bake.kernel = PhotoKernel::lanczos3;
    else if (kernel == "bilinear") job.bake.kernel = PhotoKernel::bilinear;
    else throw UsageError("--kernel: expected bilinear, bicubic or lanczos3, got '" + kernel + "'");
    const std::string reg = args.option_or("--register", "none");
    if (reg == "auto" || reg == "none") job.bake.registration = reg == "auto" ? ViewRegistration::automatic : ViewRegistration::none;
    else throw UsageError("--register: expected auto or none, got '" + reg + "'");
    const std::string fw = args.option_or("--footprint-weight", "off");
    if (fw == "on" || fw == "off") job.bake.footprint_weight = fw == "on";
    else throw UsageError("--footprint-weight: expected on or off, got '" + fw + "'");
    const std::string seam = args.option_or("--seam", "mrf");
    if (seam == "mrf") job.bake.seam_rule = SeamRule::mrf;
    else if (seam == "majority") job.bake.seam_rule = SeamRule::majority;
    else throw UsageError("--seam: expected mrf or majority, got '" + seam + "'");
    job.bake.mrf_data_weight = static_cast<int>(args.option_int("--seam-data-weight", 0, 1 << 24).value_or(job.bake.mrf_data_weight));
    job.bake.mrf_feature_weight = static_cast<int>(args.option_int("--seam-feature-weight", 0, 1 << 10).value_or(job.bake.mrf_feature_weight));
    job.bake.mrf_feature_floor = static_cast<int>(args.option_int("--seam-feature-floor", 0, 1 << 12).value_or(job.bake.mrf_feature_floor));
    job.bake.mrf_unseen_factor = static_cast<int>(args.option_int("--seam-unseen-factor", 0, 64).value_or(job.bake.mrf_unseen_factor));
    job.bake.seam_regions = parse_seam_regions(args.option_or("--seam-regions", ""));
    a.gain = args.option_or("--gain", "auto");
    const std::string delight = args.option_or("--delight", "auto");
    if (delight == "auto") job.bake.delight = DelightMode::automatic;
    else if (delight == "none") job.bake.delight = DelightMode::none;
    else throw UsageError("--delight: expected auto or none, got '" + delight + "'");
    job.bake.blend_levels = static_cast<int>(args.option_int("--blend-levels", 1, 16).value_or(0));
    job.turntable = static_cast<int>(args.option_int("--turntable", 0, 360).value_or(8));
    job.render_size = static_cast<int>(args.option_int("--render-size", 16, 8192).value_or(512));
    job.bake.feather_px = static_cast<int>(args.option_int("--feather", 1, 1000).value_or(job.bake.feather_px));
    job.despill = !args.flag("--no-despill");
}

// The whole command line into a TextureJob; UsageError for anything wrong in it. The modes are parsed here,
// once (texture_job.hpp).
TextureArgs parse_texture_args(Args& args, Context& ctx) {
    TextureArgs a;
    parse_inputs(args, a);
    parse_bake_options(args, a);
    const std::string method = args.option_or("--method", "pinhole");
    const std::string uv = args.option_or("--uv", "mesh");
    const std::string align = args.option_or("--align", "none");
    const std::string focal = args.option_or("--focal", "shared");
    const std::optional<std::string> deform = args.option("--deform");
    // --no-figures: the older spelling of --figures none.
    const bool no_figures = args.flag("--no-figures");
    const std::string figures = args.option_or("--figures", no_figures ? "none" : "all");
    if (no_figures && figures != "none") throw UsageError("--no-figures contradicts --figures " + figures);
    a.json = args.flag("--json") || ctx.json;
    a.gain_adjust = args.option("--gain-adjust");
    a.gains_file = args.option("--gains-file");
    const std::string progress = args.option_or("--progress", "auto");
    args.positionals(0, 0);

    TextureJob& job = a.job;
    const auto m = parse_projection_method(method);
    if (!m) throw UsageError("--method: expected pinhole or thesis");
    const auto u = parse_uv_atlas(uv);
    if (!u) throw UsageError("--uv: expected mesh, cylindrical or charts");
    job.method = *m;
    job.uv = *u;
    const auto al = parse_align_mode(align);
    if (!al) throw UsageError("--align: expected none, landmarks or silhouette");
    job.align = *al;
    const auto fo = parse_focal_mode(focal);
    if (!fo) throw UsageError("--focal: expected shared or per-view, got '" + focal + "'");
    job.focal = *fo;
    if (deform) {
        const auto dm = parse_deform_mode(*deform);
        if (!dm) throw UsageError("--deform: expected mesh, warp or none, got '" + *deform + "'");
        job.deform = *dm;
    }
    const auto pm = parse_progress_mode(progress);
    if (!pm) throw UsageError("--progress: expected " + std::string(kProgressModeWords) + ", got '" + progress + "'");
    a.progress = *pm;
    const auto fm = parse_figure_mode(figures);
    if (!fm) throw UsageError("--figures: expected none, sheet or all, got '" + figures + "'");
    job.figures = *fm;
    if (job.mesh_path.empty()) throw UsageError("missing --mesh M.obj");
    if (job.photo_paths.empty()) throw UsageError("missing photos: --left L --front F --right R");
    if (job.out_dir.empty()) throw UsageError("missing -o OUTDIR");
    if (a.gain == "auto") job.bake.gains = GainMode::automatic;
    else if (a.gain == "none") job.bake.gains = GainMode::none;
    else {
        job.bake.gains = GainMode::none;
        job.bake.manual_gains = parse_gains(a.gain, job.view_names);
    }
    if (a.gain_adjust) job.bake.manual_gains = parse_gains(*a.gain_adjust, job.view_names);
    if (a.mattes_dir)
        for (const auto& n : job.view_names) job.matte_paths.push_back(*a.mattes_dir + "/" + n + ".png");
    job.threads = ctx.threads;
    return a;
}

// --gains-file {"gains": {"left": 1.1, "front": 1, "right": 0.95}}: manual multipliers on top of the
// automatic gains (what the viewer's 's' key saves).
Status read_gains_file(const std::string& gf, TextureJob& job) {
    auto doc = load_json(gf);
    if (!doc) return doc.error();
    const Json* g = doc->find("gains");
    if (!g || !g->is_object()) return Error(gf, 1, 1, "expected {\"gains\": {\"left\": G, ...}}");
    std::vector<double> m(job.view_names.size(), 1.0);
    for (const auto& [name, val] : g->members()) {
        std::size_t i = 0;
        while (i < job.view_names.size() && job.view_names[i] != name) ++i;
        if (i == job.view_names.size()) return Error(gf, val.line, val.column, "unknown view \"" + name + "\"");
        if (!val.is_number() || !(val.as_number() > 0.0) || val.as_number() > 16.0)
            return Error(gf, val.line, val.column, "gain must be a number in (0, 16]");
        m[i] = val.as_number();
    }
    job.bake.manual_gains = m;
    // Optional "automatic": false = the viewer's 'a' key turned gain compensation off (as --gain none).
    if (const Json* a = doc->find("automatic")) {
        if (!a->is_bool()) return Error(gf, a->line, a->column, "\"automatic\" must be true or false");
        job.bake.gains = a->as_bool() ? GainMode::automatic : GainMode::none;
    }
    return Status::success();
}

// The camera checks' warnings (--force), on stderr whatever else is printed.
void print_camera_warnings(const Json& rep) {
    const Json* al = rep.find("alignment");
    const Json* ch = al ? al->find("checks") : nullptr;
    const Json* w = ch ? ch->find("warnings") : nullptr;
    if (!w || !w->is_array()) return;
    for (const Json& m : w->items())
        if (m.is_string()) std::fputs(("facetex: warning: " + m.as_string() + " (--force)\n").c_str(), err_file());
}

// --align landmarks: the focal length(s) and each view's pin residual, e.g.
// "cameras: shared focal length 1912.3 px; pin residual RMS left 4.21 px (40 pins), front 3.90 px (51 pins), ...".
std::string landmark_fit_line(const Json& rep) {
    const Json* al = rep.find("alignment");
    const Json* views = al ? al->find("views") : nullptr;
    const Json* focal = al ? al->find("focal") : nullptr;
    if (!views || !views->is_array() || !focal || !focal->is_object()) return "";
    char b[160];
    std::string s = "cameras: ";
    if (const Json* f = focal->find("focal_px"); f && f->is_number()) {
        std::snprintf(b, sizeof b, "shared focal length %.1f px; ", f->as_number());
        s += b;
    }
    s += "pin residual RMS";
    bool first = true;
    for (const Json& v : views->items()) {
        const Json* n = v.find("view");
        const Json* r = v.find("rms_px");
        const Json* c = v.find("landmarks");
        const Json* f = v.find("focal_px");
        if (!n || !r || !c || !f) continue;
        if (focal->find("focal_px"))
            std::snprintf(b, sizeof b, "%s %s %.2f px (%d pins)", first ? "" : ",", n->as_string().c_str(), r->as_number(),
                          static_cast<int>(c->as_number()));
        else
            std::snprintf(b, sizeof b, "%s %s %.2f px (%d pins, focal %.1f px)", first ? "" : ",", n->as_string().c_str(),
                          r->as_number(), static_cast<int>(c->as_number()), f->as_number());
        s += b;
        first = false;
    }
    return s + "\n";
}

// What was written (and the truth PSNRs) on stderr, or report.json on stdout with --json.
void print_result(const Context& ctx, const TextureArgs& a, const Json& rep) {
    const TextureJob& job = a.job;
    print_camera_warnings(rep);
    if (a.json) {
        out(rep.dump() + "\n");
        return;
    }
    if (ctx.quiet) return;
    std::string s =
        "wrote " + job.out_dir + "/model.obj, model.mtl, model.glb, texture.png, renders/, figures/, report.json\n";
    if (job.figures != FigureMode::none) s += "figure sheet: " + job.out_dir + "/figures/sheet.png\n";
    if (job.align == AlignMode::landmarks) s += landmark_fit_line(rep);
    if (const Json* t = rep.find("truth"); t && t->is_object()) {
        if (const Json* p = t->find("pooled_psnr_db_yaw_pm30"); p && p->is_number()) {
            char b[96];
            std::snprintf(b, sizeof b, "pooled PSNR vs truth (yaw -30..30): %.2f dB\n", p->as_number());
            s += b;
        }
        if (const Json* p = t->find("upper_bound_pooled_psnr_db_yaw_pm30"); p && p->is_number()) {
            char b[96];
            std::snprintf(b, sizeof b, "upper bound (ideal photos, same bake): %.2f dB\n", p->as_number());
            s += b;
        }
    }
    std::fputs(s.c_str(), err_file());
}

int run_texture(Args& args, Context& ctx) {
    TextureArgs a = parse_texture_args(args, ctx);
    if (a.gains_file)
        if (Status s = read_gains_file(*a.gains_file, a.job); !s) return report(s.error());
    // --quiet silences the automatic terminal line, not JSON lines asked for by name.
    ProgressRenderer shown(ctx.quiet && a.progress == ProgressMode::automatic ? ProgressMode::none : a.progress,
                           err_file(), "facetex texture");
    a.job.on_progress = shown.callback();
    OutputDirOutcome outcome;
    auto rep = run_texture_job(a.job, &outcome);
    shown.finish(static_cast<bool>(rep));
    if (!rep) return report(rep.error());
    report_output_dir(ctx, outcome, a.job.out_dir);
    print_result(ctx, a, *rep);
    return kExitOk;
}

RegisterCommand reg_texture({"texture", "texture a face mesh from left/front/right green-screen photos",
                     "usage: facetex texture --mesh M.obj --left L.png --front F.png --right R.png --cameras C.json\n"
                     "                       -o OUTDIR [options]\n\n"
                     "Writes OUTDIR/model.obj, model.mtl, model.glb (glTF 2.0, texture embedded), texture.png,\n"
                     "renders/, figures/ (sheet.png = all figures labelled) and report.json, atomically: on any\n"
                     "error OUTDIR is left as it was.\n"
                     "An existing OUTDIR is replaced only when it is empty or an earlier facetex texture output\n"
                     "(its .facetex marker lists what it wrote); anything else in such an output (notes, the\n"
                     "viewer's gains.json) is carried over. Any other directory is refused before any work.\n\n"
                     "options:\n"
                     "  --force                 replace an OUTDIR that would be refused: the old directory is\n"
                     "                          moved aside to OUTDIR.old-N (first free N), never deleted; and\n"
                     "                          accept fitted cameras that fail the checks (SPEC.md 3.7) with a\n"
                     "                          warning each (stderr, report.json alignment.checks.warnings)\n"
                     "  --focal shared|per-view --align landmarks: one focal length for all photos, bounded to a\n"
                     "                          field of view of 10..90 deg (default), or each photo its own\n"
                     "  --deform mesh|warp|none how the template meets the person in the photos: mesh fits its\n"
                     "                          vertices to the pins (default with --align landmarks; model.obj\n"
                     "                          keeps the template's shape, fitted.obj is the fitted one), warp\n"
                     "                          warps each photo onto the template, none: the rigid fit only\n"
                     "  --contour-weight W      --deform mesh: weight of the term that pulls the fitted shape's\n"
                     "                          outline onto each matte's (default 0.1; 0 = pins only)\n"
                     "  --method pinhole|thesis pinhole cameras (default) or the thesis' split + projection (3.5)\n"
                     "  --config P.json         thesis parameters (SPEC.md §3.1: degreeL, degreeR, xprp, yprp, zprp,\n"
                     "                          zvp, face_min, face_max, views {left|front|right: scale, offset});\n"
                     "                          without views the maps are fitted to --cameras\n"
                     "  --uv mesh|cylindrical|charts   the OBJ's texture coordinates (default), a cylindrical\n"
                     "                          unwrap, or the thesis' three planar charts packed in one atlas\n"
                     "  --cameras C.json        pinhole cameras (facetex camera JSON or a captures cameras.json;\n"
                     "                          views matched by name left/front/right, else by order)\n"
                     "  --mattes DIR            use DIR/left.png, front.png, right.png as mattes (skip keying)\n"
                     "  --no-despill            sample the photos as they are (default: despilled cut-outs)\n"
                     "  --texture-size N        atlas size (default 2048)\n"
                     "  --assign weighted|best-view   per-texel weights (default) or one view per triangle\n"
                     "  --kernel bicubic|lanczos3|bilinear  photo reconstruction kernel (default bicubic:\n"
                     "                          Catmull-Rom; bilinear = the renderer's sampler, before 2026-12-21)\n"
                     "  --register auto|none    sub-pixel affine registration of each view to the reference\n"
                     "                          view in their overlap before sampling (default none)\n"
                     "  --footprint-weight on|off  weight x the texel's projected area relative to the view\n"
                     "                          that sees it largest (default off)\n"
                     "  --seam mrf|majority     best-view: seam-aware MRF labelling (default; avoids colour\n"
                     "                          steps and high photo gradients: eyes, brows, lips) or the older\n"
                     "                          neighbour-majority smoothing; --seam-data-weight N (8388608),\n"
                     "                          --seam-feature-weight N (512),\n"
                     "                          --seam-feature-floor N (0), --seam-unseen-factor N (4: a view\n"
                     "                          may take a triangle it does not see at N times a weight-0 cost;\n"
                     "                          0 = never) tune the MRF\n"
                     "  --mesh-landmarks M.json the mesh's ibug68 landmark map (facetex landmark-map; maps of\n"
                     "                          the shared heads in reference/landmarks/): with the MRF, the view\n"
                     "                          that sees the face core most (brows, eyes, nose, mouth and a\n"
                     "                          margin, SPEC.md 3.6) takes all of it it sees: no seam crosses them;\n"
                     "                          with --align landmarks it resolves the pins' named points\n"
                     "  --seam-regions \"NAME=x0,y0,z0,x1,y1,z1;NAME=u0,v0,u1,v1;...\"  report the mesh seam length\n"
                     "                          inside boxes (mesh coordinates) or texture rectangles\n"
                     "  --gain auto|none|left=G,front=G,right=G   automatic gain compensation (default),\n"
                     "                          none, or manual gains only\n"
                     "  --gain-adjust left=G,... manual multipliers on top of the automatic gains\n"
                     "  --gains-file gains.json  the same from {\"gains\": {\"left\": G, \"front\": G, \"right\": G}}\n"
                     "                          (+ optional \"automatic\": false = --gain none; facetex view's 's')\n"
                     "  --delight auto|none     auto (default): divide each photo's lighting out before fusing\n"
                     "                          (per view an ambient + directional shading fitted from the\n"
                     "                          views' ratios, SPEC.md 6.17; skipped, bytes unchanged, when the\n"
                     "                          photos carry no light); none: the photos as lit\n"
                     "  --blend-levels N        multi-band levels (default from the atlas size; 1 = plain mean)\n"
                     "  --feather PX            weight ramp from matte/occlusion edges (default 8)\n"
                     "  --truth DIR             evaluate against DIR/truth_cameras.json renders (PSNR in report)\n"
                     "  --truth-texture T.png   also render the ground-truth texture: the upper bound\n"
                     "  --turntable N           novel views in renders/ (default 8), --render-size S (512)\n"
                     "  --figures all|sheet|none  every figure and the sheet (default), only figures/sheet.png,\n"
                     "                          or no figures; --no-figures = --figures none\n"
                     "  --json                  print report.json on stdout\n"
                     "  --progress auto|json|none  progress on stderr: auto (default) = one line rewritten in\n"
                     "                          place when stderr is a terminal, else nothing; json = one JSON\n"
                     "                          object per line, terminal or not (SPEC.md 6.12); none\n"
                     "  --align none|landmarks|silhouette  cameras from --cameras (default), or fitted per photo to\n"
                     "  --landmarks L.json      {\"views\": {\"left\": [{\"vertex\": ID, \"x\": X, \"y\": Y}, ...]}}\n"
                     "                          or named points {\"name\": \"ibug_31\", \"x\", \"y\"} (facetex landmarks\n"
                     "                          writes them) through --mesh-landmarks; a vertex pin overrides the\n"
                     "                          named pin it stands for (SPEC.md 3.3.1)\n"
                     "                          (>= 6 per photo; DLT + Levenberg-Marquardt; RMS in report.json)\n"
                     "  --align silhouette      no cameras: each photo's orbit camera is searched so the mesh's\n"
                     "                          silhouette matches its matte (start yaw -45/0/45 for left/front/\n"
                     "                          right); --fovy DEG gives the field of view (default 30),\n"
                     "                          --search-fov searches it too, starting there\n",
                     run_texture});

}  // namespace
}  // namespace facetex::cli
