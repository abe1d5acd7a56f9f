#pragma once
/// Context — everything about a system that changes: time, continuous/discrete/abstract state,
/// parameters, fixed input values, cached outputs and per-block scratch space. Systems are
/// immutable after DiagramBuilder::Build(); a Context is made by System::CreateDefaultContext().
///
/// A diagram's context is a tree with one node per subsystem. The continuous state of the whole
/// tree is one contiguous vector (each leaf sees its segment), so the integrator reads and writes
/// it without copies. Every cached value knows, from lists computed once when the context is
/// made, which changes invalidate it: mutable access to state, a new time, a new fixed input.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/framework/value.h"

namespace dac::systems {

class System;
class LeafSystem;
class Diagram;
class State;

namespace internal {
struct ContextTree;
class ContextBuilder;
class Binder;
class InvalidationPlanner;
}  // namespace internal

class Context {
 public:
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  const System& system() const { return *system_; }
  bool is_root() const { return parent_ == nullptr; }
  bool is_diagram() const { return is_diagram_; }

  // --- time ---------------------------------------------------------------------------------
  double get_time() const;
  /// Sets the time of the whole tree; invalidates everything that depends on time.
  void SetTime(double time);

  // --- continuous state (this system's segment of the tree's contiguous vector) --------------
  int num_continuous_states() const { return xc_size_; }
  /// Where this system's segment starts in the root's contiguous continuous-state vector.
  int continuous_state_offset() const { return xc_start_; }
  Eigen::VectorBlock<const Eigen::VectorXd> get_continuous_state() const;
  /// Mutable access invalidates everything that depends on this segment.
  Eigen::VectorBlock<Eigen::VectorXd> get_mutable_continuous_state();
  void SetContinuousState(const Eigen::Ref<const Eigen::VectorXd>& xc);

  // --- discrete state (leaf) ------------------------------------------------------------------
  int num_discrete_state_groups() const { return static_cast<int>(discrete_.size()); }
  const Eigen::VectorXd& get_discrete_state(int group = 0) const;
  Eigen::VectorXd& get_mutable_discrete_state(int group = 0);
  void SetDiscreteState(int group, const Eigen::Ref<const Eigen::VectorXd>& value);

  // --- abstract state (leaf) ------------------------------------------------------------------
  int num_abstract_states() const { return static_cast<int>(abstract_.size()); }
  template <class T>
  const T& get_abstract_state(int index) const {
    return abstract_state_value(index).get_value<T>();
  }
  template <class T>
  T& get_mutable_abstract_state(int index) {
    return mutable_abstract_state_value(index).get_mutable_value<T>();
  }
  const AbstractValue& abstract_state_value(int index) const;
  AbstractValue& mutable_abstract_state_value(int index);

  // --- parameters (leaf) ----------------------------------------------------------------------
  int num_numeric_parameters() const { return static_cast<int>(numeric_parameters_.size()); }
  const Eigen::VectorXd& get_numeric_parameter(int index) const;
  Eigen::VectorXd& get_mutable_numeric_parameter(int index);
  template <class T>
  const T& get_abstract_parameter(int index) const {
    return abstract_parameter_value(index).get_value<T>();
  }
  template <class T>
  T& get_mutable_abstract_parameter(int index) {
    return mutable_abstract_parameter_value(index).get_mutable_value<T>();
  }
  const AbstractValue& abstract_parameter_value(int index) const;
  AbstractValue& mutable_abstract_parameter_value(int index);

  // --- scratch (leaf): per-block workspace, not state, never invalidates anything -------------
  template <class T>
  T& get_mutable_scratch(int index) const {
    return scratch_.at(index)->get_mutable_value<T>();
  }

  // --- whole-state copies (leaf), for update events -------------------------------------------
  void CopyStateTo(State* state) const;
  void SetStateFrom(const State& state);
  /// Copies time, state, parameters and fixed inputs from a context of the same system.
  void SetTimeStateAndParametersFrom(const Context& other);
  /// A new context with this one's time, state, parameters and fixed inputs; its scratch starts
  /// from the blocks' models and its resources are closed (a driver opens its own).
  std::unique_ptr<Context> Clone() const;

  // --- diagram contexts -----------------------------------------------------------------------
  int num_subcontexts() const { return static_cast<int>(children_.size()); }
  const Context& get_subcontext(int index) const { return *children_.at(index); }
  Context& get_mutable_subcontext(int index) { return *children_.at(index); }

  // --- cache ----------------------------------------------------------------------------------
  /// The value of cache entry `index` (an output port's or a declared one), computed if stale.
  const AbstractValue& EvalCacheEntry(int index) const {
    CacheSlot& slot = cache_[static_cast<size_t>(index)];
    if (!slot.valid) RecomputeCacheEntry(slot);
    return *slot.value;
  }
  bool is_cache_entry_valid(int index) const { return cache_.at(index).valid; }
  /// Marks every cached value in the tree stale (e.g. after an external change).
  void InvalidateAllCacheEntries();

