#include "studies/scene.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "mesh/error.hpp"

namespace erythro::studies {

struct Scene::Impl {
  toml::table table;
};

Scene::Scene() = default;
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

Scene Scene::read(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();  // sets failbit on `text` for an empty file: an empty scene, not an error
  if (in.bad()) throw Error(path + ": cannot read the scene file");
  return parse(std::move(text).str(), path);
}

Scene Scene::parse(std::string_view text, const std::string& path) {
  Scene s;
  s.impl_ = std::make_unique<Impl>();
  s.path_ = path;
  try {
    s.impl_->table = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw Error(path + ":" + std::to_string(e.source().begin.line) + ":" +
                std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  return s;
}

namespace {

std::string where(const std::string& path, const toml::node& n) {
  return path + ":" + std::to_string(n.source().begin.line);
}

const toml::node* find(const toml::table* t, const std::string& key) {
  if (!t) return nullptr;
  return t->at_path(key).node();
}

}  // namespace

// The node at `key` as `n`, or return "absent"; a key looked up is known.
#define ERYTHRO_SCENE_LOOKUP(key, var)                                \
  const toml::node* var = impl_ ? find(&impl_->table, key) : nullptr; \
  if (!var) return std::nullopt;                                      \
  known_.insert(key)

std::optional<double> Scene::number(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_number()) throw Error(where(path_, *n) + ": '" + key + "' must be a number");
  return n->value<double>();
}

std::optional<int64_t> Scene::integer(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_integer()) throw Error(where(path_, *n) + ": '" + key + "' must be an integer");
  return n->value<int64_t>();
}

std::optional<bool> Scene::boolean(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_boolean()) throw Error(where(path_, *n) + ": '" + key + "' must be true or false");
  return n->value<bool>();
}

std::optional<std::string> Scene::string(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_string()) throw Error(where(path_, *n) + ": '" + key + "' must be a string");
  return n->value<std::string>();
}

std::optional<std::vector<double>> Scene::numbers(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  const toml::array* a = n->as_array();
  std::vector<double> v;
  if (a)
    for (const toml::node& e : *a) {
      if (!e.is_number())
        throw Error(where(path_, e) + ": '" + key + "' must be an array of numbers");
      v.push_back(*e.value<double>());
    }
  else
    throw Error(where(path_, *n) + ": '" + key + "' must be an array of numbers");
  return v;
}

std::optional<std::vector<std::string>> Scene::strings(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  const toml::array* a = n->as_array();
  if (!a) throw Error(where(path_, *n) + ": '" + key + "' must be an array of strings");
  std::vector<std::string> v;
  for (const toml::node& e : *a) {
    if (!e.is_string())
      throw Error(where(path_, e) + ": '" + key + "' must be an array of strings");
    v.push_back(*e.value<std::string>());
  }
  return v;
}

#undef ERYTHRO_SCENE_LOOKUP

std::optional<std::string> Scene::file(const std::string& key) const {
  std::optional<std::string> s = string(key);
  if (!s) return s;
  const std::filesystem::path p(*s);
  if (p.is_absolute()) return s;
  return (std::filesystem::path(path_).parent_path() / p).lexically_normal().string();
}

void Scene::expect_study(const std::string& name) const {
  if (empty()) return;
  const std::optional<std::string> study = string("study");
  if (!study) throw Error(path_ + ": the scene names no study (add study = \"" + name + "\")");
  if (*study != name)
    throw Error(where(path_, *find(&impl_->table, "study")) + ": this scene is for study '" +
                *study + "', not '" + name + "'");
}

void Scene::check_known() const {
  if (empty()) return;
  // Depth-first over the tables, in file order; arrays are values, not tables.
  std::function<void(const toml::table&, const std::string&)> walk =
      [&](const toml::table& t, const std::string& prefix) {
        for (const auto& [k, node] : t) {
          const std::string key =
              prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
          if (const toml::table* sub = node.as_table()) {
            walk(*sub, key);
            continue;
          }
          if (!known_.count(key))
            throw Error(where(path_, node) + ": unknown key '" + key +
                        "' (docs/studies.md lists the keys of each study)");
        }
      };
  walk(impl_->table, "");
}

}  // namespace erythro::studies
