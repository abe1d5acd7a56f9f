#pragma once
/// LeafSystem — a block that computes: it declares its state, parameters, ports, cache entries,
/// events and witness functions in its constructor, and implements its outputs (calc callbacks)
/// and, if it has continuous state, DoCalcTimeDerivatives.
///
/// Outputs are cache entries: computed on first use and kept until something they depend on
/// changes (declared with DependencyTicket; the default is every source).

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/framework/dependency_ticket.h"
#include "dac/systems/framework/event.h"
#include "dac/systems/framework/state.h"
#include "dac/systems/framework/system.h"

namespace dac::systems {

/// Handle of a resource a LeafSystem declared (LeafSystem::DeclareResource).
template <class T>
struct ResourceIndex {
  int index = -1;
};

/// A declared cache entry: its model value, how to compute it, and what it depends on.
/// A vector output declared with a member function also keeps that member (converted to one of
/// LeafSystem) and its object, so that an evaluation calls the block's code directly instead of
/// through `calc`.
struct CacheEntryDeclaration {
  std::string name;
  std::unique_ptr<AbstractValue> model;
  std::function<void(const Context&, AbstractValue*)> calc;
  Prerequisites prerequisites;
  const LeafSystem* vector_self = nullptr;
  void (LeafSystem::*vector_calc)(const Context&, Eigen::VectorXd*) const = nullptr;
};

class LeafSystem : public System {
 public:
  ~LeafSystem() override;

  int num_continuous_states() const final { return static_cast<int>(continuous_model_.size()); }
  bool HasDirectFeedthrough(int input, int output) const final;

  /// ẋ for this system's continuous state, written into `derivatives` (size num_continuous_states).
  void CalcTimeDerivatives(const Context& context,
                           Eigen::Ref<Eigen::VectorXd> derivatives) const final {
    DoCalcTimeDerivatives(context, derivatives);
  }
  void GetEvents(Context* context, EventCollection* events) const final;
  double CalcNextUpdateTime(const Context& context) const final;
  void ThrowIfAnyInputMissing(const Context& context) const final;
  void CloseResources(Context* context) const final;

  int num_discrete_state_groups() const { return static_cast<int>(discrete_model_.size()); }
  int num_abstract_states() const { return static_cast<int>(abstract_model_.size()); }
  int num_cache_entries() const { return static_cast<int>(cache_entries_.size()); }
  const CacheEntryDeclaration& cache_entry(int index) const { return *cache_entries_.at(index); }
  const std::vector<EventDeclaration>& events() const { return events_; }
  const std::vector<WitnessDeclaration>& witnesses() const { return witnesses_; }

  // --- resources ---------------------------------------------------------------------------
  int num_resources() const { return static_cast<int>(resources_.size()); }
  const std::string& resource_name(int index) const { return resources_.at(index).name; }
  bool IsResourceOpen(const Context& context, int index) const;
  /// The open resource in `context` (this block's context). Throws std::logic_error naming the
  /// block and the resource when it is not open: drivers open resources in their Initialize
  /// (System::OpenResources); nothing opens one on first use.
  template <class T>
  T& GetResource(const Context& context, ResourceIndex<T> index) const {
    if (&context.system() != this || !IsResourceOpen(context, index.index)) {
      ThrowResourceNotOpen(context, index.index);
    }
    return *static_cast<T*>(context.resources_[static_cast<size_t>(index.index)].get());
  }

 protected:
  LeafSystem() = default;

  virtual void DoCalcTimeDerivatives(const Context& context,
                                     Eigen::Ref<Eigen::VectorXd> derivatives) const;

  // --- state and parameters --------------------------------------------------------------------
  void DeclareContinuousState(const Eigen::VectorXd& initial_value);
  void DeclareContinuousState(int size) { DeclareContinuousState(Eigen::VectorXd::Zero(size)); }
  /// Returns the group index.
  int DeclareDiscreteState(const Eigen::VectorXd& initial_value);
  int DeclareDiscreteState(int size) { return DeclareDiscreteState(Eigen::VectorXd::Zero(size)); }
  int DeclareAbstractState(std::unique_ptr<AbstractValue> initial_value);
  template <class T>
  int DeclareAbstractState(const T& initial_value) {
    return DeclareAbstractState(MakeValue<T>(initial_value));
  }
  int DeclareNumericParameter(const Eigen::VectorXd& default_value);
  int DeclareAbstractParameter(std::unique_ptr<AbstractValue> default_value);
  template <class T>
  int DeclareAbstractParameter(const T& default_value) {
    return DeclareAbstractParameter(MakeValue<T>(default_value));
  }
  /// An OS resource (socket, file, device) this block holds per context. `open` makes it from
  /// the block's context when a driver starts (System::OpenResources: Simulator::Initialize and
  /// RealtimeExecutor::Initialize call it before the initialization events); it is closed by
  /// System::CloseResources or with the context. A cloned context starts with it closed, and
  /// opening it there makes a new one (which fails, naming the block, where the resource is
  /// exclusive, e.g. a fixed UDP port the original still holds). `name` appears in errors.
  template <class T>
  ResourceIndex<T> DeclareResource(std::string name,
                                   std::function<std::unique_ptr<T>(const Context&)> open) {
    return ResourceIndex<T>{AddResource(
        std::move(name), [open = std::move(open)](const Context& context) -> std::shared_ptr<void> {
          return std::shared_ptr<T>(open(context));
        })};
  }
  /// Per-context workspace: mutable through a const Context, never invalidates anything; a
  /// cloned context starts from the declared model value.
  template <class T>
  int DeclareScratch(const T& model) {
    scratch_model_.push_back(MakeValue<T>(model));
    return static_cast<int>(scratch_model_.size()) - 1;
  }

