#include "config/render_resolved.hpp"

#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "config/render_names.hpp"
#include "core/hash.hpp"
#include "scene/mesh.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

Vec3 vec3(const nlohmann::json& j) { return j.get<Vec3>(); }

nlohmann::json material_json(const Material& m) {
  return {{"name", m.name},
          {"type", to_string(m.type)},
          {"reflectance", m.reflectance},
          {"ior", m.ior},
          {"two_sided", m.two_sided}};
}

Material material_from(const nlohmann::json& j) {
  Material m;
  m.name = j.at("name").get<std::string>();
  const auto type = j.at("type").get<std::string>();
  auto t = material_type_from_string(type);
  if (!t) throw std::runtime_error("unknown material type '" + type + "'");
  m.type = *t;
  m.reflectance = vec3(j.at("reflectance"));
  m.ior = j.at("ior").get<double>();
  m.two_sided = j.at("two_sided").get<bool>();
  return m;
}

nlohmann::json shape_json(const Shape& s, const std::vector<Material>& materials) {
  nlohmann::json j = {{"type", to_string(s.type)},
                      {"material", materials.at(static_cast<std::size_t>(s.material)).name},
                      {"emission", s.emission},
                      {"transform", s.transform.m},
                      {"flip_normals", s.flip_normals}};
  if (s.type == Shape::Type::Sphere) {
    j["center"] = s.center;
    j["radius"] = s.radius;
  }
  if (s.type == Shape::Type::Mesh) {
    j["file"] = s.file;
    j["file_hash"] = s.file_hash;
  }
  return j;
}

std::string bytes_hash(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return hex64(fnv1a64(ss.str()));
}

Shape shape_from(const nlohmann::json& j, const std::vector<Material>& materials) {
  Shape s;
  const auto type = j.at("type").get<std::string>();
  auto t = shape_type_from_string(type);
  if (!t) throw std::runtime_error("unknown shape type '" + type + "'");
  s.type = *t;
  const auto material = j.at("material").get<std::string>();
  s.material = -1;
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == material) s.material = static_cast<int>(i);
  if (s.material < 0) throw std::runtime_error("a shape names no material '" + material + "'");
  s.emission = vec3(j.at("emission"));
  s.transform.m = j.at("transform").get<std::array<double, 12>>();
  s.flip_normals = j.at("flip_normals").get<bool>();
  if (s.type == Shape::Type::Sphere) {
    s.center = vec3(j.at("center"));
    s.radius = j.at("radius").get<double>();
  }
  if (s.type == Shape::Type::Mesh) {
    s.file = j.at("file").get<std::string>();
    s.file_hash = j.at("file_hash").get<std::string>();
    try {
      s.mesh = std::make_shared<const Mesh>(read_obj(s.file));
    } catch (const MeshError& e) {
      throw std::runtime_error("cannot read the mesh " + s.file +
                               (e.line ? ":" + std::to_string(e.line) : "") + ": " + e.what());
    }
    if (const std::string now = bytes_hash(s.file); now != s.file_hash)
      throw std::runtime_error("the mesh " + s.file + " has changed since the job ran (hash " +
                               s.file_hash + ", now " + now + ")");
  }
  return s;
}

}  // namespace

nlohmann::json render_resolved(const Job& job) {
  const Render& r = job.render();
  nlohmann::json materials = nlohmann::json::array(), shapes = nlohmann::json::array();
  for (const Material& m : r.materials) materials.push_back(material_json(m));
  for (const Shape& s : r.shapes) shapes.push_back(shape_json(s, r.materials));
  nlohmann::json j = {
      {"name", job.name},
      {"type", job.type},
      {"width", r.width},
      {"height", r.height},
      {"spp", job.samples},
      {"seed", job.seed},
      {"sampler", render_sampler_name(job.sampler) ? render_sampler_name(job.sampler)
                                                   : to_string(job.sampler)},
      {"max_depth", r.max_depth},
      {"rr_depth", r.rr_depth},
      {"nee", r.nee},
      {"camera",
       {{"origin", r.camera.origin},
        {"target", r.camera.target},
        {"up", r.camera.up},
        {"fov", r.camera.fov}}},
      {"background", r.background},
      {"materials", materials},
      {"shapes", shapes}};
  // The floor of samples matters only to a pixel that may stop early.
  if (job.target_rel) {
    j["target_rel_error"] = *job.target_rel;
    j["min_spp"] = r.min_spp;
  }
  return j;
}

Job render_from_resolved(const nlohmann::json& j) {
  Job job;
  job.name = j.at("name").get<std::string>();
  job.type = "render";
  job.kind = Render{};
  Render& r = job.render();
  r.width = j.at("width").get<int>();
  r.height = j.at("height").get<int>();
  job.samples = j.at("spp").get<std::uint64_t>();
  job.seed = j.at("seed").get<std::uint64_t>();
  const auto sampler = j.at("sampler").get<std::string>();
  auto s = render_sampler_from_string(sampler);
  if (!s) throw std::runtime_error("unknown render sampler '" + sampler + "'");
  job.sampler = *s;
  r.max_depth = j.at("max_depth").get<int>();
  r.rr_depth = j.at("rr_depth").get<int>();
  r.nee = j.at("nee").get<bool>();
  const auto& cam = j.at("camera");
  r.camera.origin = vec3(cam.at("origin"));
  r.camera.target = vec3(cam.at("target"));
  r.camera.up = vec3(cam.at("up"));
  r.camera.fov = cam.at("fov").get<double>();
  r.background = vec3(j.at("background"));
  for (const auto& m : j.at("materials")) r.materials.push_back(material_from(m));
  for (const auto& sh : j.at("shapes")) r.shapes.push_back(shape_from(sh, r.materials));
  if (j.contains("target_rel_error")) {
    job.target_rel = j.at("target_rel_error").get<double>();
    r.min_spp = j.at("min_spp").get<std::uint64_t>();
  }
  if (r.width < 1 || r.height < 1 || job.samples < 1)
    throw std::runtime_error("width, height and spp must be >= 1");
  // The pass size changes no pixel, so the description leaves it out.
  job.batch = default_spp_per_pass(job.samples, r.pixels());
  return job;
}

}  // namespace strata
