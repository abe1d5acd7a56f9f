#pragma once
/// DiagramBuilder — adds systems, connects ports, exports diagram ports and builds a Diagram.
/// Every mistake is reported where it is made, naming both systems, ports, types and sizes:
/// size or type mismatch, vector-to-abstract, an input connected twice, a system from another
/// builder; and at Build(): an input left unconnected (and not exported or fixed), duplicate
/// names, an algebraic loop (listed hop by hop).

#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/framework/diagram.h"

namespace dac::systems {

class DiagramBuilder {
 public:
  DiagramBuilder() = default;
  DiagramBuilder(const DiagramBuilder&) = delete;
  DiagramBuilder& operator=(const DiagramBuilder&) = delete;
  ~DiagramBuilder();

  /// Takes ownership; a system without a name gets "<Type>_<n>". Returns the raw pointer.
  template <class S>
  S* AddSystem(std::unique_ptr<S> system) {
    S* raw = system.get();
    AddSystemImpl(std::unique_ptr<System>(std::move(system)));
    return raw;
  }
  template <class S, class... Args>
  S* AddSystem(Args&&... args) {
    return AddSystem(std::make_unique<S>(std::forward<Args>(args)...));
  }
  template <class S, class... Args>
  S* AddNamedSystem(std::string name, Args&&... args) {
    auto system = std::make_unique<S>(std::forward<Args>(args)...);
    system->set_name(std::move(name));
    return AddSystem(std::move(system));
  }

  void Connect(const OutputPort& source, const InputPort& destination);
  /// Typed ports: a type mismatch does not compile.
  template <class T>
  void Connect(const OutputPortOf<T>& source, const InputPortOf<T>& destination) {
    Connect(source.port(), destination.port());
  }
  template <class T, class U>
  void Connect(const OutputPortOf<T>& source, const InputPortOf<U>& destination) = delete;

  /// Makes `input` an input port of the diagram; returns the diagram port index.
  int ExportInput(const InputPort& input, std::string name = "");
  /// Feeds another subsystem input from an already exported diagram input.
  void ConnectToExportedInput(int diagram_input, const InputPort& input);
  /// Makes `output` an output port of the diagram; returns the diagram port index.
  int ExportOutput(const OutputPort& output, std::string name = "");
  /// The subsystem output exported as `name` so far, or null: what a function that extends a
  /// diagram before Build (e.g. visualization::AddVisualizer) connects to.
  const OutputPort* FindExportedOutput(std::string_view name) const;

  /// Gives an input a fixed value in every context of the built diagram.
  void FixInput(const InputPort& input, const AbstractValue& value);
  void FixInput(const InputPort& input, const Eigen::VectorXd& value);
  template <class T, std::enable_if_t<!std::is_base_of_v<AbstractValue, T> &&
                                          !std::is_base_of_v<Eigen::EigenBase<T>, T>,
                                      int> = 0>
  void FixInput(const InputPort& input, const T& value) {
    FixInput(input, Value<T>(value));
  }
  template <class Derived, std::enable_if_t<!std::is_same_v<Derived, Eigen::VectorXd>, int> = 0>
  void FixInput(const InputPort& input, const Eigen::MatrixBase<Derived>& value) {
    FixInput(input, Eigen::VectorXd(value));
  }

  bool IsConnectedOrExported(const InputPort& input) const;
  int num_systems() const { return static_cast<int>(systems_.size()); }

  /// Validates and builds. The builder is empty afterwards.
  std::unique_ptr<Diagram> Build(std::string name = "diagram");
  /// Validates and builds into `diagram`, an empty Diagram (a derived class's `this`, in its
  /// constructor; its name is its own). The builder is empty afterwards.
  void BuildInto(Diagram* diagram);

 private:
  void AddSystemImpl(std::unique_ptr<System> system);
  int IndexOf(const System& system, const char* function, const std::string& what) const;
  void CheckInputFree(const InputPort& input, const char* function) const;
  void CheckNoAlgebraicLoop(const std::string& name) const;

  std::vector<std::unique_ptr<System>> systems_;
  std::vector<Diagram::Connection> connections_;
  struct ExportedInput {
    std::string name;
    std::vector<std::pair<int, int>> targets;
  };
  std::vector<ExportedInput> exported_inputs_;
  struct ExportedOutput {
    std::string name;
    int subsystem;
    int output;
  };
  std::vector<ExportedOutput> exported_outputs_;
  struct Fixed {
    int subsystem;
    int input;
    std::unique_ptr<AbstractValue> value;
  };
  std::vector<Fixed> fixed_;
};

}  // namespace dac::systems
