#include "config/render_names.hpp"

namespace strata {

const char* to_string(Material::Type t) {
  switch (t) {
    case Material::Type::Diffuse:
      return "diffuse";
    case Material::Type::Mirror:
      return "mirror";
    case Material::Type::Dielectric:
      return "dielectric";
  }
  return "?";
}

std::optional<Material::Type> material_type_from_string(std::string_view name) {
  for (auto t : {Material::Type::Diffuse, Material::Type::Mirror, Material::Type::Dielectric})
    if (name == to_string(t)) return t;
  return std::nullopt;
}

const std::vector<std::string>& material_type_names() {
  static const std::vector<std::string> names = {"diffuse", "mirror", "dielectric"};
  return names;
}

const char* to_string(Shape::Type t) {
  switch (t) {
    case Shape::Type::Rectangle:
      return "rectangle";
    case Shape::Type::Cube:
      return "cube";
    case Shape::Type::Sphere:
      return "sphere";
    case Shape::Type::Mesh:
      return "mesh";
  }
  return "?";
}

std::optional<Shape::Type> shape_type_from_string(std::string_view name) {
  for (auto t : {Shape::Type::Rectangle, Shape::Type::Cube, Shape::Type::Sphere, Shape::Type::Mesh})
    if (name == to_string(t)) return t;
  return std::nullopt;
}

const std::vector<std::string>& shape_type_names() {
  static const std::vector<std::string> names = {"rectangle", "cube", "sphere", "mesh"};
  return names;
}

bool renders_with(Sampler s) { return render_sampler_name(s) != nullptr; }

const char* render_sampler_name(Sampler s) {
  switch (s) {
    case Sampler::Plain:
      return "independent";
    case Sampler::Stratified:
      return "stratified";
    case Sampler::Sobol:
      return "sobol";
    case Sampler::Latin:
    case Sampler::Vegas:
      break;
  }
  return nullptr;
}

std::optional<Sampler> render_sampler_from_string(std::string_view name) {
  for (auto s : {Sampler::Plain, Sampler::Stratified, Sampler::Sobol})
    if (name == render_sampler_name(s)) return s;
  return std::nullopt;
}

const std::vector<std::string>& render_sampler_names() {
  static const std::vector<std::string> names = {"independent", "stratified", "sobol"};
  return names;
}

}  // namespace strata
