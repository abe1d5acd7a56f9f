#include "dac/systems/control/field_at_tool_sampler.h"

#include <stdexcept>
#include <string>

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;

namespace {
int CheckedJoints(int n) {
  if (n < 1) {
    throw std::invalid_argument("FieldAtToolSampler: num_joints must be >= 1, got " +
                                std::to_string(n));
  }
  return n;
}
}  // namespace

FieldAtToolSampler::FieldAtToolSampler(int num_joints)
    : dynamics_(DeclareAbstractInputPort("dynamics",
                                         multibody::RobotDynamics(CheckedJoints(num_joints)))),
      field_(DeclareAbstractInputPort("field", MakeEmptyImplicitField())),
      field_at_tool_(DeclareAbstractOutputPort<FieldAtTool>(
          "field_at_tool", FieldAtTool{},
          [this](const Context& context, FieldAtTool* out) {
            SampleFieldAt(field_.Eval(context), dynamics_.Eval(context).tool_position, out);
          },
          {DependencyTicket::input(dynamics_), DependencyTicket::input(field_)})),
      level_set_(
          DeclareVectorOutputPort("level_set", 1,
                                  [this](const Context& context, Eigen::VectorXd* out) {
                                    (*out)(0) = field_at_tool_.Eval(context).f;
                                  },
                                  {DependencyTicket::cache_entry(field_at_tool_->cache_index())})),
      nominal_level_(DeclareVectorOutputPort(
          "nominal_level", 1,
          [this](const Context& context, Eigen::VectorXd* out) {
            const constraints::ImplicitField& field = field_.Eval(context);
            // + 0.0 exactly when the threshold does not move: the level is then f, bit for bit.
            (*out)(0) =
                field_at_tool_.Eval(context).f + (field.nominal_threshold() - field.threshold());
          },
          {DependencyTicket::cache_entry(field_at_tool_->cache_index()),
           DependencyTicket::input(field_)})) {}

}  // namespace dac::control
