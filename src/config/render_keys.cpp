// The keys of a job of type "render": the image (width, height), its
// samples (spp, spp_per_pass, sampler, target_rel_error, min_spp), its
// paths (max_depth, rr_depth, nee), what it is compared with (reference,
// exposure), and where its scene comes from: the job's own camera,
// background, materials and shapes, or a scene file (scene = "x.toml").
#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <sstream>

#include "config/parts.hpp"
#include "config/render_names.hpp"
#include "config/scene_input.hpp"
#include "core/text.hpp"

namespace strata::cfg {
namespace {

namespace fs = std::filesystem;

std::string spp_limit_reason(std::uint64_t v) {
  return std::to_string(v) +
         " samples per pixel are more than the render kernel counts; the limit is 4294967295 "
         "(2^32 - 1)";
}

// Beyond these an image is more likely a typo than a wish: the moments of
// 2^26 pixels' three channels, in double, already take several GB.
constexpr std::int64_t kMaxSide = 16384;
constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 26;

// The render kernel counts a pixel's samples (spp, a pass's first and end,
// min_spp) in 32-bit uint: a count above this would be cut short.
constexpr std::uint64_t kMaxSpp = UINT32_MAX;

// A count of a pixel's samples from `key`, or nullopt (reported) when it is
// not one or past what the kernel counts.
std::optional<std::uint64_t> as_spp(Ctx& c, const toml::node& n, const std::string& key) {
  auto v = as_count(c, n, key);
  if (v && *v > kMaxSpp) {
    c.error(line_of(n), key, spp_limit_reason(*v));
    return std::nullopt;
  }
  return v;
}

const std::vector<std::string> kRenderKeys = {
    "name",      "type",      "width",     "height",   "spp",    "spp_per_pass",
    "sampler",   "seed",      "max_depth", "rr_depth", "nee",    "target_rel_error",
    "min_spp",   "reference", "exposure",  "scene",    "camera", "background",
    "materials", "shapes",    "time_limit"};

// A path in the config, from the config's folder.
fs::path from_config(const Ctx& c, const std::string& p) {
  fs::path path = p;
  if (path.is_relative()) path = fs::path(c.file).parent_path() / path;
  return path.lexically_normal();
}

std::optional<std::int64_t> read_integer(Ctx& c, const toml::node& n, const std::string& key) {
  if (auto i = n.as_integer()) return i->get();
  c.error(line_of(n), key, "must be an integer, got " + type_name(n));
  return std::nullopt;
}

void read_size(const JobInput& in, Job& job) {
  Render& r = job.render();
  Ctx& c = in.c;
  bool ok = true;
  for (const char* k : {"width", "height"}) {
    int& side = k[0] == 'w' ? r.width : r.height;
    const toml::node* n = in.t.get(k);
    if (!n) {
      c.error(job.line, in.key(k),
              std::string("is missing; say how many pixels the image is ") +
                  (k[0] == 'w' ? "wide" : "high"));
      ok = false;
      continue;
    }
    auto v = read_integer(c, *n, in.key(k));
    if (v && (*v < 1 || *v > kMaxSide)) {
      c.error(
          line_of(*n), in.key(k),
          "must be from 1 to " + std::to_string(kMaxSide) + " pixels, got " + std::to_string(*v));
      v.reset();
    }
    if (v)
      side = static_cast<int>(*v);
    else
      ok = false;
  }
  if (ok && r.pixels() > kMaxPixels) {
    const toml::node* n = in.t.get("width");
    c.error(line_of(*n), in.key("width"),
            std::to_string(r.width) + " x " + std::to_string(r.height) + " = " +
                std::to_string(r.pixels()) + " pixels is more than an image may have, 2^26 = " +
                std::to_string(kMaxPixels) + " (8192 x 8192); lower width or height");
  }
  if (!ok) r.width = r.height = 0;  // so that no default is drawn from them
}

// spp, spp_per_pass; --spp (or --samples) replaces spp.
void read_spp(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  if (const toml::node* n = in.t.get("spp")) {
    if (auto v = as_spp(c, *n, in.key("spp"))) job.samples = *v;
  } else if (!in.ov.samples) {
    c.error(job.line, in.key("spp"), "is missing; say how many samples to draw per pixel");
  }
  if (in.ov.samples) {
    if (*in.ov.samples > kMaxSpp) {
      const toml::node* n = in.t.get("spp");
      c.error(n ? line_of(*n) : job.line, in.key("spp"),
              "from --spp (or --samples): " + spp_limit_reason(*in.ov.samples));
      job.samples = 0;
    } else {
      job.samples = *in.ov.samples;
    }
  }
  if (const toml::node* n = in.t.get("spp_per_pass")) {
    if (auto v = as_spp(c, *n, in.key("spp_per_pass"))) {
      job.batch = *v;
      job.batch_given = true;
    }
  }
}

// max_depth, rr_depth, nee
void read_paths(const JobInput& in, Job& job) {
  Render& r = job.render();
  Ctx& c = in.c;
  if (const toml::node* n = in.t.get("max_depth")) {
    auto v = read_integer(c, *n, in.key("max_depth"));
    if (v && (*v == -1 || (*v >= 1 && *v <= INT_MAX)))
      r.max_depth = static_cast<int>(*v);
    else if (v)
      c.error(line_of(*n), in.key("max_depth"),
              "must be at least 1 (the most segments of a path: 1 sees emitters directly, 2 "
              "adds direct light), or -1 for no bound; got " +
                  std::to_string(*v));
  }
  if (const toml::node* n = in.t.get("rr_depth")) {
    auto v = read_integer(c, *n, in.key("rr_depth"));
    if (v && *v >= 1 && *v <= INT_MAX)
      r.rr_depth = static_cast<int>(*v);
    else if (v)
      c.error(line_of(*n), in.key("rr_depth"),
              "must be at least 1 (the depth from which Russian roulette may end a path), got " +
                  std::to_string(*v));
  }
  if (const toml::node* n = in.t.get("nee"))
    if (auto b = read_bool(c, *n, in.key("nee"))) r.nee = *b;
}

// A render's sampler, or the command line's in its place.
void read_sampler(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  if (auto s = in.get_string("sampler")) {
    if (auto sm = render_sampler_from_string(*s)) {
      job.sampler = *sm;
    } else {
      std::string why = "unknown sampler '" + printable(*s) + "' for a render job; expected " +
                        quoted_list(render_sampler_names());
      if (*s == "plain")
        why += " (a render calls the plain sampler \"independent\")";
      else if (const std::string hint = closest_key(*s, render_sampler_names()); !hint.empty())
        why += " (did you mean '" + hint + "'?)";
      c.error(line_of(*in.t.get("sampler")), in.key("sampler"), why);
    }
  }
  if (!in.ov.sampler) return;
  if (renders_with(*in.ov.sampler))
    job.sampler = *in.ov.sampler;
  else
    c.error(job.line, in.key("sampler"),
            std::string("--sampler ") + to_string(*in.ov.sampler) +
                " on the command line has no render kind; a render job takes plain (which it "
                "calls independent), stratified or sobol");
}

// target_rel_error, min_spp: adaptive sampling, pixel by pixel.
void read_target(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  if (const toml::node* n = in.t.get("target_rel_error")) {
    auto v = as_number(*n);
    if (!v || !(*v > 0) || !std::isfinite(*v))
      c.error(line_of(*n), in.key("target_rel_error"),
              "must be a number above 0 (each pixel's relative standard error to reach)");
    else
      job.target_rel = *v;
  }
  if (const toml::node* n = in.t.get("min_spp")) {
    if (!in.t.get("target_rel_error"))
      c.error(line_of(*n), in.key("min_spp"),
              "only matters with target_rel_error (a pixel may stop after min_spp samples once "
              "it meets the target); set target_rel_error or leave min_spp out");
    else if (auto v = as_spp(c, *n, in.key("min_spp")))
      job.render().min_spp = *v;
  }
}

// reference, exposure
void read_output(const JobInput& in, Job& job) {
  Render& r = job.render();
  Ctx& c = in.c;
  if (auto s = in.get_string("reference")) {
    const fs::path p = from_config(c, *s);
    std::error_code ec;
    if (fs::is_regular_file(p, ec))
      r.reference = p.string();
    else
      c.error(line_of(*in.t.get("reference")), in.key("reference"),
              "the reference image " + p.string() +
                  " does not exist (a relative path starts at the config's folder)");
  }
  if (const toml::node* n = in.t.get("exposure"))
    if (auto v = read_finite(c, *n, in.key("exposure"))) r.exposure = *v;
}

std::optional<std::string> file_text(const fs::path& p) {
  std::error_code ec;
  if (fs::is_directory(p, ec)) return std::nullopt;
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// scene = "x.toml": the scene's tables from that file, whose problems name
// it and its lines.
void read_scene_file(const JobInput& in, const toml::node& sn, Render& r) {
  Ctx& c = in.c;
  bool twice = false;
  for (const auto& k : scene_table_names())
    if (const toml::node* n = in.t.get(k)) {
      c.error(line_of(*n), in.key(k),
              "is given here, but the scene comes from scene = (line " +
                  std::to_string(line_of(sn)) + "); keep the one or the other");
      twice = true;
    }
  auto s = in.get_string("scene");
  if (!s || twice) return;
  const fs::path p = from_config(c, *s);
  const std::string path = p.string();
  auto text = file_text(p);
  if (!text) {
    c.error(line_of(sn), in.key("scene"),
            "cannot read the scene file " + path +
                " (does it exist? a relative path starts at the config's folder)");
    return;
  }
  Ctx sc{path, c.issues};
  toml::table root;
  if (const int line = line_of_deep_key(*text)) {
    sc.error(line, "", too_deep_key_reason());
  } else {
    try {
      root = toml::parse(*text, path);
    } catch (const toml::parse_error& e) {
      sc.error(static_cast<int>(e.source().begin.line), "", std::string(e.description()));
    }
  }
  if (sc.ok) {
    for (auto&& [k, v] : root) {
      if (std::find(scene_table_names().begin(), scene_table_names().end(), k.str()) !=
          scene_table_names().end())
        continue;
      const std::string hint = closest_key(k.str(), scene_table_names());
      sc.error(static_cast<int>(k.source().begin.line), std::string(k.str()),
               "unknown key; a scene file holds camera, background, materials and shapes" +
                   (hint.empty() ? std::string("") : " (did you mean '" + hint + "'?)"));
    }
    read_scene(SceneInput{sc, root, "", p.parent_path(), 0, ""}, r);
    r.scene_file = path;
  }
  if (!sc.ok) c.ok = false;
}

}  // namespace

const std::vector<std::string>& render_key_names() { return kRenderKeys; }

void read_render_keys(const JobInput& in, Job& job) {
  job.type = "render";
  job.kind = Render{};
  read_size(in, job);
  read_spp(in, job);
  read_paths(in, job);
  read_sampler(in, job);
  read_seed(in, job);
  read_target(in, job);
  read_output(in, job);
  if (const toml::node* sn = in.t.get("scene"))
    read_scene_file(in, *sn, job.render());
  else
    read_scene(
        SceneInput{in.c, in.t, in.where + ".", fs::path(in.c.file).parent_path(), job.line, "job."},
        job.render());
}

void resolve_render(const JobInput& in, Job& job) {
  Render& r = job.render();
  if (job.samples == 0) return;  // spp is missing or wrong, and reported
  // A pass is a unit of work, not of the numbers: a pixel's samples are the
  // same however they are split into passes.
  if (!job.batch_given && r.pixels() > 0) job.batch = default_spp_per_pass(job.samples, r.pixels());
  job.batch = std::min(job.batch, job.samples);
  if (!job.target_rel) return;
  if (const toml::node* n = in.t.get("min_spp")) {
    if (r.min_spp > job.samples)
      in.c.error(line_of(*n), in.key("min_spp"),
                 "is above spp = " + std::to_string(job.samples) +
                     (in.ov.samples ? " (from the command line)" : "") +
                     "; a pixel cannot need more samples before it may stop than it may draw");
  } else {
    r.min_spp = std::min(r.min_spp, job.samples);
  }
}

}  // namespace strata::cfg
