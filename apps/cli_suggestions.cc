#include "apps/cli_suggestions.h"

#include <algorithm>
#include <numeric>

namespace sceneglue {
namespace {

std::string Normalized(std::string s) {
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

// The long flag names of `app` and of the commands above it (options fall
// through to the parents), with their dashes.
std::vector<std::string> FlagNames(CLI::App* app) {
  std::vector<std::string> names;
  for (CLI::App* a = app; a != nullptr; a = a->get_parent()) {
    for (const CLI::Option* option : a->get_options()) {
      for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
    }
  }
  return names;
}

std::vector<std::string> SubcommandNames(CLI::App* app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app->get_subcommands({})) names.push_back(sub->get_name());
  return names;
}

std::string CommandPath(CLI::App* app) {
  std::string path;
  for (CLI::App* a = app; a != nullptr; a = a->get_parent()) {
    path = (a->get_parent() ? a->get_name() : std::string("sceneglue")) + (path.empty() ? "" : " " + path);
  }
  return path;
}

std::string Suggestion(const std::string& what, const std::string& unknown, CLI::App* app,
                       const std::vector<std::string>& known) {
  const std::string shown = what == "subcommand" ? "'" + unknown + "'" : unknown;
  std::string line = "unknown " + what + " " + shown + " of `" + CommandPath(app) + "`";
  const std::vector<std::string> closest = ClosestNames(unknown, known);
  for (size_t i = 0; i < closest.size(); ++i) line += (i == 0 ? "; did you mean " : " or ") + closest[i];
  return line + (closest.empty() ? "" : "?");
}

}  // namespace

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), 0);
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::vector<std::string> ClosestNames(const std::string& unknown, const std::vector<std::string>& known) {
  const std::string u = Normalized(unknown);
  const size_t limit = std::max<size_t>(2, u.size() / 3);
  std::vector<std::pair<size_t, std::string>> scored;
  for (const std::string& name : known) {
    const size_t d = EditDistance(u, Normalized(name));
    // A known name that starts with the unknown one (an abbreviation) counts as close.
    const bool prefix = u.size() >= 4 && Normalized(name).rfind(u, 0) == 0;
    if (d <= limit || prefix) scored.emplace_back(prefix ? std::min(d, limit) : d, name);
  }
  std::stable_sort(scored.begin(), scored.end());
  scored.erase(std::unique(scored.begin(), scored.end()), scored.end());
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && out.size() < 3; ++i) out.push_back(scored[i].second);
  return out;
}

std::string SuggestForCommandLine(CLI::App& app, const std::vector<std::string>& args) {
  CLI::App* current = &app;
  for (const std::string& token : args) {
    if (token.rfind("--", 0) == 0 && token.size() > 2) {
      const std::string name = token.substr(0, token.find('='));
      const std::vector<std::string> known = FlagNames(current);
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        return Suggestion("flag", name, current, known);
      }
      continue;
    }
    if (token.empty() || token[0] == '-') continue;  // short flags and negative numbers: CLI11's message
    const std::vector<std::string> subcommands = SubcommandNames(current);
    if (std::find(subcommands.begin(), subcommands.end(), token) != subcommands.end()) {
      current = current->get_subcommand(token);
      continue;
    }
    // A word where only a subcommand can stand (the command requires one).
    if (!subcommands.empty() && current->get_require_subcommand_min() > 0) {
      return Suggestion("subcommand", token, current, subcommands);
    }
  }
  return "";
}

}  // namespace sceneglue