  /// The value feeding input `index` of this (leaf) context, or nullptr when it has none.
  const AbstractValue* EvalInput(int index) const {
    const InputSlot& slot = inputs_[static_cast<size_t>(index)];
    if (slot.fixed != nullptr) return slot.fixed;
    if (CacheSlot* source = slot.source_slot) {
      if (!source->valid) RecomputeCacheEntry(*source);
      return source->value.get();
    }
    return nullptr;
  }
  /// The vector at input `index` of this (leaf) context; nullptr when the index is out of range,
  /// the input is not a vector port, or it has no value (callers then take the checked path).
  const Eigen::VectorXd* TryEvalVectorInput(int index) const {
    if (static_cast<size_t>(index) >= inputs_.size()) return nullptr;
    const InputSlot& slot = inputs_[static_cast<size_t>(index)];
    if (slot.fixed == nullptr) {
      if (CacheSlot* source = slot.source_slot; source != nullptr && !source->valid) {
        RecomputeCacheEntry(*source);
      }
    }
    return slot.vector;
  }
  /// Fixes input `index` of this context to a value (copied); invalidates its dependents.
  void FixInputValue(int index, const AbstractValue& value);
  /// The same for a vector input, copying into the existing value (no allocation once sized).
  void FixInputVector(int index, const Eigen::VectorXd& value);
  bool has_input_value(int index) const;

 private:
  friend class internal::ContextBuilder;
  friend class internal::Binder;
  friend class internal::InvalidationPlanner;
  friend class System;
  friend class LeafSystem;
  friend class Diagram;
  friend class InputPort;

  using VectorCalc = void (LeafSystem::*)(const Context&, Eigen::VectorXd*) const;
  struct CacheSlot {
    std::unique_ptr<AbstractValue> value;
    /// A vector output's member-function calc, called directly (self->*vector_calc); else null
    /// and the declaration's `calc` runs.
    const LeafSystem* vector_self = nullptr;
    VectorCalc vector_calc = nullptr;
    Eigen::VectorXd* vector_value = nullptr;  ///< the vector inside `value`, with vector_calc
    const std::function<void(const Context&, AbstractValue*)>* calc = nullptr;
    const Context* owner = nullptr;
    bool valid = false;
    /// Every cache entry this one depends on, dependencies first (fixed when the context is
    /// made): a stale entry brings these up to date in order instead of recursing.
    std::vector<CacheSlot*> upstream;
  };
  struct InputSlot {
    const Context* source = nullptr;  ///< the leaf context whose cache entry feeds this input
    int source_cache = -1;
    CacheSlot* source_slot = nullptr;            ///< &source->cache_[source_cache], or nullptr
    bool is_vector = false;                      ///< the port carries an Eigen::VectorXd
    const AbstractValue* fixed = nullptr;        ///< a fixed value (owned here or by a diagram)
    std::unique_ptr<AbstractValue> owned_fixed;  ///< set by FixInputValue
    Eigen::VectorXd* owned_vector = nullptr;     ///< the vector inside owned_fixed, if it is one
    /// A vector input's value, behind `fixed` if set, else behind `source_slot`; nullptr when
    /// neither holds an Eigen::VectorXd (kept by UpdateVectorView whenever either changes).
    const Eigen::VectorXd* vector = nullptr;
    std::vector<bool*> dependents;  ///< entries invalidated when a fixed value changes
    std::vector<std::pair<Context*, int>> forwards;  ///< diagram inputs: the leaf inputs they feed
  };

  explicit Context(const System* system) : system_(system) {}
  static void RecomputeCacheEntry(CacheSlot& slot);
  void AfterFixedInputChange(InputSlot& slot);
  static void UpdateVectorView(InputSlot& slot);
  static void Invalidate(const std::vector<bool*>& flags) {
    for (bool* flag : flags) *flag = false;
  }
  Context& root();
  const Context& root() const;

  const System* system_;
  Context* parent_ = nullptr;
  bool is_diagram_ = false;
  std::shared_ptr<internal::ContextTree> tree_;
  std::vector<std::unique_ptr<Context>> children_;

  int xc_start_ = 0;
  int xc_size_ = 0;
  std::vector<Eigen::VectorXd> discrete_;
  std::vector<std::unique_ptr<AbstractValue>> abstract_;
  std::vector<Eigen::VectorXd> numeric_parameters_;
  std::vector<std::unique_ptr<AbstractValue>> abstract_parameters_;
  mutable std::vector<CacheSlot> cache_;
  mutable std::vector<std::unique_ptr<AbstractValue>> scratch_;
  std::vector<InputSlot> inputs_;

  // Invalidation lists (computed once by the context builder).
  std::vector<bool*> xc_dependents_;
  std::vector<bool*> xd_dependents_;
  std::vector<bool*> xa_dependents_;
  std::vector<bool*> parameter_dependents_;
  /// Resources (LeafSystem::DeclareResource), null while closed; declared last so that they are
  /// closed first when the context is destroyed.
  std::vector<std::shared_ptr<void>> resources_;
};

namespace internal {
/// Storage shared by every node of one context tree.
struct ContextTree {
  double time = 0.0;
  Eigen::VectorXd continuous_state;
  std::vector<bool*> time_dependents;
  std::vector<bool*> all_cache_flags;
};
}  // namespace internal

}  // namespace dac::systems
