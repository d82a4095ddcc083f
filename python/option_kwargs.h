// A util/option_table.h table as a Python function's keyword arguments: the
// keyword names a declaration (or one of its aliases, database_path), its value (bool, int, float, str or a
// path-like; None: the default) is checked by the declaration's Set like the CLI's flags. An
// unknown keyword is a TypeError that lists the valid ones.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "util/option_table.h"

namespace sceneglue {

inline OptionValue ToOptionValue(const std::string& function, const std::string& keyword, const pybind11::handle& v) {
  namespace py = pybind11;
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return v.cast<int64_t>();
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "__fspath__")) return py::module_::import("os").attr("fspath")(v).cast<std::string>();
  throw py::type_error(function + "(): " + keyword + " must be a bool, int, float, str or path, got " +
                       std::string(py::str(v.get_type().attr("__name__"))));
}

template <typename Options>
Options FromKwargs(const std::string& function, const OptionTable<Options>& table, const pybind11::kwargs& kwargs,
                   Options options = {}) {
  for (const auto& [key, value] : kwargs) {
    const std::string keyword = pybind11::str(key);
    const OptionDeclaration<Options>* d = table.FindKeywordOrAlias(keyword);
    if (d == nullptr) {
      std::string valid;
      for (const auto& declaration : table.declarations()) valid += (valid.empty() ? "" : ", ") + declaration.keyword;
      throw pybind11::type_error(function + "() got an unexpected keyword argument '" + keyword + "'; valid: " + valid);
    }
    if (value.is_none()) continue;  // None: the default
    d->Set(options, ToOptionValue(function, keyword, value));
  }
  return options;
}

}  // namespace sceneglue
