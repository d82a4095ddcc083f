// One typed declaration per option of an options struct: its keyword, type,
// help, bounds or choices and where it lives in the struct (the default is the
// struct's member initialiser). apps/option_table_cli.h registers a table as a
// command's flags and python/option_kwargs.h as a function's keyword
// arguments, so the CLI and Python accept the same names with the same checks.
//
// Spelling: the keyword is snake_case ("max_keypoints"); the flag is "--" plus
// the keyword with '-' for '_' ("--max-keypoints") unless the declaration
// names another (COLMAP's "--database_path"); aliases are extra CLI spellings.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "util/error.h"

namespace sceneglue {

enum class OptionType { kBool, kInt, kDouble, kString, kChoice };
enum class PathCheck { kNone, kExistingFile, kExistingDirectory };

// A value as it crosses the boundary; a choice travels as its name.
using OptionValue = std::variant<bool, int64_t, double, std::string>;

// "4096", "0.02", "on", "sift"; doubles in the shortest form that reads back.
std::string OptionValueText(const OptionValue& value);
std::string JoinChoices(const std::vector<std::string>& names, const char* separator);

template <typename Options>
struct OptionDeclaration {
  std::string keyword;
  std::string flag;                  // "--" + keyword with '-' unless set
  std::vector<std::string> aliases;  // more CLI spellings, with their dashes; Python accepts them with '_' too
  OptionType type = OptionType::kString;
  std::string help;
  std::vector<std::string> choices;  // kChoice: the names accepted
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool required = false;
  bool negatable = false;  // kBool: "--no-<flag>" sets it false (help shows the default)
  bool show_default = true;
  bool positional = false;  // the CLI takes it without a flag ("pairs METHOD"); Python as a keyword
  bool bounded = false;     // Range() was given (the CLI shows and checks it)
  PathCheck path = PathCheck::kNone;
  std::function<OptionValue(const Options&)> get;
  std::function<void(Options&, const OptionValue&)> set;

  // Fluent setters, for the table's declarations.
  OptionDeclaration& Range(double lo, double hi) {
    min = lo, max = hi, bounded = true;
    return *this;
  }
  OptionDeclaration& Required() {
    required = true;
    return *this;
  }
  OptionDeclaration& Positional() {
    positional = true;
    return *this;
  }
  OptionDeclaration& Flag(std::string name) {
    flag = std::move(name);
    return *this;
  }
  OptionDeclaration& Alias(std::string name) {
    aliases.push_back(std::move(name));
    return *this;
  }
  OptionDeclaration& Negatable() {
    negatable = true;
    return *this;
  }
  OptionDeclaration& NoDefault() {
    show_default = false;
    return *this;
  }
  OptionDeclaration& ExistingFile() {
    path = PathCheck::kExistingFile;
    return *this;
  }
  OptionDeclaration& ExistingDirectory() {
    path = PathCheck::kExistingDirectory;
    return *this;
  }
  OptionDeclaration& Choices(std::vector<std::string> names) {
    type = OptionType::kChoice, choices = std::move(names);
    return *this;
  }

  // Checks the value's type, bounds and choice, then stores it; an Error names the flag.
  void Set(Options& options, const OptionValue& value) const {
    const OptionValue checked = Checked(value);
    set(options, checked);
  }

