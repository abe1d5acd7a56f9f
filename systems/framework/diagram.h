#pragma once
/// Diagram — a system made of subsystems (leaves or other diagrams) whose ports are connected.
/// Its input ports feed subsystem inputs; its output ports forward subsystem outputs. Built by
/// DiagramBuilder, which validates every connection and the whole graph: Build() makes a plain
/// Diagram; a class that is a diagram of its own (a controller composed of blocks) derives from
/// Diagram and, in its constructor, fills itself with DiagramBuilder::BuildInto(this). The
/// semantics (ports, events, derivatives) stay the framework's: the overrides are final.

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/system.h"

namespace dac::systems {

class Diagram : public System {
 public:
  ~Diagram() override;

  int num_subsystems() const { return static_cast<int>(subsystems_.size()); }
  const System& get_subsystem(int index) const { return *subsystems_.at(index); }
  /// Throws listing the subsystem names when there is none of that name.
  const System& GetSubsystemByName(std::string_view name) const;
  bool HasSubsystemNamed(std::string_view name) const;

  /// The context of `subsystem` (a descendant, at any depth) inside this diagram's `context`.
  const Context& GetSubsystemContext(const System& subsystem, const Context& context) const;
  Context& GetMutableSubsystemContext(const System& subsystem, Context* context) const;

  /// Every leaf below this diagram, depth first, in the order of their contexts.
  std::vector<const LeafSystem*> GetLeafSystems() const;

  int num_continuous_states() const final;
  bool HasDirectFeedthrough(int input, int output) const final;
  bool is_diagram() const final { return true; }

  // Each asks the subsystems in order, with their subcontexts of `context`.
  void CalcTimeDerivatives(const Context& context,
                           Eigen::Ref<Eigen::VectorXd> derivatives) const final;
  void GetEvents(Context* context, EventCollection* events) const final;
  double CalcNextUpdateTime(const Context& context) const final;
  void ThrowIfAnyInputMissing(const Context& context) const final;
  void CloseResources(Context* context) const final;

  struct Connection {
    int source_subsystem;
    int source_output;
    int destination_subsystem;
    int destination_input;
  };
  const std::vector<Connection>& connections() const { return connections_; }

 protected:
  /// An empty diagram, for a derived class to fill with DiagramBuilder::BuildInto(this).
  Diagram() = default;

 private:
  friend class DiagramBuilder;
  friend class internal::ContextBuilder;
  friend class internal::Binder;

  struct FixedInput {
    int subsystem;
    int input;
    std::unique_ptr<AbstractValue> value;
  };

  std::unique_ptr<Context> AllocateContext(const std::shared_ptr<internal::ContextTree>& tree,
                                           Context* parent, int* next_continuous_index) const final;
  void WriteDotBody(std::string* out, const std::string& prefix) const final;
  void DoOpenResources(Context* context, std::vector<std::pair<Context*, int>>* opened) const final;
  void CheckOwnContext(const Context& context, const char* function) const;
  void CollectLeaves(std::vector<const LeafSystem*>* leaves) const;
  /// The context of `subsystem`, a descendant, inside this diagram's `context`.
  Context& Descend(const System& subsystem, Context* context) const;

  std::vector<std::unique_ptr<System>> subsystems_;
  std::vector<Connection> connections_;
  std::vector<std::vector<std::pair<int, int>>> exported_inputs_;  // (subsystem, input)
  std::vector<std::pair<int, int>> exported_outputs_;              // (subsystem, output)
  std::vector<FixedInput> fixed_inputs_;
};

}  // namespace dac::systems
