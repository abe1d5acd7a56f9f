#pragma once
/// Options structs from Python dicts through their own field declarations (VisitFields,
/// systems/framework/option_fields.h) and the config reader: the same keys, ranges and messages as
/// a --config file's section, e.g. dac.PostureTask(7, {"kp": -1}) raises ValueError
/// "PostureTask parameters: 'kp': must be >= 0, got -1".

#include <string>

#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/config_io.h"
#include "bindings.h"

namespace dac::python {

/// A dict (or None: the defaults) read over `options` by its VisitFields; `source` names it.
template <class Options>
Options OptionsFromDict(py::handle dict, const std::string& source, Options options = {}) {
  if (dict.is_none()) return options;
  if (!py::isinstance<py::dict>(dict)) {
    throw py::type_error(source + ": expected a dict, got " +
                         std::string(py::str(py::type::of(dict).attr("__name__"))));
  }
  const std::string text = py::str(py::module_::import("json").attr("dumps")(dict));
  const experiments::ConfigTree tree = experiments::ParseConfigText(text, "json", source);
  experiments::ConfigReader::Read(
      tree, options, [](experiments::ConfigReader& r, Options& o) { VisitFields(r, o); });
  return options;
}

/// The options as the dict OptionsFromDict reads (every declared field).
template <class Options>
py::object OptionsToDict(const Options& options) {
  const nlohmann::json j = experiments::ConfigWriter::Write(
      options, [](experiments::ConfigWriter& w, Options& o) { VisitFields(w, o); });
  return py::module_::import("json").attr("loads")(j.dump());
}

}  // namespace dac::python
