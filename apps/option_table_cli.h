// A util/option_table.h table as a command's CLI flags: each declaration one
// flag (aliases too) with its type, bounds, choices, path check and its true
// default in the help ("=16000", "(default: on)"); a negatable bool also gets
// "--no-<flag>". The parsed values go through the declaration's Set, the same
// check Python's keywords get.
#pragma once

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <string>

#include "util/option_table.h"

namespace sceneglue {

template <typename Options>
void AddOptionTable(CLI::App* cmd, const std::shared_ptr<Options>& options, const OptionTable<Options>& table) {
  for (const OptionDeclaration<Options>& declaration : table.declarations()) {
    const OptionDeclaration<Options>* d = &declaration;  // tables are static: they outlive the app
    std::string names = d->positional ? d->keyword : d->flag;
    for (const std::string& alias : d->aliases) names += "," + alias;
    const OptionValue initial = d->get(*options);
    if (d->type == OptionType::kBool) {
      const bool on = std::get<bool>(initial);
      cmd->add_flag_function(
          names, [options, d](int64_t) { d->Set(*options, true); },
          d->help + (d->negatable ? std::string(" (default: ") + (on ? "on" : "off") + ")" : ""));
      if (d->negatable) {
        cmd->add_flag_function(
            "--no-" + d->flag.substr(2), [options, d](int64_t) { d->Set(*options, false); },
            "Turn " + d->flag + " off");
      }
      continue;
    }
    CLI::Option* option = nullptr;
    switch (d->type) {
      case OptionType::kInt:
        option = cmd->add_option_function<int64_t>(
            names, [options, d](const int64_t& v) { d->Set(*options, v); }, d->help);
        break;
      case OptionType::kDouble:
        option = cmd->add_option_function<double>(
            names, [options, d](const double& v) { d->Set(*options, v); }, d->help);
        break;
      default:
        option = cmd->add_option_function<std::string>(
            names, [options, d](const std::string& v) { d->Set(*options, v); }, d->help);
        break;
    }
    if (d->bounded && d->type == OptionType::kInt) {
      option->check(CLI::Range(static_cast<int64_t>(d->min), static_cast<int64_t>(d->max)));
    } else if (d->bounded) {
      option->check(CLI::Range(d->min, d->max));
    }
    if (d->type == OptionType::kChoice) option->check(CLI::IsMember(d->choices));
    if (d->path == PathCheck::kExistingFile) option->check(CLI::ExistingFile);
    if (d->path == PathCheck::kExistingDirectory) option->check(CLI::ExistingDirectory);
    const std::string default_text = OptionValueText(initial);
    if (d->show_default && !default_text.empty()) option->default_str(default_text);
    if (d->required) option->required();
  }
}

// "sceneglue COMMAND: --flag value ..." on stdout, the options set away from
// their defaults, before the command runs (what a log of the run needs).
template <typename Options>
void PrintConfiguration(const std::string& command, const Options& options, const OptionTable<Options>& table) {
  const std::string flags = NonDefaultFlags(options, table);
  std::cout << "sceneglue " << command << ": " << (flags.empty() ? "all options at their defaults" : flags)
            << " (defaults: sceneglue " << command << " --help)\n";
}

}  // namespace sceneglue
