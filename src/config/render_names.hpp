#pragma once
// The words of a render job's config: its material and shape types and its
// samplers, for the reader, resolved() and messages.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/job.hpp"
#include "strata/render.hpp"

namespace strata {

const char* to_string(Material::Type t);
std::optional<Material::Type> material_type_from_string(std::string_view name);
const std::vector<std::string>& material_type_names();

const char* to_string(Shape::Type t);
std::optional<Shape::Type> shape_type_from_string(std::string_view name);
const std::vector<std::string>& shape_type_names();

// A render draws its pixel samples independently (Sampler::Plain, which a
// render config calls "independent": the word of Mitsuba and pbrt),
// stratified or from Sobol' points. Latin and vegas have no render kind.
bool renders_with(Sampler s);
// "independent", "stratified", "sobol"; nullptr for a sampler renders lack.
const char* render_sampler_name(Sampler s);
std::optional<Sampler> render_sampler_from_string(std::string_view name);
const std::vector<std::string>& render_sampler_names();

}  // namespace strata
