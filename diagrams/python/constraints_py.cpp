/// The constraint blocks and their math from Python: point clouds from files or numpy arrays,
/// the metaball field (paper §III.A, eqs. (1)–(3)) and its value, gradient and Hessian at numpy
/// points, PointCloudSource, MetaballField, ClearanceSensor, and the flagship's moving surface:
/// PhantomDynamics, MarkerTemplateSource, SampledCloudSensor (their options a dict of the keys
/// their VisitFields declare, as a --config file's section: internal/options.h). Points are rows in
/// Python (an N×3 array), columns in C++ (3×N).

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "dac/diagrams/surface_compensation.h"
#include "dac/systems/constraints/clearance_sensor.h"
#include "dac/systems/constraints/field_grid.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/marker_template_source.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/constraints/phantom_dynamics.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/constraints/point_cloud_io.h"
#include "dac/systems/constraints/point_cloud_source.h"
#include "dac/systems/constraints/sampled_cloud_sensor.h"
#include "internal/bindings.h"
#include "internal/options.h"

namespace dac::python {

using namespace constraints;  // NOLINT: the constraint names
using systems::LeafSystem;
using systems::OutputPort;

namespace {

using RowPoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// An N×3 numpy array as 3×N; refuses another shape naming `what`.
Eigen::Matrix3Xd Columns(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                         const std::string& what) {
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) {
      shape += (i > 0 ? ", " : "") + std::to_string(a.shape(i));
    }
    throw std::invalid_argument(what + ": expected an N×3 array of points, got shape " + shape +
                                (a.ndim() == 1 ? ",)" : ")"));
  }
  Eigen::Matrix3Xd out(3, a.shape(0));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    for (int k = 0; k < 3; ++k) out(k, i) = r(i, k);
  }
  return out;
}

RowPoints Rows(const Eigen::Matrix3Xd& m) { return m.transpose(); }