  // --- ports -----------------------------------------------------------------------------------
  InputPortOf<Eigen::VectorXd> DeclareVectorInputPort(std::string name, int size);
  template <class T>
  InputPortOf<T> DeclareAbstractInputPort(std::string name, const T& model_value) {
    return InputPortOf<T>(
        AddInputPort(std::move(name), PortDataType::kAbstract, -1, MakeValue<T>(model_value)));
  }

  /// calc: void(const Context&, Eigen::VectorXd* out), `out` already of size `size`.
  template <class Calc>
  OutputPortOf<Eigen::VectorXd> DeclareVectorOutputPort(
      std::string name, int size, Calc calc,
      Prerequisites prerequisites = Prerequisites::AllSources()) {
    auto erased = [calc = std::move(calc)](const Context& context, AbstractValue* value) {
      calc(context, &value->get_mutable_value_unchecked<Eigen::VectorXd>());
    };
    return OutputPortOf<Eigen::VectorXd>(
        AddLeafOutput(std::move(name), PortDataType::kVector, size,
                      MakeValue<Eigen::VectorXd>(Eigen::VectorXd::Zero(size)), std::move(erased),
                      std::move(prerequisites)));
  }
  template <class MySystem>
  OutputPortOf<Eigen::VectorXd> DeclareVectorOutputPort(
      std::string name, int size, void (MySystem::*calc)(const Context&, Eigen::VectorXd*) const,
      Prerequisites prerequisites = Prerequisites::AllSources()) {
    const auto* self = static_cast<const MySystem*>(this);
    const OutputPort& port = DeclareVectorOutputPort(
        std::move(name), size,
        [self, calc](const Context& context, Eigen::VectorXd* out) { (self->*calc)(context, out); },
        std::move(prerequisites));
    // The direct call (self->*calc with calc converted to a LeafSystem member, no std::function)
    // when the LeafSystem base starts the object, so that `this` in the call is that base;
    // otherwise the lambda above (the conversion is valid then too, but UBSan's vptr check
    // rejects a call through it on an object whose LeafSystem base is not first).
    if (static_cast<const void*>(static_cast<const LeafSystem*>(self)) ==
        static_cast<const void*>(self)) {
      CacheEntryDeclaration& declaration = *cache_entries_[static_cast<size_t>(port.cache_index())];
      declaration.vector_self = this;
      declaration.vector_calc =
          static_cast<void (LeafSystem::*)(const Context&, Eigen::VectorXd*) const>(calc);
    }
    return OutputPortOf<Eigen::VectorXd>(port);
  }

  /// calc: void(const Context&, T* out), `out` a T that keeps its buffers between calls.
  template <class T, class Calc>
  OutputPortOf<T> DeclareAbstractOutputPort(
      std::string name, const T& model_value, Calc calc,
      Prerequisites prerequisites = Prerequisites::AllSources()) {
    auto erased = [calc = std::move(calc)](const Context& context, AbstractValue* value) {
      calc(context, &value->get_mutable_value_unchecked<T>());
    };
    return OutputPortOf<T>(AddLeafOutput(std::move(name), PortDataType::kAbstract, -1,
                                         MakeValue<T>(model_value), std::move(erased),
                                         std::move(prerequisites)));
  }
  template <class T, class MySystem>
  OutputPortOf<T> DeclareAbstractOutputPort(
      std::string name, const T& model_value, void (MySystem::*calc)(const Context&, T*) const,
      Prerequisites prerequisites = Prerequisites::AllSources()) {
    const auto* self = static_cast<const MySystem*>(this);
    return DeclareAbstractOutputPort<T>(
        std::move(name), model_value,
        [self, calc](const Context& context, T* out) { (self->*calc)(context, out); },
        std::move(prerequisites));
  }

  /// A cache entry that is not an output (work shared by several outputs). Returns its index,
  /// usable in DependencyTicket::cache_entry() and Context::EvalCacheEntry().
  template <class T, class Calc>
  int DeclareCacheEntry(std::string name, const T& model_value, Calc calc,
                        Prerequisites prerequisites = Prerequisites::AllSources()) {
    auto erased = [calc = std::move(calc)](const Context& context, AbstractValue* value) {
      calc(context, &value->get_mutable_value_unchecked<T>());
    };
    return AddCacheEntry(std::move(name), MakeValue<T>(model_value), std::move(erased),
                         std::move(prerequisites));
  }
  template <class T>
  static const T& EvalCache(const Context& context, int cache_index) {
    return context.EvalCacheEntry(cache_index).get_value_unchecked<T>();
  }

