/// The primitives (systems/primitives) from Python, and VectorLogger's log as numpy arrays: a copy
/// of the live log (GetLog(...).data(): a view would dangle when the simulator's next sample
/// grows the buffer), or the samples moved out without a copy (TakeLog).
/// Their ports are the System's: get_input_port(i) / get_output_port(i), or with no index the
/// only one; Sine and TrajectorySource also name their three outputs.

#include <cstdint>
#include <vector>

#include "dac/systems/primitives/adder.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/demultiplexer.h"
#include "dac/systems/primitives/gain.h"
#include "dac/systems/primitives/gaussian_noise_source.h"
#include "dac/systems/primitives/integrator.h"
#include "dac/systems/primitives/jittered_hold.h"
#include "dac/systems/primitives/multiplexer.h"
#include "dac/systems/primitives/pass_through.h"
#include "dac/systems/primitives/saturation.h"
#include "dac/systems/primitives/sine.h"
#include "dac/systems/primitives/trajectory_source.h"
#include "dac/systems/primitives/vector_logger.h"
#include "dac/systems/primitives/zero_order_hold.h"
#include "internal/bindings.h"

namespace dac::python {

using namespace systems;  // NOLINT: the primitives' names

namespace {

template <class Block>
auto Port(const OutputPortOf<Eigen::VectorXd>& (Block::*getter)() const) {
  return [getter](const Block& block) -> const OutputPort& { return (block.*getter)().port(); };
}

}  // namespace

void BindPrimitives(py::module_& m) {
  const auto ref = py::return_value_policy::reference_internal;
  py::class_<Adder, LeafSystem>(m, "Adder")
      .def(py::init<int, int>(), py::arg("num_inputs"), py::arg("size"));
  py::class_<ConstantVectorSource, LeafSystem>(m, "ConstantVectorSource")
      .def(py::init<const Eigen::VectorXd&>(), py::arg("value"));
  py::class_<Demultiplexer, LeafSystem>(m, "Demultiplexer")
      .def(py::init<std::vector<int>>(), py::arg("output_sizes"))
      .def(py::init<int, int>(), py::arg("size"), py::arg("output_size"));
  py::class_<Gain, LeafSystem>(m, "Gain")
      .def(py::init<double, int>(), py::arg("k"), py::arg("size"))
      .def(py::init<const Eigen::MatrixXd&>(), py::arg("K"))
      .def("K", &Gain::K);
  py::class_<GaussianNoiseSource, LeafSystem>(m, "GaussianNoiseSource")
      .def(py::init<const Eigen::VectorXd&, double, std::uint64_t, double>(), py::arg("sigma"),
           py::arg("period"), py::arg("seed"), py::arg("offset") = 0.0);
  py::class_<Integrator, LeafSystem>(m, "Integrator")
      .def(py::init<int>(), py::arg("size"))
      .def(py::init<const Eigen::VectorXd&>(), py::arg("initial_value"));
  py::class_<JitteredHold, LeafSystem>(m, "JitteredHold")
      .def(py::init<double, int, double, std::uint64_t, double>(), py::arg("period"),
           py::arg("size"), py::arg("max_delay"), py::arg("seed"), py::arg("offset") = 0.0);
  py::class_<Multiplexer, LeafSystem>(m, "Multiplexer")
      .def(py::init<std::vector<int>>(), py::arg("input_sizes"))
      .def(py::init<int>(), py::arg("num_scalar_inputs"));
  py::class_<PassThrough, LeafSystem>(m, "PassThrough").def(py::init<int>(), py::arg("size"));
  py::class_<Saturation, LeafSystem>(m, "Saturation")
      .def(py::init<const Eigen::VectorXd&, const Eigen::VectorXd&>(), py::arg("min"),
           py::arg("max"))
      .def(py::init<double, double, int>(), py::arg("min"), py::arg("max"), py::arg("size"));
  py::class_<Sine, LeafSystem>(m, "Sine")
      .def(py::init<double, double, double, int, double>(), py::arg("amplitude"),
           py::arg("frequency"), py::arg("phase"), py::arg("size"), py::arg("bias") = 0.0)
      .def(py::init<const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&,
                    const Eigen::VectorXd&>(),
           py::arg("amplitudes"), py::arg("frequencies"), py::arg("phases"),
           py::arg("biases") = Eigen::VectorXd())
      .def("size", &Sine::size)
      .def("get_value_output_port", Port(&Sine::get_value_output_port), ref)
      .def("get_first_derivative_output_port", Port(&Sine::get_first_derivative_output_port), ref)
      .def("get_second_derivative_output_port", Port(&Sine::get_second_derivative_output_port),
           ref);
  py::enum_<TrajectoryInterpolation>(m, "TrajectoryInterpolation")
      .value("kPiecewiseLinear", TrajectoryInterpolation::kPiecewiseLinear)
      .value("kCubicNatural", TrajectoryInterpolation::kCubicNatural)
      .value("kCubicClamped", TrajectoryInterpolation::kCubicClamped);
  py::class_<TrajectorySource, LeafSystem>(m, "TrajectorySource")
      .def(py::init<std::vector<double>, Eigen::MatrixXd, TrajectoryInterpolation>(),
           py::arg("times"), py::arg("values"), py::arg("interpolation"))
      .def("size", &TrajectorySource::size)
      .def("value", &TrajectorySource::value, py::arg("t"))
      .def("get_value_output_port", Port(&TrajectorySource::get_value_output_port), ref)
      .def("get_first_derivative_output_port",
           Port(&TrajectorySource::get_first_derivative_output_port), ref)
      .def("get_second_derivative_output_port",
           Port(&TrajectorySource::get_second_derivative_output_port), ref);
  py::class_<ZeroOrderHold, LeafSystem>(m, "ZeroOrderHold")
      .def(py::init<double, int, double>(), py::arg("period"), py::arg("size"),
           py::arg("offset") = 0.0)
      .def(py::init<double, const Eigen::VectorXd&, double>(), py::arg("period"),
           py::arg("initial_value"), py::arg("offset") = 0.0);

  py::class_<VectorLogger::Log>(m, "VectorLoggerLog",
                                "The samples of one context (valid while that context lives).")
      .def("size", &VectorLogger::Log::size)
      .def("num_samples", &VectorLogger::Log::num_samples)
      .def(
          "sample_times", [](const VectorLogger::Log& log) { return ToNumpy(log.sample_times()); },
          "The sample times, a numpy array (one copy of the buffer).")
      .def(
          "data",
          [](const VectorLogger::Log& log) {
            // size × num_samples, column-major in C++: a Fortran-ordered numpy array, one copy of
            // the buffer (a view would dangle when a later AdvanceTo grows the log).
            py::array_t<double, py::array::f_style> out({log.size(), log.num_samples()});
            const auto data = log.data();
            if (data.size() > 0)
              std::copy(data.data(), data.data() + data.size(), out.mutable_data());
            return out;
          },
          "size × num_samples: column k is the value at sample_times()[k] (one copy).");
  py::class_<VectorLogger, LeafSystem>(m, "VectorLogger")
      .def(py::init<int, double, double>(), py::arg("size"), py::arg("publish_period"),
           py::arg("offset") = 0.0)
      .def(py::init<int>(), py::arg("size"))
      .def("size", &VectorLogger::size)
      .def("is_periodic", &VectorLogger::is_periodic)
      .def("publish_period", &VectorLogger::publish_period)
      .def("GetLog", &VectorLogger::GetLog, py::arg("context"), py::return_value_policy::reference,
           py::keep_alive<0, 2>())
      .def(
          "TakeLog",
          [](const VectorLogger& logger, const Context& context) {
            // The Log moves into a capsule both arrays keep alive: they own the samples (nothing
            // else holds them, so no later AdvanceTo can move or change them) and no byte is
            // copied.
            auto* owned = new VectorLogger::Log(logger.TakeLog(context));
            py::capsule base(owned, [](void* p) { delete static_cast<VectorLogger::Log*>(p); });
            const auto n = static_cast<py::ssize_t>(owned->num_samples());
            const auto size = static_cast<py::ssize_t>(owned->size());
            constexpr auto kDouble = static_cast<py::ssize_t>(sizeof(double));
            py::array_t<double> times({n}, {kDouble}, owned->sample_times().data(), base);
            py::array_t<double> data({size, n}, {kDouble, kDouble * size}, owned->data().data(),
                                     base);
            return py::make_tuple(times, data);
          },
          py::arg("context"),
          "(sample_times, data) without a copy: the samples move out of the context's log into "
          "the two numpy arrays (data size × num_samples, Fortran order), which own them; the "
          "log is empty afterwards and logging goes on.")
      .def("ClearLog", &VectorLogger::ClearLog, py::arg("context"))
      .def("ReserveLog", &VectorLogger::ReserveLog, py::arg("context"), py::arg("num_samples"))
      .def("WriteCsv",
           py::overload_cast<const Context&, const std::string&, const std::vector<std::string>&>(
               &VectorLogger::WriteCsv, py::const_),
           py::arg("context"), py::arg("path"), py::arg("column_names"))
      .def("WriteCsv",
           py::overload_cast<const Context&, const std::string&>(&VectorLogger::WriteCsv,
                                                                 py::const_),
           py::arg("context"), py::arg("path"));
}

}  // namespace dac::python
