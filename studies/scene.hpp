#pragma once
// Scene files: one TOML file per study (studies/scenes/, one per paper figure) naming every
// parameter of the run. A command looks up the keys it knows; any key left over is an error
// (a mistyped key must not silently fall back to a default). Errors name the file and line.
//
//   study = "stretch"          # which command the scene is for
//   [network]   ...            # the start network (studies/network.hpp: NetworkSpec)
//   [parameters] ...           # Eq. 1 parameters, named as the command-line flags
//   [stretch] / [deflate] ...  # the study's own settings
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace erythro::studies {

class Scene {
 public:
  Scene();  // no scene: every lookup is empty
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  // Parses `path`; a syntax error throws erythro::Error "path:line:column: ...".
  static Scene read(const std::string& path);
  // The same on a file's bytes (`text`); `path` names it in messages and resolves file keys.
  static Scene parse(std::string_view text, const std::string& path);

  bool empty() const { return path_.empty(); }
  const std::string& path() const { return path_; }

  // The value at a dotted key ("stretch.force_max_pN"), if the scene has it; the key is then
  // known. A value of the wrong type throws erythro::Error naming file, line and key.
  std::optional<double> number(const std::string& key) const;
  std::optional<int64_t> integer(const std::string& key) const;
  std::optional<bool> boolean(const std::string& key) const;
  std::optional<std::string> string(const std::string& key) const;
  std::optional<std::vector<double>> numbers(const std::string& key) const;
  std::optional<std::vector<std::string>> strings(const std::string& key) const;
  // A string naming a file, resolved against the scene file's directory if relative.
  std::optional<std::string> file(const std::string& key) const;

  // Requires `study = "<name>"` (a scene for another study is an error).
  void expect_study(const std::string& name) const;
  // Throws erythro::Error for the first key no lookup has asked for: "path:line: unknown key
  // 'table.key'", with "did you mean 'table.other'?" when a key the command asked for (present
  // or not) is a close spelling. Call after every lookup of the command.
  void check_known() const;
  // "path:line" of the value at `key`, for messages about a value of the right type but out of
  // range; the path alone if the scene has no such key, `fallback` if there is no scene.
  std::string where(const std::string& key, const std::string& fallback = "") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  mutable std::set<std::string> known_;  // looked up and present
  mutable std::set<std::string> asked_;  // looked up, present or not: the command's keys
};

}  // namespace erythro::studies