  /// The value at vector input `index` — get_input_port(index).Eval(context) without reaching
  /// through the port object when `context` is this block's own (the usual case in a calc);
  /// otherwise, or when the input has no value, the port's checked path and its messages.
  const Eigen::VectorXd& EvalVectorInput(const Context& context,
                                         const InputPortOf<Eigen::VectorXd>& port) const {
    return EvalVectorInput(context, port.get_index());
  }
  const Eigen::VectorXd& EvalVectorInput(const Context& context, int index) const {
    if (&context.system() == this) [[likely]] {
      if (const Eigen::VectorXd* value = context.TryEvalVectorInput(index)) [[likely]] {
        return *value;
      }
    }
    return EvalVectorInputSlow(context, index);
  }

  // --- events ----------------------------------------------------------------------------------
  void DeclarePeriodicDiscreteUpdateEvent(double period, double offset,
                                          DiscreteUpdateCallback update);
  void DeclarePeriodicUnrestrictedUpdateEvent(double period, double offset,
                                              UnrestrictedUpdateCallback update);
  /// The same, run only at the times `guard` says there is something to do (e.g. a new frame
  /// on an input): at the others no state is copied or committed, so nothing is invalidated.
  /// The guard must not depend on what the update would change but through the context.
  void DeclarePeriodicUnrestrictedUpdateEvent(double period, double offset,
                                              UnrestrictedUpdateCallback update, EventGuard guard);
  void DeclarePeriodicPublishEvent(double period, double offset, PublishCallback publish);
  void DeclarePerStepDiscreteUpdateEvent(DiscreteUpdateCallback update);
  void DeclarePerStepUnrestrictedUpdateEvent(UnrestrictedUpdateCallback update);
  void DeclarePerStepPublishEvent(PublishCallback publish);
  void DeclareInitializationDiscreteUpdateEvent(DiscreteUpdateCallback update);
  void DeclareInitializationUnrestrictedUpdateEvent(UnrestrictedUpdateCallback update);
  void DeclareInitializationPublishEvent(PublishCallback publish);
  /// A witness w(context); at a crossing in `direction` the simulator runs `event` (its action
  /// and callback; the trigger is set to kWitness).
  void DeclareWitnessFunction(std::string name, WitnessDirection direction,
                              std::function<double(const Context&)> function,
                              EventDeclaration event);
  static EventDeclaration UnrestrictedUpdate(UnrestrictedUpdateCallback update);
  static EventDeclaration Publish(PublishCallback publish);

 private:
  friend class internal::ContextBuilder;

  const OutputPort& AddLeafOutput(std::string name, PortDataType data_type, int size,
                                  std::unique_ptr<AbstractValue> model,
                                  std::function<void(const Context&, AbstractValue*)> calc,
                                  Prerequisites prerequisites);
  int AddCacheEntry(std::string name, std::unique_ptr<AbstractValue> model,
                    std::function<void(const Context&, AbstractValue*)> calc,
                    Prerequisites prerequisites);
  void AddEvent(EventDeclaration event);
  void AddEvent(EventTrigger trigger, double period, double offset, EventCallback callback);
  int AddResource(std::string name, std::function<std::shared_ptr<void>(const Context&)> open);
  [[noreturn]] void ThrowResourceNotOpen(const Context& context, int index) const;
  void DoOpenResources(Context* context, std::vector<std::pair<Context*, int>>* opened) const final;
  const Eigen::VectorXd& EvalVectorInputSlow(const Context& context, int index) const;
  bool CacheEntryDependsOnInput(int cache_index, int input, int depth) const;

  std::unique_ptr<Context> AllocateContext(const std::shared_ptr<internal::ContextTree>& tree,
                                           Context* parent, int* next_continuous_index) const final;
  void WriteDotBody(std::string* out, const std::string& prefix) const final;

  Eigen::VectorXd continuous_model_;
  std::vector<Eigen::VectorXd> discrete_model_;
  std::vector<std::unique_ptr<AbstractValue>> abstract_model_;
  std::vector<Eigen::VectorXd> numeric_parameter_model_;
  std::vector<std::unique_ptr<AbstractValue>> abstract_parameter_model_;
  std::vector<std::unique_ptr<AbstractValue>> scratch_model_;
  std::vector<std::unique_ptr<CacheEntryDeclaration>> cache_entries_;
  std::vector<EventDeclaration> events_;
  std::vector<WitnessDeclaration> witnesses_;
  struct ResourceDeclaration {
    std::string name;
    std::function<std::shared_ptr<void>(const Context&)> open;
  };
  std::vector<ResourceDeclaration> resources_;
};

}  // namespace dac::systems
