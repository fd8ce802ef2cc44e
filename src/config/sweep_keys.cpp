// [job.sweep]: samples = [1e3, 1e4] or "1e3:1e8:x10", samplers = ["plain", ...].
#include "config/parts.hpp"
#include "core/counts.hpp"

namespace strata::cfg {
namespace {

const std::vector<std::string> kSweepKeys = {"samples", "samplers"};

void read_sweep_samples(Ctx& c, const toml::node& s, const std::string& key, Job& job) {
  std::string why;
  if (auto text = s.as_string()) {
    if (auto list = parse_count_list(text->get(), &why))
      job.sweep_samples = *list;
    else
      c.error(line_of(s), key, why);
  } else if (auto a = s.as_array()) {
    std::vector<std::uint64_t> list;
    for (std::size_t i = 0; i < a->size(); ++i)
      if (auto v = as_count(c, *a->get(i), key + "[" + std::to_string(i) + "]")) list.push_back(*v);
    if (list.size() == a->size() && normalize_count_list(list, &why))
      job.sweep_samples = list;
    else if (list.size() == a->size())
      c.error(line_of(s), key, why);
  } else {
    c.error(
        line_of(s), key,
        "must be an array of counts or a range string like \"1e3:1e8:x10\", got " + type_name(s));
  }
}

void read_sweep_samplers(Ctx& c, const toml::node& s, const std::string& key, Job& job) {
  const toml::array* a = s.as_array();
  if (!a) {
    c.error(line_of(s), key, "must be an array of sampler names");
    return;
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    auto name = a->get(i)->as_string();
    auto sm = name ? sampler_from_string(name->get()) : std::nullopt;
    if (sm)
      job.sweep_samplers.push_back(*sm);
    else
      c.error(line_of(*a->get(i)), k, "must be one of " + quoted_list(sampler_names()));
  }
}

}  // namespace

void read_sweep_keys(Ctx& c, const toml::node* n, const std::string& key, Job& job) {
  if (!n) return;
  const toml::table* t = n->as_table();
  if (!t) {
    c.error(line_of(*n), key, "must be a table, e.g. sweep = { samples = \"1e3:1e8:x10\" }");
    return;
  }
  unknown_keys(c, *t, kSweepKeys, key);
  if (const toml::node* s = t->get("samples"))
    read_sweep_samples(c, *s, key + ".samples", job);
  else
    c.error(line_of(*n), key + ".samples", "is missing; say which sample counts to sweep over");
  if (const toml::node* s = t->get("samplers")) read_sweep_samplers(c, *s, key + ".samplers", job);
}

}  // namespace strata::cfg
