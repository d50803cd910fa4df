#pragma once
// A study's settings table (studies/settings.hpp) as flags: one flag per entry that names one
// (the others are scene keys only), each given flag overriding the scene's key. A boolean entry
// is a flag without a value; one named --no-... sets its setting to false.
#include <CLI/CLI.hpp>
#include <map>
#include <string>
#include <vector>

#include "studies/settings.hpp"

namespace erythro::app {

template <class S>
class SettingFlags {
 public:
  explicit SettingFlags(const std::vector<studies::Setting<S>>& table) : table_(table) {}

  void add_to(CLI::App& app) {
    for (const studies::Setting<S>& e : table_) {
      if (!e.flag) continue;
      std::string help = e.help;
      if (*e.unit) help += std::string(" (") + e.unit + ")";
      if (!std::holds_alternative<bool S::*>(e.member))  // a flag's default is its absence
        help += " [" + studies::value_text(e, S()) + "]";
      CLI::Option* o = std::visit(
          [&](auto m) -> CLI::Option* {
            using T = std::decay_t<decltype(given_.*m)>;
            if constexpr (std::is_same_v<T, bool>) {
              return app.add_flag(e.flag, flags_[e.key], help);
            } else {
              CLI::Option* opt = app.add_option(e.flag, given_.*m, help);
              if constexpr (std::is_same_v<T, std::vector<double>> ||
                            std::is_same_v<T, std::vector<std::string>>)
                opt->delimiter(',');
              return opt;
            }
          },
          e.member);
      if (!e.choices.empty()) o->check(CLI::IsMember(e.choices));
      options_[e.key] = o;
    }
  }

  // `s` (the defaults with the scene's keys read) with every given flag applied, checked
  // (erythro::Error naming the flag).
  void apply(S& s) const {
    for (const studies::Setting<S>& e : table_) {
      if (!e.flag || options_.at(e.key)->count() == 0) continue;
      std::visit(
          [&](auto m) {
            using T = std::decay_t<decltype(s.*m)>;
            if constexpr (std::is_same_v<T, bool>)
              s.*m = std::string(e.flag).rfind("--no-", 0) != 0;
            else
              s.*m = given_.*m;
          },
          e.member);
      studies::check_settings<S>({e}, s, std::string(e.flag) + ": ");
    }
  }

  bool given(const std::string& key) const { return options_.at(key)->count() > 0; }

 private:
  const std::vector<studies::Setting<S>>& table_;
  S given_;
  std::map<std::string, bool> flags_;
  std::map<std::string, CLI::Option*> options_;
};

}  // namespace erythro::app