 private:
  OptionValue Checked(const OptionValue& value) const {
    const auto fail = [&](const std::string& what) -> OptionValue {
      throw Error(flag + " (" + keyword + "): " + what + ", got " + OptionValueText(value));
    };
    switch (type) {
      case OptionType::kBool:
        return std::holds_alternative<bool>(value) ? value : fail("expected true or false");
      case OptionType::kInt: {
        if (!std::holds_alternative<int64_t>(value)) return fail("expected an integer");
        const double v = static_cast<double>(std::get<int64_t>(value));
        return v < min || v > max
                   ? fail("expected an integer in [" + OptionValueText(min) + ", " + OptionValueText(max) + "]")
                   : value;
      }
      case OptionType::kDouble: {
        const double v = std::holds_alternative<int64_t>(value)  ? static_cast<double>(std::get<int64_t>(value))
                         : std::holds_alternative<double>(value) ? std::get<double>(value)
                                                                 : (fail("expected a number"), 0.0);
        return v < min || v > max
                   ? fail("expected a number in [" + OptionValueText(min) + ", " + OptionValueText(max) + "]")
                   : OptionValue(v);
      }
      case OptionType::kString:
        return std::holds_alternative<std::string>(value) ? value : fail("expected a string");
      case OptionType::kChoice:
        for (const std::string& name : choices) {
          if (std::holds_alternative<std::string>(value) && std::get<std::string>(value) == name) return value;
        }
        return fail("expected one of " + JoinChoices(choices, " | "));
    }
    return value;
  }
};

template <typename Options>
class OptionTable {
 public:
  using Declaration = OptionDeclaration<Options>;

  // An option stored in the member that access(options) returns a reference to.
  template <typename T, typename Access>
  Declaration& AddAt(std::string keyword, Access access, std::string help) {
    Declaration d;
    d.keyword = std::move(keyword);
    d.help = std::move(help);
    d.type = TypeOf<T>();
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      d.min = static_cast<double>(std::numeric_limits<T>::min());
      d.max = static_cast<double>(std::numeric_limits<T>::max());
    }
    d.get = [access](const Options& o) { return ToValue<T>(access(const_cast<Options&>(o))); };
    d.set = [access](Options& o, const OptionValue& v) { access(o) = FromValue<T>(v); };
    return Push(std::move(d));
  }
  template <typename T>
  Declaration& Add(std::string keyword, T Options::*member, std::string help) {
    return AddAt<T>(
        std::move(keyword), [member](Options& o) -> T& { return o.*member; }, std::move(help));
  }
  // An enum member: names[i] is the name of values[i].
  template <typename E>
  Declaration& AddChoice(std::string keyword, E Options::*member, std::vector<std::pair<E, std::string>> vocabulary,
                         std::string help) {
    Declaration d;
    d.keyword = std::move(keyword);
    d.help = std::move(help);
    for (const auto& entry : vocabulary) d.choices.push_back(entry.second);
    d.type = OptionType::kChoice;
    d.get = [member, vocabulary](const Options& o) -> OptionValue {
      for (const auto& [value, name] : vocabulary) {
        if (o.*member == value) return name;
      }
      return std::string();
    };
    d.set = [member, vocabulary](Options& o, const OptionValue& v) {
      for (const auto& [value, name] : vocabulary) {
        if (std::get<std::string>(v) == name) o.*member = value;
      }
    };
    return Push(std::move(d));
  }
  // A view of another struct's option (a bool flag that sets a choice, an inverted bool).
  Declaration& AddView(std::string keyword, OptionType type, std::function<OptionValue(const Options&)> get,
                       std::function<void(Options&, const OptionValue&)> set, std::string help) {
    Declaration d;
    d.keyword = std::move(keyword);
    d.type = type;
    d.help = std::move(help);
    d.get = std::move(get);
    d.set = std::move(set);
    return Push(std::move(d));
  }
  // Every declaration of sub, stored in the struct access(options) returns; keywords in `except` are left out.
  template <typename Sub, typename Access>
  void Include(const OptionTable<Sub>& sub, Access access, const std::vector<std::string>& except = {}) {
    for (const auto& s : sub.declarations()) {
      bool skip = false;
      for (const std::string& k : except) skip = skip || k == s.keyword;
      if (skip) continue;
      Declaration d;
      d.keyword = s.keyword, d.flag = s.flag, d.aliases = s.aliases, d.type = s.type, d.help = s.help;
      d.choices = s.choices, d.min = s.min, d.max = s.max, d.required = s.required, d.negatable = s.negatable;
      d.show_default = s.show_default, d.positional = s.positional, d.bounded = s.bounded, d.path = s.path;
      d.get = [access, get = s.get](const Options& o) { return get(access(const_cast<Options&>(o))); };
      d.set = [access, set = s.set](Options& o, const OptionValue& v) { set(access(o), v); };
      Push(std::move(d));
    }
  }

