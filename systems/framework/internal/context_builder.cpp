#include "dac/systems/framework/internal/context_builder.h"

#include <algorithm>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::systems::internal {

namespace {

using Endpoint = std::pair<const Context*, int>;  // a leaf context and one of its cache entries

Endpoint ResolveOutput(const System& system, int output, const Context& context) {
  const OutputPort& port = system.get_output_port(output);
  if (!system.is_diagram()) return {&context, port.cache_index()};
  const auto& diagram = static_cast<const Diagram&>(system);
  const int sub = port.forwarded_subsystem();
  return ResolveOutput(diagram.get_subsystem(sub), port.forwarded_port()->get_index(),
                       context.get_subcontext(sub));
}

}  // namespace

std::unique_ptr<Context> ContextBuilder::NewNode(const System& system,
                                                 const std::shared_ptr<ContextTree>& tree,
                                                 Context* parent) {
  std::unique_ptr<Context> node(new Context(&system));
  node->tree_ = tree;
  node->parent_ = parent;
  node->inputs_.resize(static_cast<size_t>(system.num_input_ports()));
  for (int i = 0; i < system.num_input_ports(); ++i) {
    node->inputs_[static_cast<size_t>(i)].is_vector =
        system.get_input_port(i).get_data_type() == PortDataType::kVector;
  }
  return node;
}

// Leaf inputs fed by a connection or a builder-fixed value, through any depth of nesting.
class Binder {
 public:
  static void BindSource(const System& system, int input, Context& context, Endpoint source) {
    if (!system.is_diagram()) {
      Context::InputSlot& slot = context.inputs_[static_cast<size_t>(input)];
      slot.source = source.first;
      slot.source_cache = source.second;
      slot.source_slot = &source.first->cache_[static_cast<size_t>(source.second)];
      slot.fixed = nullptr;
      Context::UpdateVectorView(slot);
      return;
    }
    const auto& diagram = static_cast<const Diagram&>(system);
    for (const auto& [sub, sub_input] : diagram.exported_inputs_[static_cast<size_t>(input)]) {
      BindSource(diagram.get_subsystem(sub), sub_input, context.get_mutable_subcontext(sub),
                 source);
    }
  }
  static void BindFixed(const System& system, int input, Context& context,
                        const AbstractValue* value) {
    if (!system.is_diagram()) {
      Context::InputSlot& slot = context.inputs_[static_cast<size_t>(input)];
      slot.fixed = value;
      slot.source = nullptr;
      slot.source_slot = nullptr;
      Context::UpdateVectorView(slot);
      return;
    }
    const auto& diagram = static_cast<const Diagram&>(system);
    for (const auto& [sub, sub_input] : diagram.exported_inputs_[static_cast<size_t>(input)]) {
      BindFixed(diagram.get_subsystem(sub), sub_input, context.get_mutable_subcontext(sub), value);
    }
  }
  static void CollectLeafInputs(const System& system, int input, Context& context,
                                std::vector<std::pair<Context*, int>>* out) {
    if (!system.is_diagram()) {
      out->emplace_back(&context, input);
      return;
    }
    const auto& diagram = static_cast<const Diagram&>(system);
    for (const auto& [sub, sub_input] : diagram.exported_inputs_[static_cast<size_t>(input)]) {
      CollectLeafInputs(diagram.get_subsystem(sub), sub_input, context.get_mutable_subcontext(sub),
                        out);
    }
  }
};

void ContextBuilder::Wire(const System& system, Context& context) {
  if (!system.is_diagram()) return;
  const auto& diagram = static_cast<const Diagram&>(system);
  for (int s = 0; s < diagram.num_subsystems(); ++s) {
    Wire(diagram.get_subsystem(s), context.get_mutable_subcontext(s));
  }
  for (const Diagram::Connection& c : diagram.connections()) {
    const Endpoint source =
        ResolveOutput(diagram.get_subsystem(c.source_subsystem), c.source_output,
                      context.get_subcontext(c.source_subsystem));
    Binder::BindSource(diagram.get_subsystem(c.destination_subsystem), c.destination_input,
                       context.get_mutable_subcontext(c.destination_subsystem), source);
  }
  for (const auto& fixed : diagram.fixed_inputs_) {
    Binder::BindFixed(diagram.get_subsystem(fixed.subsystem), fixed.input,
                      context.get_mutable_subcontext(fixed.subsystem), fixed.value.get());
  }
}