/// The flagship's moving surface (diagrams/lwr_phantom.h): the phantom, the marker template and
/// the sampled tracker.
void BindMovingSurface(py::module_& m) {
  const auto ref = py::return_value_policy::reference_internal;
  py::class_<PhantomDynamics, LeafSystem>(
      m, "PhantomDynamics",
      "actuator → the gel patch's points with their motion (cloud) and its markers. options: the "
      "phantom section's keys (natural_frequency, damping_ratio, shape, half_width, ...).")
      .def(py::init([](py::handle options) {
             return std::make_unique<PhantomDynamics>(
                 OptionsFromDict<PhantomOptions>(options, "PhantomDynamics options"));
           }),
           py::arg("options") = py::none())
      .def("num_points", &PhantomDynamics::num_points)
      .def("num_markers", &PhantomDynamics::num_markers)
      .def(
          "rest_positions", [](const PhantomDynamics& p) { return Rows(p.rest_positions()); },
          "The rest surface, N×3 (a copy).")
      .def(
          "marker_rest_positions",
          [](const PhantomDynamics& p) { return Rows(p.marker_rest_positions()); },
          "The markers' rest points, M×3 (a copy).")
      .def("normal", &PhantomDynamics::normal)
      .def("RestPoint", &PhantomDynamics::RestPoint, py::arg("u"), py::arg("v"))
      .def(
          "get_actuator_input_port",
          [](const PhantomDynamics& p) -> const systems::InputPort& {
            return p.get_actuator_input_port().port();
          },
          ref)
      .def(
          "get_cloud_output_port",
          [](const PhantomDynamics& p) -> const OutputPort& {
            return p.get_cloud_output_port().port();
          },
          ref)
      .def(
          "get_markers_output_port",
          [](const PhantomDynamics& p) -> const OutputPort& {
            return p.get_markers_output_port().port();
          },
          ref);
  py::class_<MarkerTemplateSource, LeafSystem>(
      m, "MarkerTemplateSource",
      "markers → the template cloud moved rigidly with them. options: the markers section's keys "
      "(hold_period, ...).")
      .def(py::init([](PointCloud template_cloud,
                       const py::array_t<double, py::array::c_style | py::array::forcecast>&
                           reference_markers,
                       py::handle options) {
             return std::make_unique<MarkerTemplateSource>(
                 std::move(template_cloud),
                 Columns(reference_markers, "MarkerTemplateSource: reference_markers"),
                 OptionsFromDict<MarkerTemplateOptions>(options, "MarkerTemplateSource options"));
           }),
           py::arg("template_cloud"), py::arg("reference_markers"), py::arg("options") = py::none())
      .def(
          "get_markers_input_port",
          [](const MarkerTemplateSource& s) -> const systems::InputPort& {
            return s.get_markers_input_port().port();
          },
          ref)
      .def(
          "get_cloud_output_port",
          [](const MarkerTemplateSource& s) -> const OutputPort& {
            return s.get_cloud_output_port().port();
          },
          ref);
  py::class_<SampledCloudSensor, LeafSystem>(
      m, "SampledCloudSensor",
      "cloud → the cloud as a tracker sees it (sampled at `rate`, late by `latency`, noisy). "
      "options: the sensor section's keys.")
      .def(py::init([](py::handle options) {
             return std::make_unique<SampledCloudSensor>(
                 OptionsFromDict<SampledCloudSensorOptions>(options, "SampledCloudSensor options"));
           }),
           py::arg("options") = py::none())
      .def(
          "get_cloud_input_port",
          [](const SampledCloudSensor& s) -> const systems::InputPort& {
            return s.get_cloud_input_port().port();
          },
          ref)
      .def(
          "get_cloud_output_port",
          [](const SampledCloudSensor& s) -> const OutputPort& {
            return s.get_cloud_output_port().port();
          },
          ref);

  m.def(
      "compensation_enabled",
      [](py::handle compensation, double latency) {
        return OptionsFromDict<diagrams::CompensationConfig>(compensation, "compensation")
            .Enabled(latency);
      },
      py::arg("compensation"), py::arg("latency"),
      "Whether a compensation section compensates a sensor of that latency (model on, or auto "
      "with latency > 0).");
  m.def(
      "add_compensated_field",
      [](systems::DiagramBuilder& builder, const OutputPort& measured, const PointCloud& body,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& reference,
         py::handle field, py::handle compensation, const Eigen::Vector3d& inside,
         const Eigen::Vector3d& outward, double min_threshold,
         const std::string& prefix) -> const OutputPort& {
        const diagrams::CompensatedField added = diagrams::AddCompensatedField(
            &builder, systems::OutputPortOf<PointCloud>(measured), body,
            Columns(reference, "add_compensated_field: reference"),
            OptionsFromDict<ImplicitFieldOptions>(field, "field"),
            OptionsFromDict<diagrams::CompensationConfig>(compensation, "compensation"), inside,
            outward, min_threshold, prefix);
        return added.field->get_field_output_port().port();
      },
      py::arg("builder"), py::arg("measured"), py::arg("body"), py::arg("reference"),
      py::arg("field"), py::arg("compensation"), py::arg("inside"), py::arg("outward"),
      py::arg("min_threshold"), py::arg("prefix") = "", py::return_value_policy::reference,
      py::keep_alive<0, 1>(),
      "measured (a tracked rigid body's reference points) → predictor → field (the body's "
      "points, predicted to now), with the margin on its threshold: adds 'predictor', 'margin' "
      "and 'field' and returns the field's output. field, compensation: those sections.");
}

}  // namespace