  // The declaration of keyword (to adjust an included one); an Error if absent.
  Declaration& Find(const std::string& keyword) {
    for (Declaration& d : declarations_) {
      if (d.keyword == keyword) return d;
    }
    throw Error("option table: no option '" + keyword + "'");
  }
  const Declaration* FindKeyword(const std::string& keyword) const {
    for (const Declaration& d : declarations_) {
      if (d.keyword == keyword) return &d;
    }
    return nullptr;
  }
  // The declaration a Python keyword names: its own, or one of its aliases' ("--database_path" -> database_path).
  const Declaration* FindKeywordOrAlias(const std::string& keyword) const {
    if (const Declaration* d = FindKeyword(keyword)) return d;
    for (const Declaration& d : declarations_) {
      for (const std::string& alias : d.aliases) {
        std::string name = alias.substr(alias.find_first_not_of('-'));
        for (char& c : name) c = c == '-' ? '_' : c;
        if (name == keyword) return &d;
      }
    }
    return nullptr;
  }
  const std::vector<Declaration>& declarations() const { return declarations_; }

 private:
  Declaration& Push(Declaration d) {
    SG_CHECK(FindKeyword(d.keyword) == nullptr, "option table: '", d.keyword, "' declared twice");
    if (d.flag.empty()) {
      d.flag = "--" + d.keyword;
      for (char& c : d.flag) c = c == '_' ? '-' : c;
    }
    declarations_.push_back(std::move(d));
    return declarations_.back();
  }
  template <typename T>
  static constexpr OptionType TypeOf() {
    if constexpr (std::is_same_v<T, bool>)
      return OptionType::kBool;
    else if constexpr (std::is_integral_v<T>)
      return OptionType::kInt;
    else if constexpr (std::is_floating_point_v<T>)
      return OptionType::kDouble;
    else {
      static_assert(std::is_same_v<T, std::string>, "options are bool, integers, floating point or std::string");
      return OptionType::kString;
    }
  }
  template <typename T>
  static OptionValue ToValue(const T& v) {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>)
      return v;
    else if constexpr (std::is_integral_v<T>)
      return static_cast<int64_t>(v);
    else
      return static_cast<double>(v);
  }
  template <typename T>
  static T FromValue(const OptionValue& v) {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>)
      return std::get<T>(v);
    else if constexpr (std::is_integral_v<T>)
      return static_cast<T>(std::get<int64_t>(v));
    else
      return static_cast<T>(std::get<double>(v));
  }

  std::vector<Declaration> declarations_;
};

// The options whose values differ from `defaults`, as the flags that set them
// ("--matcher nn --no-refine --max-keypoints 1024"); "" when all are defaults.
template <typename Options>
std::string NonDefaultFlags(const Options& options, const OptionTable<Options>& table, const Options& defaults = {}) {
  std::string text;
  for (const auto& d : table.declarations()) {
    const OptionValue value = d.get(options);
    if (value == d.get(defaults)) continue;
    std::string item;
    if (const bool* on = std::get_if<bool>(&value)) {
      if (*on)
        item = d.flag;
      else if (d.negatable)
        item = "--no-" + d.flag.substr(2);
      else
        continue;
    } else {
      const std::string v = OptionValueText(value);
      item = (d.positional ? "" : d.flag + " ") + (v.find(' ') == std::string::npos && !v.empty() ? v : "'" + v + "'");
    }
    text += (text.empty() ? "" : " ") + item;
  }
  return text;
}

}  // namespace sceneglue