namespace {

void CollectLeafContexts(Context& context, std::vector<Context*>* leaves) {
  if (!context.is_diagram()) {
    leaves->push_back(&context);
    return;
  }
  for (int i = 0; i < context.num_subcontexts(); ++i) {
    CollectLeafContexts(context.get_mutable_subcontext(i), leaves);
  }
}

}  // namespace

// The invalidation graph: nodes are the cache entries of every leaf; an edge a → b says b must
// be cleared when a is. Each source of change gets the closure of its direct dependents.
class InvalidationPlanner {
 public:
  explicit InvalidationPlanner(Context& root) {
    CollectLeafContexts(root, &leaves_);
    for (Context* leaf : leaves_) {
      first_node_[leaf] = static_cast<int>(flags_.size());
      for (auto& slot : leaf->cache_) {
        flags_.push_back(&slot.valid);
        slots_.push_back(&slot);
      }
    }
    adjacency_.resize(flags_.size());
    eager_adjacency_.resize(flags_.size());
    for (Context* leaf : leaves_) {
      const auto& system = static_cast<const LeafSystem&>(leaf->system());
      for (int e = 0; e < system.num_cache_entries(); ++e) {
        const Prerequisites& pre = system.cache_entry(e).prerequisites;
        const int node = Node(leaf, e);
        for (int c : pre.cache_entries) {
          adjacency_[static_cast<size_t>(Node(leaf, c))].push_back(node);
          eager_adjacency_[static_cast<size_t>(Node(leaf, c))].push_back(node);
        }
        for (int i = 0; i < system.num_input_ports(); ++i) {
          if (!pre.DependsOnInput(i)) continue;
          const Context::InputSlot& slot = leaf->inputs_[static_cast<size_t>(i)];
          if (slot.source != nullptr) {
            const auto source = static_cast<size_t>(Node(slot.source, slot.source_cache));
            adjacency_[source].push_back(node);
            if (!pre.ReadsInputOnDemand(i)) eager_adjacency_[source].push_back(node);
          }
        }
      }
    }
  }

  void Plan(ContextTree* tree) {
    std::vector<int> time_sources;
    for (Context* leaf : leaves_) {
      const auto& system = static_cast<const LeafSystem&>(leaf->system());
      std::vector<int> xc, xd, xa, params;
      std::vector<std::vector<int>> inputs(static_cast<size_t>(system.num_input_ports()));
      for (int e = 0; e < system.num_cache_entries(); ++e) {
        const Prerequisites& pre = system.cache_entry(e).prerequisites;
        const int node = Node(leaf, e);
        if (pre.time) time_sources.push_back(node);
        if (pre.continuous_state) xc.push_back(node);
        if (pre.discrete_state) xd.push_back(node);
        if (pre.abstract_state) xa.push_back(node);
        if (pre.parameters) params.push_back(node);
        for (int i = 0; i < system.num_input_ports(); ++i) {
          if (pre.DependsOnInput(i)) inputs[static_cast<size_t>(i)].push_back(node);
        }
      }
      leaf->xc_dependents_ = Closure(xc);
      leaf->xd_dependents_ = Closure(xd);
      leaf->xa_dependents_ = Closure(xa);
      leaf->parameter_dependents_ = Closure(params);
      for (size_t i = 0; i < inputs.size(); ++i) leaf->inputs_[i].dependents = Closure(inputs[i]);
    }
    tree->time_dependents = Closure(time_sources);
    tree->all_cache_flags = flags_;
  }

  /// Each entry's transitive prerequisites, dependencies first (depth-first post-order on the
  /// reversed graph), so that a stale entry updates them in order without recursion. Inputs
  /// read on demand (DependencyTicket::input_on_demand) are left out: their sources are computed
  /// when the calc reads them.
  void PlanUpstream() {
    std::vector<std::vector<int>> reverse(eager_adjacency_.size());
    for (size_t from = 0; from < eager_adjacency_.size(); ++from) {
      for (int to : eager_adjacency_[from])
        reverse[static_cast<size_t>(to)].push_back(static_cast<int>(from));
    }
    std::vector<int> mark(adjacency_.size(), -1);
    for (size_t node = 0; node < adjacency_.size(); ++node) {
      std::vector<Context::CacheSlot*>& order = slots_[node]->upstream;
      order.clear();
      // Iterative post-order: (node, next child index).
      std::vector<std::pair<int, size_t>> stack{{static_cast<int>(node), 0}};
      mark[node] = static_cast<int>(node);
      while (!stack.empty()) {
        auto& [current, child] = stack.back();
        const auto& parents = reverse[static_cast<size_t>(current)];
        if (child < parents.size()) {
          const int next = parents[child++];
          if (mark[static_cast<size_t>(next)] != static_cast<int>(node)) {
            mark[static_cast<size_t>(next)] = static_cast<int>(node);
            stack.emplace_back(next, 0);
          }
        } else {
          if (current != static_cast<int>(node))
            order.push_back(slots_[static_cast<size_t>(current)]);
          stack.pop_back();
        }
      }
    }
  }

