#pragma once
// A study's settings as one declarative table: each entry a member of the study's settings
// struct with its scene key, flag, unit, range and help. The table drives the scene reader
// (read_settings), the program's flags (app/settings_flags.hpp), the --dry-run JSON and the
// checkpoint fingerprint (settings_json), the Python keywords, and the key tables of docs/cli.md
// (settings_markdown, checked by a test). A new setting is one entry.
//
// Scene tables: a study's keys live in its own table ([stretch] force_max_pN: key
// "force_max_pN", read with study "stretch"). A study whose keys span several tables (generate:
// [start], [liquid], [surface], [schedule], [statistics]) names each key's table in the key
// itself, "start.from", and is read with study "" (an undotted key is then a top-level one,
// generate's `name`). A dotted key is read as written, nests in settings_json ({"start":
// {"from": ...}}), and is the Python keyword start_from (keyword()).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "base/error.hpp"
#include "base/format.hpp"
#include "studies/scene.hpp"

namespace erythro::studies {

// A table is written with designated initializers, naming only what an entry sets; the others
// take their defaults. (GCC 12 warns of them as missing, and crashes on a default member
// initializer for `choices`: ERYTHRO_SETTINGS_TABLE(...) silences the warning.)
#define ERYTHRO_SETTINGS_TABLE(...)                                      \
  _Pragma("GCC diagnostic push")                                         \
      _Pragma("GCC diagnostic ignored \"-Wmissing-field-initializers\"") \
          __VA_ARGS__ _Pragma("GCC diagnostic pop")

template <class S>
struct Setting {
  using Member =
      std::variant<double S::*, int S::*, int64_t S::*, uint64_t S::*, bool S::*, std::string S::*,
                   std::vector<double> S::*, std::vector<std::string> S::*>;
  const char* key;             // in the study's scene table: [stretch] force_max_pN
  const char* flag = nullptr;  // --force-max; none: a scene key (and Python keyword) only
  Member member;
  const char* unit = "";  // "" for none
  const char* help;
  // Numbers (each element of a list): lo < v (lo_open) or lo <= v, and v < hi (hi_open) or
  // v <= hi.
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_open = false;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = false;              // v < hi
  std::vector<std::string> choices;  // names (each element of a list)
  bool is_file = false;              // a path; in a scene, relative to the scene file
  bool infinite_ok = false;          // +inf is a value (a limit that is off)
  bool fingerprint = true;           // determines the study's result (checkpoints compare it)
  // Set: the setting may be left unset (its value unset_value<T>(), NaN or -1), and this says
  // what the study takes then, e.g. "T0" (the thermostat's temperature); --help and docs show it.
  const char* unset = nullptr;
  // Whether the setting enters the result for these settings (a key of one surface shape only):
  // settings_json leaves it out otherwise, so that a key without effect changes no fingerprint.
  // None: always.
  bool (*applies)(const S&) = nullptr;
};

// The value of an unset number: NaN, or -1 for an integer (a count or step number, never < 0).
template <class T>
constexpr T unset_value() {
  if constexpr (std::is_floating_point_v<T>)
    return std::numeric_limits<T>::quiet_NaN();
  else
    return T(-1);
}
template <class T>
bool is_unset(T v) {
  if constexpr (std::is_floating_point_v<T>)
    return std::isnan(v);
  else if constexpr (std::is_signed_v<T>)
    return v == unset_value<T>();
  else
    return false;
}

// The scene key of an entry: `key` itself when it names its table (a dot) or the study has
// none (`study` empty), else "study.key".
template <class S>
std::string scene_key(const Setting<S>& e, const std::string& study) {
  const std::string key = e.key;
  return study.empty() || key.find('.') != std::string::npos ? key : study + "." + key;
}

// The Python keyword of an entry: its key, "_" for the table's dot (start.from: start_from).
template <class S>
std::string keyword(const Setting<S>& e) {
  std::string k = e.key;
  std::replace(k.begin(), k.end(), '.', '_');
  return k;
}

namespace detail {
// "a, b or c" (`last` " or "), or "a, b, c" (`last` ", ").
inline std::string joined(const std::vector<std::string>& names, const char* last) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? last : ", ") + names[i];
  return s;
}
template <class S>
std::string range_text(const Setting<S>& s) {
  const bool lo = std::isfinite(s.lo), hi = std::isfinite(s.hi);
  if (lo && hi)
    return std::string("in ") + (s.lo_open ? "(" : "[") + format_number(s.lo) + ", " +
           format_number(s.hi) + (s.hi_open ? ")" : "]");
  if (lo)
    return (s.lo == 0 && s.lo_open ? std::string("positive")
                                   : (s.lo_open ? "> " : ">= ") + format_number(s.lo));
  return hi ? "<= " + format_number(s.hi) : "";
}
template <class S>
bool in_range(const Setting<S>& s, double v) {
  if (s.infinite_ok && v == std::numeric_limits<double>::infinity()) return true;
  return std::isfinite(v) && (s.lo_open ? v > s.lo : v >= s.lo) &&
         (s.hi_open ? v < s.hi : v <= s.hi);
}
template <class S>
void check_number(const Setting<S>& s, double v, const std::string& where) {
  if (!in_range(s, v))
    throw Error(where + s.key + " must be " + range_text(s) + ", not " + format_number(v));
}
template <class S>
void check_name(const Setting<S>& s, const std::string& v, const std::string& where) {
  if (s.choices.empty() || std::find(s.choices.begin(), s.choices.end(), v) != s.choices.end())
    return;
  throw Error(where + s.key + ": unknown value '" + v + "' (" + joined(s.choices, ", ") + ")");
}
}  // namespace detail

