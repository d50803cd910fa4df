// libFuzzer target: the scene reader on arbitrary bytes, then every lookup a command can make
// (each typed accessor on every key the file has, the study check, the unknown-key check).
#include <toml++/toml.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz/fuzz.hpp"
#include "studies/scene.hpp"

namespace {

// The dotted keys of every value in `t`, as commands spell them ("stretch.force_max_pN").
void keys(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, node] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = node.as_table())
      keys(*sub, key, out);
    else
      out.push_back(key);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using erythro::fuzz::expect_clean;
  using erythro::studies::Scene;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // Non-ASCII input is refused by Scene::parse itself, before toml++ 3.3.0 could reach the
  // undefined behaviour of its Unicode whitespace classification (studies/scene.cpp).
  Scene scene;
  bool parsed = false;
  expect_clean([&] {
    scene = Scene::parse(text, "fuzz/scene.toml");
    parsed = true;
  });
  if (!parsed) return 0;

  // The same bytes parsed, so toml++ must accept them again: only to list the keys.
  std::vector<std::string> all;
  keys(toml::parse(text, std::string_view("fuzz/scene.toml")), "", all);
  for (const std::string& key : all) {
    expect_clean([&] { scene.number(key); });
    expect_clean([&] { scene.integer(key); });
    expect_clean([&] { scene.boolean(key); });
    expect_clean([&] { scene.string(key); });
    expect_clean([&] { scene.numbers(key); });
    expect_clean([&] { scene.strings(key); });
    expect_clean([&] { scene.file(key); });
  }
  expect_clean([&] { scene.expect_study("stretch"); });
  expect_clean([&] { scene.check_known(); });
  return 0;
}
