#include "studies/checkpoint.hpp"

#include <cstdio>
#include <cstring>

#include "base/error.hpp"

namespace erythro::studies {

namespace {

// The first key of `want` whose value differs in `have`, dotted through nested objects; empty if
// none does.
std::string first_difference(const nlohmann::json& have, const nlohmann::json& want,
                             const std::string& prefix) {
  for (const auto& [k, v] : want.items()) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (!have.is_object() || !have.contains(k)) return key;
    const nlohmann::json& h = have.at(k);
    if (h == v) continue;
    if (h.is_object() && v.is_object()) {
      const std::string inner = first_difference(h, v, key);
      if (!inner.empty()) return inner;
    }
    return key;
  }
  if (have.is_object())
    for (const auto& [k, v] : have.items())
      if (!want.contains(k)) return prefix.empty() ? k : prefix + "." + k;
  return "";
}

}  // namespace

void require_same_settings(const std::string& checkpoint, const nlohmann::json& saved,
                           const nlohmann::json& settings) {
  if (saved == settings) return;
  const std::string key = first_difference(saved, settings, "");
  std::string message = checkpoint;
  message.append(": written by a run with other settings ('")
      .append(key.empty() ? std::string("?") : key)
      .append("' differs); resume with the same settings, or remove it to start afresh");
  throw Error(message);
}

std::string positions_hash(const mesh::Points& x) {
  uint64_t h = 14695981039346656037ull;
  const auto* bytes = reinterpret_cast<const unsigned char*>(x.data());
  for (size_t i = 0; i < sizeof(double) * static_cast<size_t>(x.size()); ++i)
    h = (h ^ bytes[i]) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace erythro::studies