// Checks every setting of `s` against its entry's range and choices (an unset one, where its
// entry allows it, passes); `where` prefixes the message (a scene line, or a flag's name).
template <class S>
void check_settings(const std::vector<Setting<S>>& table, const S& s, const std::string& where) {
  for (const Setting<S>& e : table)
    std::visit(
        [&](auto m) {
          using T = std::decay_t<decltype(s.*m)>;
          if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
            if (!(e.unset && is_unset(s.*m)))
              detail::check_number(e, static_cast<double>(s.*m), where);
          if constexpr (std::is_same_v<T, std::vector<double>>)
            for (double v : s.*m) detail::check_number(e, v, where);
          if constexpr (std::is_same_v<T, std::string>) detail::check_name(e, s.*m, where);
          if constexpr (std::is_same_v<T, std::vector<std::string>>)
            for (const std::string& v : s.*m) detail::check_name(e, v, where);
        },
        e.member);
}

// The scene's [study] keys of the table over `s` (each key read is then known to the scene),
// each checked, an error naming the scene line.
template <class S>
void read_settings(const std::vector<Setting<S>>& table, const Scene& scene,
                   const std::string& study, S& s) {
  for (const Setting<S>& e : table) {
    const std::string key = scene_key(e, study);
    // "file:line: stretch." before "steps must be ...": the key's table where it is not in `key`.
    auto at = [&] {
      return scene.where(key, study) + ": " + key.substr(0, key.size() - std::strlen(e.key));
    };
    bool found = false;
    std::visit(
        [&](auto m) {
          using T = std::decay_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, double>) {
            if (auto v = scene.number(key)) s.*m = *v, found = true;
          } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
            if (auto v = scene.integer(key)) {
              detail::check_number(e, static_cast<double>(*v), at());  // before the cast
              if constexpr (std::is_unsigned_v<T>)
                if (*v < 0) throw Error(at() + e.key + " must be >= 0, not " + std::to_string(*v));
              s.*m = static_cast<T>(*v), found = true;
            }
          } else if constexpr (std::is_same_v<T, bool>) {
            if (auto v = scene.boolean(key)) s.*m = *v, found = true;
          } else if constexpr (std::is_same_v<T, std::string>) {
            if (auto v = e.is_file ? scene.file(key) : scene.string(key)) s.*m = *v, found = true;
          } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            if (auto v = scene.numbers(key)) s.*m = *v, found = true;
          } else {
            if (auto v = scene.strings(key)) s.*m = *v, found = true;
          }
        },
        e.member);
    if (found) check_settings<S>({e}, s, at());
  }
}

// The settings by key (a dotted key nested in its table), for --dry-run and outputs, those that
// apply to `s` only; `fingerprint_only`: those that determine the result (a checkpoint's
// fingerprint, a cache key).
template <class S>
nlohmann::json settings_json(const std::vector<Setting<S>>& table, const S& s,
                             bool fingerprint_only = false) {
  nlohmann::json j = nlohmann::json::object();
  for (const Setting<S>& e : table) {
    if ((fingerprint_only && !e.fingerprint) || (e.applies && !e.applies(s))) continue;
    std::string pointer = std::string("/") + e.key;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    std::visit([&](auto m) { j[nlohmann::json::json_pointer(pointer)] = s.*m; }, e.member);
  }
  return j;
}

// An entry's value in `s` as --help and docs show it: "200", "69, 200", "newton", "none".
template <class S>
std::string value_text(const Setting<S>& e, const S& s) {
  nlohmann::json d;
  bool unset = false;
  std::visit(
      [&](auto m) {
        d = s.*m;
        if constexpr (std::is_arithmetic_v<std::decay_t<decltype(s.*m)>>)
          unset = e.unset && is_unset(s.*m);
      },
      e.member);
  if (unset) return e.unset;
  std::string text;
  for (const nlohmann::json& v : d.is_array() ? d : nlohmann::json::array({d}))
    text += (text.empty() ? "" : ", ") + (v.is_string()   ? v.get<std::string>()
                                          : v.is_number() ? format_number(v.get<double>())
                                                          : v.dump());
  return text.empty() ? "none" : text;
}

// The table of a study's keys for docs/cli.md: flag (- for a scene key only), scene key
// (scene_key(); a study without a scene, `study` empty and no dotted key: the key alone),
// meaning, unit, range, default.
template <class S>
std::string settings_markdown(const std::vector<Setting<S>>& table, const std::string& study,
                              const S& defaults = S()) {
  const bool scene = !study.empty() || std::any_of(table.begin(), table.end(), [](const auto& e) {
    return std::strchr(e.key, '.') != nullptr;
  });
  std::ostringstream os;
  os << "| flag | " << (scene ? "scene key" : "key")
     << " | meaning | unit | range | default |\n|---|---|---|---|---|---|\n";
  for (const Setting<S>& e : table) {
    std::string range = detail::range_text(e);
    for (const std::string& c : e.choices) range += (range.empty() ? "" : ", ") + ("`" + c + "`");
    const std::string dflt = value_text(e, defaults);
    os << "| " << (e.flag ? "`" + std::string(e.flag) + "`" : std::string("-")) << " | `"
       << scene_key(e, study) << "` | " << e.help << " | " << (*e.unit ? e.unit : "-") << " | "
       << (range.empty() ? "-" : range) << " | " << dflt << " |\n";
  }
  return os.str();
}

}  // namespace erythro::studies
