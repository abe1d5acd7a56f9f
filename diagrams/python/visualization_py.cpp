/// The replay file's codec from Python (systems/visualization/replay_codec.h): quantisation, the
/// delta / zigzag / byte-plane packing of integer arrays, zlib and base64 — what the browser's
/// replay page decodes, for checking files and for property tests from Python.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dac/systems/visualization/replay_codec.h"
#include "internal/bindings.h"

namespace dac::python {

using namespace visualization;  // NOLINT: the codec's names

namespace {

std::string Bytes(const py::bytes& b) { return std::string(b); }

}  // namespace

void BindVisualization(py::module_& m) {
  py::module_ codec = m.def_submodule("replay_codec", "The replay file's codec (replay_codec.h).");
  py::class_<EncodedArray>(codec, "EncodedArray")
      .def_readonly("scale", &EncodedArray::scale)
      .def_readonly("stride", &EncodedArray::stride)
      .def_readonly("count", &EncodedArray::count)
      .def_readonly("origin", &EncodedArray::origin)
      .def_readonly("width", &EncodedArray::width)
      .def_readonly("at", &EncodedArray::at);
  py::class_<ReplayPayload>(codec, "ReplayPayload")
      .def(py::init<>())
      .def(
          "Add",
          [](ReplayPayload& p, const std::string& field, const std::vector<std::int64_t>& q,
             double scale, std::size_t stride) { return p.Add(field, q, scale, stride); },
          py::arg("field"), py::arg("q"), py::arg("scale"), py::arg("stride") = 1)
      .def(
          "AddValues",
          [](ReplayPayload& p, const std::string& field, const std::vector<double>& values,
             double scale,
             std::size_t stride) { return p.AddValues(field, values, scale, stride); },
          py::arg("field"), py::arg("values"), py::arg("scale"), py::arg("stride") = 1)
      .def("arrays", &ReplayPayload::arrays)
      .def("bytes", [](const ReplayPayload& p) { return py::bytes(p.bytes()); });
  codec.def(
      "QuantizeValues",
      [](const std::string& field, const std::vector<double>& values, double scale) {
        return QuantizeValues(field, values, scale);
      },
      py::arg("field"), py::arg("values"), py::arg("scale"));
  codec.def(
      "DequantizeValues",
      [](const std::vector<std::int64_t>& q, double scale) { return DequantizeValues(q, scale); },
      py::arg("q"), py::arg("scale"));
  codec.def(
      "DecodeIntegers",
      [](const EncodedArray& a, const py::bytes& payload) {
        return DecodeIntegers(a, Bytes(payload));
      },
      py::arg("array"), py::arg("payload"));
  codec.def(
      "DecodeValues",
      [](const EncodedArray& a, const py::bytes& payload) {
        return DecodeValues(a, Bytes(payload));
      },
      py::arg("array"), py::arg("payload"));
  codec.def(
      "Deflate", [](const py::bytes& b) { return py::bytes(Deflate(Bytes(b))); }, py::arg("data"));
  codec.def(
      "Inflate", [](const py::bytes& b) { return py::bytes(Inflate(Bytes(b))); }, py::arg("data"));
  codec.def(
      "Base64Encode", [](const py::bytes& b) { return Base64Encode(Bytes(b)); }, py::arg("data"));
  codec.def(
      "Base64Decode", [](const std::string& text) { return py::bytes(Base64Decode(text)); },
      py::arg("text"));
}

}  // namespace dac::python