  /// A diagram context's continuous-state list is the union of its leaves'.
  void PlanDiagram(Context& context) {
    if (!context.is_diagram()) return;
    std::vector<Context*> leaves;
    CollectLeafContexts(context, &leaves);
    std::vector<bool*> all;
    for (Context* leaf : leaves) {
      all.insert(all.end(), leaf->xc_dependents_.begin(), leaf->xc_dependents_.end());
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    context.xc_dependents_ = std::move(all);
    for (int i = 0; i < context.num_subcontexts(); ++i) {
      PlanDiagram(context.get_mutable_subcontext(i));
    }
  }

 private:
  int Node(const Context* leaf, int entry) const { return first_node_.at(leaf) + entry; }

  std::vector<bool*> Closure(const std::vector<int>& sources) {
    ++stamp_;
    if (visited_.size() != flags_.size()) visited_.assign(flags_.size(), 0);
    std::vector<int> stack(sources.begin(), sources.end());
    std::vector<bool*> out;
    while (!stack.empty()) {
      const int node = stack.back();
      stack.pop_back();
      if (visited_[static_cast<size_t>(node)] == stamp_) continue;
      visited_[static_cast<size_t>(node)] = stamp_;
      out.push_back(flags_[static_cast<size_t>(node)]);
      for (int next : adjacency_[static_cast<size_t>(node)]) stack.push_back(next);
    }
    std::sort(out.begin(), out.end());  // memory order: friendlier to the cache when clearing
    return out;
  }

  std::vector<Context*> leaves_;
  std::unordered_map<const Context*, int> first_node_;
  std::vector<bool*> flags_;
  std::vector<Context::CacheSlot*> slots_;
  std::vector<std::vector<int>> adjacency_;
  std::vector<std::vector<int>> eager_adjacency_;  ///< adjacency_ less the on-demand input edges
  std::vector<int> visited_;
  int stamp_ = 0;
};

std::unique_ptr<Context> ContextBuilder::Build(const System& root) {
  auto tree = std::make_shared<ContextTree>();
  int next_continuous = 0;
  std::unique_ptr<Context> context = root.AllocateContext(tree, nullptr, &next_continuous);
  tree->continuous_state.setZero(next_continuous);

  std::vector<Context*> leaves;
  CollectLeafContexts(*context, &leaves);
  for (Context* leaf : leaves) {
    const auto& system = static_cast<const LeafSystem&>(leaf->system());
    if (leaf->xc_size_ > 0) {
      tree->continuous_state.segment(leaf->xc_start_, leaf->xc_size_) = system.continuous_model_;
    }
  }

  Wire(root, *context);
  if (root.is_diagram()) {
    for (int i = 0; i < root.num_input_ports(); ++i) {
      Binder::CollectLeafInputs(root, i, *context,
                                &context->inputs_[static_cast<size_t>(i)].forwards);
    }
  }

  InvalidationPlanner planner(*context);
  planner.Plan(tree.get());
  planner.PlanUpstream();
  planner.PlanDiagram(*context);
  if (root.is_diagram()) {
    // A fixed value on a root input clears the dependents of every leaf input it feeds.
    for (auto& slot : context->inputs_) {
      std::vector<bool*> all;
      for (auto& [leaf, input] : slot.forwards) {
        const auto& deps = leaf->inputs_[static_cast<size_t>(input)].dependents;
        all.insert(all.end(), deps.begin(), deps.end());
      }
      std::sort(all.begin(), all.end());
      all.erase(std::unique(all.begin(), all.end()), all.end());
      slot.dependents = std::move(all);
    }
  }
  return context;
}

}  // namespace dac::systems::internal
