#include "dac/systems/framework/leaf_system.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <variant>

#include "dac/systems/framework/html_escape.h"
#include "dac/systems/framework/internal/context_builder.h"

namespace dac::systems {

LeafSystem::~LeafSystem() = default;

void LeafSystem::DoCalcTimeDerivatives(const Context&,
                                       Eigen::Ref<Eigen::VectorXd> derivatives) const {
  if (derivatives.size() != 0) {
    throw std::logic_error("LeafSystem '" + get_name() + "' declares " +
                           std::to_string(derivatives.size()) +
                           " continuous states but does not override DoCalcTimeDerivatives");
  }
}

void LeafSystem::DeclareContinuousState(const Eigen::VectorXd& initial_value) {
  if (continuous_model_.size() != 0) {
    throw std::logic_error("LeafSystem '" + get_name() + "': continuous state declared twice");
  }
  continuous_model_ = initial_value;
}

int LeafSystem::DeclareDiscreteState(const Eigen::VectorXd& initial_value) {
  discrete_model_.push_back(initial_value);
  return num_discrete_state_groups() - 1;
}

int LeafSystem::DeclareAbstractState(std::unique_ptr<AbstractValue> initial_value) {
  abstract_model_.push_back(std::move(initial_value));
  return num_abstract_states() - 1;
}

int LeafSystem::DeclareNumericParameter(const Eigen::VectorXd& default_value) {
  numeric_parameter_model_.push_back(default_value);
  return static_cast<int>(numeric_parameter_model_.size()) - 1;
}

int LeafSystem::DeclareAbstractParameter(std::unique_ptr<AbstractValue> default_value) {
  abstract_parameter_model_.push_back(std::move(default_value));
  return static_cast<int>(abstract_parameter_model_.size()) - 1;
}

InputPortOf<Eigen::VectorXd> LeafSystem::DeclareVectorInputPort(std::string name, int size) {
  return InputPortOf<Eigen::VectorXd>(
      AddInputPort(std::move(name), PortDataType::kVector, size,
                   MakeValue<Eigen::VectorXd>(Eigen::VectorXd::Zero(size))));
}

// Not inline: keeps the checks and their messages out of every calc's fast path.
const Eigen::VectorXd& LeafSystem::EvalVectorInputSlow(const Context& context, int index) const {
  const InputPort& port = get_input_port(index);  // range check with a clear message
  if (port.get_data_type() != PortDataType::kVector) {
    return port.Eval<Eigen::VectorXd>(context);  // throws: names the port and both types
  }
  return port.Eval(context);
}

int LeafSystem::AddCacheEntry(std::string name, std::unique_ptr<AbstractValue> model,
                              std::function<void(const Context&, AbstractValue*)> calc,
                              Prerequisites prerequisites) {
  for (int c : prerequisites.cache_entries) {
    if (c < 0 || c >= num_cache_entries()) {
      throw std::logic_error("LeafSystem '" + get_name() + "': cache entry '" + name +
                             "' depends on cache entry " + std::to_string(c) +
                             ", which is not declared before it");
    }
  }
  for (int i : prerequisites.inputs) {
    if (i < 0 || i >= num_input_ports()) {
      throw std::logic_error("LeafSystem '" + get_name() + "': cache entry '" + name +
                             "' depends on input " + std::to_string(i) + ", which does not exist");
    }
  }
  auto declaration = std::make_unique<CacheEntryDeclaration>();
  declaration->name = std::move(name);
  declaration->model = std::move(model);
  declaration->calc = std::move(calc);
  declaration->prerequisites = std::move(prerequisites);
  cache_entries_.push_back(std::move(declaration));
  return num_cache_entries() - 1;
}

const OutputPort& LeafSystem::AddLeafOutput(
    std::string name, PortDataType data_type, int size, std::unique_ptr<AbstractValue> model,
    std::function<void(const Context&, AbstractValue*)> calc, Prerequisites prerequisites) {
  CheckUniquePortName(name, false);
  const int cache_index =
      AddCacheEntry("output " + name, model->Clone(), std::move(calc), std::move(prerequisites));
  return AddOutputPort(std::make_unique<OutputPort>(
      this, num_output_ports(), std::move(name), data_type, size, std::move(model), cache_index));
}

bool LeafSystem::CacheEntryDependsOnInput(int cache_index, int input, int depth) const {
  const Prerequisites& pre = cache_entry(cache_index).prerequisites;
  if (pre.DependsOnInput(input)) return true;
  if (depth > num_cache_entries()) return false;
  for (int c : pre.cache_entries) {
    if (CacheEntryDependsOnInput(c, input, depth + 1)) return true;
  }
  return false;
}

bool LeafSystem::HasDirectFeedthrough(int input, int output) const {
  get_input_port(input);  // range checks with a clear message
  return CacheEntryDependsOnInput(get_output_port(output).cache_index(), input, 0);
}

void LeafSystem::AddEvent(EventDeclaration event) {
  if (event.trigger == EventTrigger::kPeriodic) {
    if (!(event.period > 0.0) || !std::isfinite(event.period)) {
      throw std::invalid_argument("LeafSystem '" + get_name() +
                                  "': a periodic event needs a finite period > 0, got " +
                                  std::to_string(event.period));
    }
    if (!(event.offset >= 0.0) || !std::isfinite(event.offset)) {
      throw std::invalid_argument("LeafSystem '" + get_name() +
                                  "': a periodic event needs a finite offset >= 0, got " +
                                  std::to_string(event.offset));
    }
  }
  const bool empty = std::visit([](const auto& f) { return !f; }, event.callback);
  if (empty) {
    throw std::invalid_argument("LeafSystem '" + get_name() + "': a " + ToString(event.trigger) +
                                " " + ToString(event.action()) + " event has no callback");
  }
  events_.push_back(std::move(event));
}

void LeafSystem::AddEvent(EventTrigger trigger, double period, double offset,
                          EventCallback callback) {
  AddEvent(EventDeclaration{trigger, period, offset, std::move(callback), EventGuard()});
}

void LeafSystem::DeclarePeriodicDiscreteUpdateEvent(double period, double offset,
                                                    DiscreteUpdateCallback update) {
  AddEvent(EventTrigger::kPeriodic, period, offset, std::move(update));
}

void LeafSystem::DeclarePeriodicUnrestrictedUpdateEvent(double period, double offset,
                                                        UnrestrictedUpdateCallback update) {
  AddEvent(EventTrigger::kPeriodic, period, offset, std::move(update));
}

void LeafSystem::DeclarePeriodicUnrestrictedUpdateEvent(double period, double offset,
                                                        UnrestrictedUpdateCallback update,
                                                        EventGuard guard) {
  if (!guard) {
    throw std::invalid_argument("LeafSystem '" + get_name() +
                                "': a guarded periodic update needs a guard, got an empty one");
  }
  AddEvent(EventDeclaration{EventTrigger::kPeriodic, period, offset, std::move(update),
                            std::move(guard)});
}

void LeafSystem::DeclarePeriodicPublishEvent(double period, double offset,
                                             PublishCallback publish) {
  AddEvent(EventTrigger::kPeriodic, period, offset, std::move(publish));
}

void LeafSystem::DeclarePerStepDiscreteUpdateEvent(DiscreteUpdateCallback update) {
  AddEvent(EventTrigger::kPerStep, 0, 0, std::move(update));
}

void LeafSystem::DeclarePerStepUnrestrictedUpdateEvent(UnrestrictedUpdateCallback update) {
  AddEvent(EventTrigger::kPerStep, 0, 0, std::move(update));
}

void LeafSystem::DeclarePerStepPublishEvent(PublishCallback publish) {
  AddEvent(EventTrigger::kPerStep, 0, 0, std::move(publish));
}

void LeafSystem::DeclareInitializationDiscreteUpdateEvent(DiscreteUpdateCallback update) {
  AddEvent(EventTrigger::kInitialization, 0, 0, std::move(update));
}

void LeafSystem::DeclareInitializationUnrestrictedUpdateEvent(UnrestrictedUpdateCallback update) {
  AddEvent(EventTrigger::kInitialization, 0, 0, std::move(update));
}

void LeafSystem::DeclareInitializationPublishEvent(PublishCallback publish) {
  AddEvent(EventTrigger::kInitialization, 0, 0, std::move(publish));
}

void LeafSystem::DeclareWitnessFunction(std::string name, WitnessDirection direction,
                                        std::function<double(const Context&)> function,
                                        EventDeclaration event) {
  if (!function) {
    throw std::invalid_argument("LeafSystem '" + get_name() + "': witness '" + name +
                                "' has no function");
  }
  event.trigger = EventTrigger::kWitness;
  WitnessDeclaration w;
  w.name = std::move(name);
  w.direction = direction;
  w.function = std::move(function);
  w.event = std::move(event);
  witnesses_.push_back(std::move(w));
}

EventDeclaration LeafSystem::UnrestrictedUpdate(UnrestrictedUpdateCallback update) {
  return EventDeclaration{EventTrigger::kWitness, 0, 0, std::move(update), EventGuard()};
}

EventDeclaration LeafSystem::Publish(PublishCallback publish) {
  return EventDeclaration{EventTrigger::kWitness, 0, 0, std::move(publish), EventGuard()};
}

// --- what drivers use ---------------------------------------------------------------------------

void LeafSystem::GetEvents(Context* context, EventCollection* events) const {
  const int leaf = static_cast<int>(events->leaves.size());
  events->leaves.push_back({this, context});
  for (const EventDeclaration& e : events_) events->events.push_back({leaf, &e});
  for (const WitnessDeclaration& w : witnesses_) events->witnesses.push_back({leaf, &w});
}

double LeafSystem::CalcNextUpdateTime(const Context& context) const {
  const double t = context.get_time();
  double next = std::numeric_limits<double>::infinity();
  for (const EventDeclaration& e : events_) {
    if (e.trigger != EventTrigger::kPeriodic) continue;
    double k = e.offset > t ? 0.0 : std::floor((t - e.offset) / e.period) + 1.0;
    while (k > 0 && e.offset + (k - 1) * e.period > t) k -= 1;  // rounding of the division
    while (e.offset + k * e.period <= t) k += 1;
    next = std::min(next, e.offset + k * e.period);
  }
  return next;
}

void LeafSystem::ThrowIfAnyInputMissing(const Context& context) const {
  for (int p = 0; p < num_input_ports(); ++p) {
    if (!context.has_input_value(p)) {
      const InputPort& port = get_input_port(p);
      throw std::logic_error(port.description() + " (" + port.type_description() +
                             ") has no value: connect it, or fix it (InputPort::FixValue)");
    }
  }
}

int LeafSystem::AddResource(std::string name,
                            std::function<std::shared_ptr<void>(const Context&)> open) {
  if (!open) {
    throw std::invalid_argument("LeafSystem '" + get_name() + "': resource '" + name +
                                "' has no open function");
  }
  resources_.push_back({std::move(name), std::move(open)});
  return num_resources() - 1;
}

bool LeafSystem::IsResourceOpen(const Context& context, int index) const {
  if (&context.system() != this) {
    throw std::logic_error(GetTypeName() + " '" + get_name() + "': the context given is of '" +
                           context.system().get_name() + "', not this block's");
  }
  if (index < 0 || index >= num_resources()) {
    throw std::out_of_range(GetTypeName() + " '" + get_name() + "' has no resource " +
                            std::to_string(index));
  }
  return context.resources_[static_cast<size_t>(index)] != nullptr;
}

void LeafSystem::ThrowResourceNotOpen(const Context& context, int index) const {
  IsResourceOpen(context, index);  // throws for a wrong context or index
  throw std::logic_error(GetTypeName() + " '" + get_name() + "': resource '" +
                         resource_name(index) +
                         "' is not open: a driver opens it in Initialize (Simulator, "
                         "RealtimeExecutor), or call System::OpenResources(context)");
}

void LeafSystem::DoOpenResources(Context* context,
                                 std::vector<std::pair<Context*, int>>* opened) const {
  for (int i = 0; i < num_resources(); ++i) {
    std::shared_ptr<void>& slot = context->resources_[static_cast<size_t>(i)];
    if (slot) continue;
    try {
      slot = resources_[static_cast<size_t>(i)].open(*context);
    } catch (const std::exception& e) {
      std::throw_with_nested(ResourceError(GetTypeName() + " '" + get_name() +
                                           "': could not open resource '" + resource_name(i) +
                                           "': " + e.what()));
    }
    if (!slot) {
      throw ResourceError(GetTypeName() + " '" + get_name() + "': opening resource '" +
                          resource_name(i) + "' returned nothing");
    }
    opened->emplace_back(context, i);
  }
}

void LeafSystem::CloseResources(Context* context) const {
  // Last declared, first closed.
  for (auto it = context->resources_.rbegin(); it != context->resources_.rend(); ++it) it->reset();
}

std::unique_ptr<Context> LeafSystem::AllocateContext(
    const std::shared_ptr<internal::ContextTree>& tree, Context* parent,
    int* next_continuous_index) const {
  std::unique_ptr<Context> node = internal::ContextBuilder::NewNode(*this, tree, parent);
  node->xc_start_ = *next_continuous_index;
  node->xc_size_ = num_continuous_states();
  *next_continuous_index += node->xc_size_;
  node->discrete_ = discrete_model_;
  for (const auto& v : abstract_model_) node->abstract_.push_back(v->Clone());
  node->numeric_parameters_ = numeric_parameter_model_;
  for (const auto& v : abstract_parameter_model_) node->abstract_parameters_.push_back(v->Clone());
  for (const auto& v : scratch_model_) node->scratch_.push_back(v->Clone());
  node->resources_.resize(resources_.size());  // closed: OpenResources opens them
  node->cache_.resize(cache_entries_.size());
  for (size_t i = 0; i < cache_entries_.size(); ++i) {
    node->cache_[i].value = cache_entries_[i]->model->Clone();
    node->cache_[i].vector_self = cache_entries_[i]->vector_self;
    node->cache_[i].vector_calc = cache_entries_[i]->vector_calc;
    if (node->cache_[i].vector_calc != nullptr) {
      node->cache_[i].vector_value =
          &node->cache_[i].value->get_mutable_value_unchecked<Eigen::VectorXd>();
    }
    node->cache_[i].calc = &cache_entries_[i]->calc;
    node->cache_[i].owner = node.get();
  }
  return node;
}

// An HTML-like table (graphviz's record shapes break inside clusters with rankdir=LR): inputs
// down the left column, the name in the middle, outputs down the right; ports u<i> and y<o>.
void LeafSystem::WriteDotBody(std::string* out, const std::string& prefix) const {
  const int rows = std::max({num_input_ports(), num_output_ports(), 1});
  std::string table = "<<TABLE BORDER=\"0\" CELLBORDER=\"1\" CELLSPACING=\"0\" CELLPADDING=\"3\">";
  for (int r = 0; r < rows; ++r) {
    table += "<TR>";
    if (r < num_input_ports()) {
      table += "<TD PORT=\"u" + std::to_string(r) + "\" ALIGN=\"LEFT\">" +
               HtmlEscape(get_input_port(r).get_name()) + "</TD>";
    } else if (num_input_ports() > 0) {
      table += "<TD BORDER=\"0\"></TD>";
    }
    if (r == 0) {
      table += "<TD ROWSPAN=\"" + std::to_string(rows) + "\" BGCOLOR=\"lightgrey\"><B>" +
               HtmlEscape(get_name()) + "</B><BR/><FONT POINT-SIZE=\"8\">" +
               HtmlEscape(GetTypeName()) + "</FONT></TD>";
    }
    if (r < num_output_ports()) {
      table += "<TD PORT=\"y" + std::to_string(r) + "\" ALIGN=\"RIGHT\">" +
               HtmlEscape(get_output_port(r).get_name()) + "</TD>";
    } else if (num_output_ports() > 0) {
      table += "<TD BORDER=\"0\"></TD>";
    }
    table += "</TR>";
  }
  table += "</TABLE>>";
  *out += "  " + prefix + " [shape=plaintext, label=" + table + "];\n";
}

}  // namespace dac::systems