void BindConstraints(py::module_& m) {
  py::register_exception<PointCloudFileError>(m, "PointCloudFileError", PyExc_RuntimeError);
  py::enum_<NonFinitePolicy>(m, "NonFinitePolicy")
      .value("kReject", NonFinitePolicy::kReject)
      .value("kDropAndCount", NonFinitePolicy::kDropAndCount);
  py::enum_<IndexKind>(m, "IndexKind")
      .value("kHashGrid", IndexKind::kHashGrid)
      .value("kKdTree", IndexKind::kKdTree)
      .value("kBruteForce", IndexKind::kBruteForce);

  py::class_<PointCloud>(m, "PointCloud", "Points (an N×3 array in Python) and their motion.")
      .def(py::init<>())
      .def(py::init([](const py::array_t<double, py::array::c_style | py::array::forcecast>& p,
                       NonFinitePolicy policy) {
             return PointCloud(Columns(p, "PointCloud: positions"), policy);
           }),
           py::arg("positions"), py::arg("policy") = NonFinitePolicy::kReject)
      .def(
          py::init([](const py::array_t<double, py::array::c_style | py::array::forcecast>& p,
                      const py::array_t<double, py::array::c_style | py::array::forcecast>& v,
                      NonFinitePolicy policy) {
            return PointCloud(Columns(p, "PointCloud: positions"),
                              Columns(v, "PointCloud: velocities"), Eigen::Matrix3Xd(3, 0), policy);
          }),
          py::arg("positions"), py::arg("velocities"), py::arg("policy") = NonFinitePolicy::kReject)
      .def("size", &PointCloud::size)
      .def("__len__", &PointCloud::size)
      .def(
          "positions", [](const PointCloud& c) { return Rows(c.positions()); }, "N×3 (a copy).")
      .def("velocities", [](const PointCloud& c) { return Rows(c.velocities()); })
      .def("has_velocities", &PointCloud::has_velocities)
      .def("dropped_count", &PointCloud::dropped_count)
      .def("timestamp", &PointCloud::timestamp);
  RegisterAbstractType<PointCloud>();

  m.def(
      "LoadPointCloud",
      [](const std::string& file, NonFinitePolicy policy) { return LoadPointCloud(file, policy); },
      py::arg("file"), py::arg("policy") = NonFinitePolicy::kReject,
      "XYZ, PLY, or a mesh's vertices (STL/OBJ/...), by the extension.");
  m.def(
      "SaveXyz", [](const PointCloud& c, const std::string& file) { SaveXyz(c, file); },
      py::arg("cloud"), py::arg("file"));

  py::class_<ImplicitFieldOptions>(m, "ImplicitFieldOptions")
      .def(py::init<>())
      .def(py::init([](double radius, double r_min) {
             ImplicitFieldOptions o;
             o.radius = radius;
             o.r_min = r_min;
             return o;
           }),
           py::arg("radius"), py::arg("r_min"))
      .def_readwrite("radius", &ImplicitFieldOptions::radius)
      .def_readwrite("r_min", &ImplicitFieldOptions::r_min)
      .def_readwrite("max_points", &ImplicitFieldOptions::max_points)
      .def_readwrite("index", &ImplicitFieldOptions::index)
      .def_readwrite("skin", &ImplicitFieldOptions::skin);

  py::class_<ImplicitField>(m, "ImplicitField",
                            "The metaball field f(x) of a cloud, eq. (2); T = psi(r_min), eq. (3).")
      .def(py::init<PointCloud, const ImplicitFieldOptions&>(), py::arg("cloud"),
           py::arg("options"))
      .def("threshold", &ImplicitField::threshold)
      .def("radius", &ImplicitField::radius)
      .def(
          "Evaluate",
          [](const ImplicitField& field,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& points) {
            const Eigen::Matrix3Xd x = Columns(points, "ImplicitField.Evaluate: points");
            for (Eigen::Index i = 0; i < x.cols(); ++i) {
              if (!x.col(i).allFinite()) {
                throw std::invalid_argument("ImplicitField.Evaluate: point " + std::to_string(i) +
                                            " is not finite");
              }
            }
            const auto n = static_cast<py::ssize_t>(x.cols());
            py::array_t<double> f(n);
            py::array_t<double> gradient({n, py::ssize_t{3}});
            py::array_t<double> hessian({n, py::ssize_t{3}, py::ssize_t{3}});
            auto fv = f.mutable_unchecked<1>();
            auto gv = gradient.mutable_unchecked<2>();
            auto hv = hessian.mutable_unchecked<3>();
            {
              py::gil_scoped_release release;
              FieldSample sample;
              for (py::ssize_t i = 0; i < n; ++i) {
                field.Evaluate(x.col(i), &sample);
                fv(i) = sample.f;
                for (int a = 0; a < 3; ++a) {
                  gv(i, a) = sample.gradient[a];
                  for (int b = 0; b < 3; ++b) hv(i, a, b) = sample.hessian(a, b);
                }
              }
            }
            return py::make_tuple(f, gradient, hessian);
          },
          py::arg("points"),
          "(f, gradient, hessian) at N points (N×3): arrays (N,), (N, 3), (N, 3, 3); eq. (2).")
      .def(
          "Value",
          [](const ImplicitField& field, const Eigen::Vector3d& x) { return field.Value(x); },
          py::arg("x"))
      .def(
          "ValuesOnGrid",
          [](const ImplicitField& field, const std::vector<double>& xs,
             const std::vector<double>& ys, const std::vector<double>& zs) {
            std::vector<double> f = SampleFieldOnGrid(field, xs, ys, zs);
            py::array_t<double> out({zs.size(), ys.size(), xs.size()});
            std::copy(f.begin(), f.end(), out.mutable_data());
            return out;
          },
          py::arg("xs"), py::arg("ys"), py::arg("zs"),
          "f at every node (xs[i], ys[j], zs[k]) of a rectilinear grid, as an array indexed "
          "[k, j, i] (for matplotlib's contour of a slice): SampleFieldOnGrid, the point-by-point "
          "sum, equal to Value at each node to rounding; eq. (2).");
  RegisterAbstractType<ImplicitField>();

  const auto ref = py::return_value_policy::reference_internal;
  py::class_<PointCloudSource, LeafSystem>(m, "PointCloudSource")
      .def(py::init<PointCloud>(), py::arg("cloud"))
      .def(py::init([](const std::string& file, NonFinitePolicy policy) {
             return std::make_unique<PointCloudSource>(std::filesystem::path(file), policy);
           }),
           py::arg("file"), py::arg("policy") = NonFinitePolicy::kReject)
      .def("cloud", &PointCloudSource::cloud, ref)
      .def(
          "get_cloud_output_port",
          [](const PointCloudSource& s) -> const OutputPort& { return s.get_cloud_output_port(); },
          ref);
  py::class_<MetaballField, LeafSystem>(m, "MetaballField")
      .def(py::init<const ImplicitFieldOptions&, bool>(),
           py::arg("options") = ImplicitFieldOptions{}, py::arg("with_frame_motion_input") = false)
      .def(py::init([](const py::dict& options, bool with_frame_motion_input) {
             return std::make_unique<MetaballField>(
                 OptionsFromDict<ImplicitFieldOptions>(options, "MetaballField options"),
                 with_frame_motion_input);
           }),
           py::arg("options"), py::arg("with_frame_motion_input") = false,
           "options: a dict of the field section's keys (radius, r_min, max_points, index, skin).")
      .def(
          "get_cloud_input_port",
          [](const MetaballField& f) -> const systems::InputPort& {
            return f.get_cloud_input_port();
          },
          ref)
      .def(
          "get_field_output_port",
          [](const MetaballField& f) -> const OutputPort& { return f.get_field_output_port(); },
          ref)
      .def("num_rebuilds", &MetaballField::num_rebuilds, py::arg("context"));
  py::class_<ClearanceSensor, LeafSystem>(m, "ClearanceSensor")
      .def(py::init<const Eigen::Vector3d&>(), py::arg("surface_normal") = Eigen::Vector3d::Zero())
      .def(
          "get_true_field_input_port",
          [](const ClearanceSensor& s) -> const systems::InputPort& {
            return s.get_true_field_input_port();
          },
          ref)
      .def(
          "get_tool_position_input_port",
          [](const ClearanceSensor& s) -> const systems::InputPort& {
            return s.get_tool_position_input_port();
          },
          ref)
      .def(
          "get_clearance_output_port",
          [](const ClearanceSensor& s) -> const OutputPort& {
            return s.get_clearance_output_port();
          },
          ref);
  BindMovingSurface(m);
}

}  // namespace dac::python
