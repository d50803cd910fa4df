#include "studies/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "base/error.hpp"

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
  // Scene files are ASCII. toml++ 3.3.0 (Debian 12) classifies some non-ASCII code points where
  // whitespace may stand (e.g. U+00A7, U+FEFD) by reaching __builtin_unreachable(): undefined
  // behaviour, found by fuzz/fuzz_scene.cpp (upstream marzer/tomlplusplus issues 190 and 295,
  // fixed after 3.3.0). So such bytes are refused here, with their line and column.
  size_t line = 1, column = 1;
  for (const char c : text) {
    if (static_cast<unsigned char>(c) >= 0x80) {
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(c));
      throw Error(path + ":" + std::to_string(line) + ":" + std::to_string(column) +
                  ": a non-ASCII character (byte " + byte +
                  "): scene files are plain ASCII, comments included");
    }
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  try {
    s.impl_->table = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw Error(path + ":" + std::to_string(e.source().begin.line) + ":" +
                std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  return s;
}

namespace {

std::string location(const std::string& path, const toml::node& n) {
  return path + ":" + std::to_string(n.source().begin.line);
}

const toml::node* find(const toml::table* t, const std::string& key) {
  if (!t) return nullptr;
  return t->at_path(key).node();
}

// Levenshtein distance (insertions, deletions, substitutions), case-insensitive.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j - 1] + 1, up + 1, diagonal + (same ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The key of `candidates` closest to a mistyped `key`, if close enough to be the one meant: a
// few typos (a quarter of the length, at least 2), or the same key without its unit suffix
// ("force_max" for "force_max_pN").
std::string closest_key(const std::string& key, const std::set<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(2, key.size() / 4) + 1;
  for (const std::string& c : candidates) {
    const bool prefix =
        c.size() > key.size() && c.compare(0, key.size(), key) == 0 && c[key.size()] == '_';
    const size_t d = prefix ? 1 : edit_distance(key, c);
    if (d < best_d) best = c, best_d = d;
  }
  return best;
}

}  // namespace

// The node at `key` as `n`, or return "absent"; a key looked up is known.
#define ERYTHRO_SCENE_LOOKUP(key, var)                                \
  asked_.insert(key);                                                 \
  const toml::node* var = impl_ ? find(&impl_->table, key) : nullptr; \
  if (!var) return std::nullopt;                                      \
  known_.insert(key)

std::optional<double> Scene::number(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_number()) throw Error(location(path_, *n) + ": '" + key + "' must be a number");
  return n->value<double>();
}

std::optional<int64_t> Scene::integer(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_integer()) throw Error(location(path_, *n) + ": '" + key + "' must be an integer");
  return n->value<int64_t>();
}

std::optional<bool> Scene::boolean(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_boolean()) throw Error(location(path_, *n) + ": '" + key + "' must be true or false");
  return n->value<bool>();
}

std::optional<std::string> Scene::string(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  if (!n->is_string()) throw Error(location(path_, *n) + ": '" + key + "' must be a string");
  return n->value<std::string>();
}

std::optional<std::vector<double>> Scene::numbers(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  const toml::array* a = n->as_array();
  std::vector<double> v;
  if (a)
    for (const toml::node& e : *a) {
      if (!e.is_number())
        throw Error(location(path_, e) + ": '" + key + "' must be an array of numbers");
      v.push_back(*e.value<double>());
    }
  else
    throw Error(location(path_, *n) + ": '" + key + "' must be an array of numbers");
  return v;
}

std::optional<std::vector<std::string>> Scene::strings(const std::string& key) const {
  ERYTHRO_SCENE_LOOKUP(key, n);
  const toml::array* a = n->as_array();
  if (!a) throw Error(location(path_, *n) + ": '" + key + "' must be an array of strings");
  std::vector<std::string> v;
  for (const toml::node& e : *a) {
    if (!e.is_string())
      throw Error(location(path_, e) + ": '" + key + "' must be an array of strings");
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
    throw Error(location(path_, *find(&impl_->table, "study")) + ": this scene is for study '" +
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
          if (known_.count(key)) continue;
          const std::string close = closest_key(key, asked_);
          throw Error(location(path_, node) + ": unknown key '" + key + "'" +
                      (close.empty()
                           ? std::string(" (docs/studies.md lists the keys of each study)")
                           : "; did you mean '" + close + "'?"));
        }
      };
  walk(impl_->table, "");
}

std::string Scene::where(const std::string& key, const std::string& fallback) const {
  if (empty()) return fallback;
  const toml::node* n = find(&impl_->table, key);
  return n ? location(path_, *n) : path_;
}

}  // namespace erythro::studies
