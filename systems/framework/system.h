#pragma once
/// System — the base of every block: a name, typed input and output ports, and a way to make
/// its Context. LeafSystem computes; Diagram composes. Systems are immutable once built: all
/// that changes lives in a Context.
///
/// A driver (Simulator, RealtimeExecutor) sees a system only through this interface: its
/// derivatives, its events and witnesses (GetEvents), its next update time, its inputs and its
/// resources. A Diagram answers each by asking its subsystems; no driver walks the tree itself.

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/event.h"
#include "dac/systems/framework/input_port.h"
#include "dac/systems/framework/output_port.h"

namespace dac::systems {

class Diagram;

/// A resource (socket, file) that could not be opened; names the block, the resource and the
/// cause (nested with std::throw_with_nested).
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class System {
 public:
  System(const System&) = delete;
  System& operator=(const System&) = delete;
  virtual ~System();

  const std::string& get_name() const { return name_; }
  /// Names must be unique within a diagram; set before adding the system to a builder.
  void set_name(std::string name);

  int num_input_ports() const { return static_cast<int>(inputs_.size()); }
  int num_output_ports() const { return static_cast<int>(outputs_.size()); }
  const InputPort& get_input_port(int index) const {
    if (index < 0 || index >= num_input_ports()) ThrowNoInputPort(index);
    return *inputs_[static_cast<size_t>(index)];
  }
  const OutputPort& get_output_port(int index) const {
    if (index < 0 || index >= num_output_ports()) ThrowNoOutputPort(index);
    return *outputs_[static_cast<size_t>(index)];
  }
  /// By name; throws listing the port names that exist.
  const InputPort& GetInputPort(std::string_view name) const;
  const OutputPort& GetOutputPort(std::string_view name) const;
  bool HasInputPort(std::string_view name) const;
  bool HasOutputPort(std::string_view name) const;

  /// A fresh context with default state, parameters and no fixed inputs (for a root system).
  std::unique_ptr<Context> CreateDefaultContext() const;

  /// Total number of continuous states (of all leaves, for a diagram).
  virtual int num_continuous_states() const = 0;
  /// True if output `output` can depend on input `input` without delay (algebraic loops).
  virtual bool HasDirectFeedthrough(int input, int output) const = 0;
  bool HasAnyDirectFeedthrough() const;
  virtual bool is_diagram() const { return false; }

  // --- what drivers use (a Diagram dispatches each to its subsystems) --------------------------
  /// ẋ of the continuous state of `context` (this system's context), written into `derivatives`
  /// (size num_continuous_states(); a diagram: each subsystem into its segment).
  virtual void CalcTimeDerivatives(const Context& context,
                                   Eigen::Ref<Eigen::VectorXd> derivatives) const = 0;
  /// Appends every leaf at or below this system, with its node of `context` (this system's), and
  /// the leaves' declared events and witness functions, depth first in subsystem order.
  virtual void GetEvents(Context* context, EventCollection* events) const = 0;
  /// The earliest time strictly after the context's time at which a periodic event at or below
  /// this system is due (+∞ without any).
  virtual double CalcNextUpdateTime(const Context& context) const = 0;
  /// Throws std::logic_error naming the first leaf input port below this system (in `context`)
  /// that is neither connected nor fixed.
  virtual void ThrowIfAnyInputMissing(const Context& context) const = 0;

  /// Opens, in `context` (this system's), every resource declared at or below this system that
  /// is not open yet (LeafSystem::DeclareResource). Drivers call it before the initialization
  /// events. On a failure the resources this call opened are closed again, and ResourceError
  /// names the block, the resource and the cause.
  void OpenResources(Context* context) const;
  /// Closes every open resource at or below this system in `context` (destroying the context
  /// does the same).
  virtual void CloseResources(Context* context) const = 0;

  /// The diagram this system belongs to, or nullptr.
  const Diagram* get_parent() const { return parent_; }
  /// Index of this system in its parent diagram, or -1.
  int get_index_in_parent() const { return index_in_parent_; }
  /// This system's node in the context of the root diagram it belongs to.
  const Context& GetMyContextFromRoot(const Context& root_context) const;
  Context& GetMyMutableContextFromRoot(Context* root_context) const;

  /// Graphviz DOT of this system (a diagram draws nested diagrams as clusters, ports labelled).
  std::string GetGraphvizString() const;

  /// Short class name (e.g. "Gain"), used for default names and in DOT.
  std::string GetTypeName() const;

 protected:
  System() = default;
  InputPort& AddInputPort(std::string name, PortDataType data_type, int size,
                          std::unique_ptr<AbstractValue> model);
  OutputPort& AddOutputPort(std::unique_ptr<OutputPort> port);
  void CheckUniquePortName(const std::string& name, bool input) const;

  friend class Diagram;
  friend class DiagramBuilder;
  friend class internal::ContextBuilder;

  // Context construction, in three passes driven by CreateDefaultContext().
  virtual std::unique_ptr<Context> AllocateContext(
      const std::shared_ptr<internal::ContextTree>& tree, Context* parent,
      int* next_continuous_index) const = 0;
  virtual void WriteDotBody(std::string* out, const std::string& prefix) const = 0;
  /// Opens what OpenResources opens, appending each (leaf context, resource index) it opened.
  virtual void DoOpenResources(Context* context,
                               std::vector<std::pair<Context*, int>>* opened) const = 0;

 private:
  [[noreturn]] void ThrowNoInputPort(int index) const;
  [[noreturn]] void ThrowNoOutputPort(int index) const;

  std::string name_;
  std::vector<std::unique_ptr<InputPort>> inputs_;
  std::vector<std::unique_ptr<OutputPort>> outputs_;
  const Diagram* parent_ = nullptr;
  int index_in_parent_ = -1;
};

}  // namespace dac::systems
