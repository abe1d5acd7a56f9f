#pragma once
// Sources and a diagram for the visualization tests: every input of the Visualizer comes from a
// block whose output is an exact function of time, so a frame can be checked against its t.

#include <memory>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"
#include "dac/systems/visualization/visualizer.h"

namespace dac::visualization::test {

inline std::string ModelPath(const std::string& file) {
  return std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/" + file;
}

/// y = scale·(1, 2, …, size)·t.
class Ramp final : public systems::LeafSystem {
 public:
  Ramp(int size, double scale)
      : scale_(scale),
        y_(DeclareVectorOutputPort("y", size,
                                   [this](const systems::Context& c, Eigen::VectorXd* y) {
                                     for (Eigen::Index i = 0; i < y->size(); ++i) {
                                       (*y)[i] = scale_ * static_cast<double>(i + 1) * c.get_time();
                                     }
                                   })) {}
  const systems::OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  static double Value(double scale, int i, double t) {
    return scale * static_cast<double>(i + 1) * t;
  }

 private:
  double scale_;
  systems::OutputPortOf<Eigen::VectorXd> y_;
};

/// q_i = 0.1·(i + 1)·t, v = 0.
class RampState final : public systems::LeafSystem {
 public:
  explicit RampState(int n)
      : y_(DeclareAbstractOutputPort<multibody::RobotState>(
            "state", multibody::RobotState{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)},
            [](const systems::Context& c, multibody::RobotState* s) {
              for (Eigen::Index i = 0; i < s->q.size(); ++i) {
                s->q[i] = Ramp::Value(0.1, static_cast<int>(i), c.get_time());
              }
            })) {}
  const systems::OutputPortOf<multibody::RobotState>& get_output_port() const { return y_; }

 private:
  systems::OutputPortOf<multibody::RobotState> y_;
};

/// A field over a fixed cloud whose frame is translated by (step·⌊t / hold⌋, 0, 0): the cloud
/// (in the world) changes every `hold` seconds; step = 0 keeps it still. SetFrameMotion is O(1)
/// and allocates nothing, so this source can run in a real-time tick.
class SteppedField final : public systems::LeafSystem {
 public:
  SteppedField(const constraints::ImplicitField& field, double hold, double step)
      : hold_(hold),
        step_(step),
        y_(DeclareAbstractOutputPort<constraints::ImplicitField>(
            "field", field, [this](const systems::Context& c, constraints::ImplicitField* f) {
              constraints::FrameMotion motion;
              motion.translation.x() = step_ * std::floor(c.get_time() / hold_ + 1e-9);
              f->SetFrameMotion(motion);
            })) {}
  const systems::OutputPortOf<constraints::ImplicitField>& get_output_port() const { return y_; }

 private:
  double hold_;
  double step_;
  systems::OutputPortOf<constraints::ImplicitField> y_;
};

/// A blob of points around `centre` (a 3×3×3 block at 1 mm spacing).
inline constraints::ImplicitField BlobField(
    const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  Eigen::Matrix3Xd points(3, 27);
  int k = 0;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      for (int l = -1; l <= 1; ++l) points.col(k++) = centre + 0.001 * Eigen::Vector3d(i, j, l);
    }
  }
  return constraints::ImplicitField(constraints::PointCloud(points), {});
}

struct VisualizerDiagram {
  std::unique_ptr<systems::Diagram> diagram;
  Visualizer* visualizer = nullptr;
};

/// Ramps into every input of a Visualizer of n joints: tool = 1·(1,2,3)t, force = 2·(1,2,3)t,
/// level_set = 3t, engaged = 1 while t ≥ 0.5 (a step), clearance = 4t; the field is SteppedField.
inline VisualizerDiagram MakeVisualizerDiagram(int n, const VisualizerOptions& options,
                                               const constraints::ImplicitField& field,
                                               double cloud_hold, double cloud_step) {
  systems::DiagramBuilder builder;
  auto* state = builder.AddNamedSystem<RampState>("state", n);
  auto* tool = builder.AddNamedSystem<Ramp>("tool", 3, 1.0);
  auto* force = builder.AddNamedSystem<Ramp>("force", 3, 2.0);
  auto* level = builder.AddNamedSystem<Ramp>("level", 1, 3.0);
  auto* engaged = builder.AddNamedSystem<Ramp>("engaged", 1, 1.0);  // > 0.5 from t = 0.5
  auto* fields = builder.AddNamedSystem<SteppedField>("field", field, cloud_hold, cloud_step);
  auto* viz = builder.AddNamedSystem<Visualizer>("viz", n, options);
  builder.Connect(state->get_output_port(), viz->get_robot_state_input_port());
  builder.Connect(tool->get_output_port(), viz->get_tool_position_input_port());
  builder.Connect(force->get_output_port(), viz->get_user_force_input_port());
  builder.Connect(level->get_output_port(), viz->get_level_set_input_port());
  builder.Connect(engaged->get_output_port(), viz->get_engaged_input_port());
  builder.Connect(fields->get_output_port(), viz->get_field_input_port());
  if (options.with_clearance_input) {
    auto* clearance = builder.AddNamedSystem<Ramp>("clearance", 1, 4.0);
    builder.Connect(clearance->get_output_port(), viz->get_clearance_input_port());
  }
  VisualizerDiagram out;
  out.visualizer = viz;
  out.diagram = builder.Build("viz_diagram");
  return out;
}

}  // namespace dac::visualization::test
