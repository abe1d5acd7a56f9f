#pragma once
/// What the module's translation units share: one Bind* function per bound area (module.cpp calls
/// them in order), and the ownership and numpy helpers.
///
/// Ownership (the framework's: diagram_builder.h). A block made in Python is owned by its Python
/// object until DiagramBuilder.AddSystem, which takes the C++ object out of that object's holder
/// (the object keeps pointing at it, owning nothing) into the builder; Build moves every system
/// into the Diagram, which the Diagram's Python object owns. The Python objects stay valid because
/// each keeps its owner alive: a system's `_dac_owner` is the builder, then the diagram (a nested
/// diagram's, the outer one); the owner's `_dac_systems` lists its Python blocks' objects (which
/// keeps a Python block's own attributes and callbacks alive as long as its C++ object). Every one
/// of these references is an attribute in a Python __dict__, so Python's garbage collector sees the
/// cycles and frees a diagram nobody holds; C++ never holds a strong reference to a Python object.
/// A C++ block has no __dict__ (and needs nothing kept alive but its owner): a keep_alive makes
/// its object keep the builder alive, and the builder keeps the diagrams it built alive. (The
/// classes are not py::dynamic_attr but for Diagram and DiagramBuilder: with pybind11 2.10 on
/// Python 3.11 the collector does not see the __dict__ of a Python subclass of a dynamic_attr
/// class, and a Python block's cycles would leak.) A Context given to a Simulator is moved the
/// same way, kept alive by a keep_alive of the simulator.

#include <memory>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <Eigen/Core>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/system.h"
#include "dac/systems/framework/value.h"

namespace dac::python {

namespace py = pybind11;

void BindFramework(py::module_& m);
void BindLeafSystem(py::module_& m);
void BindAnalysis(py::module_& m);
void BindPrimitives(py::module_& m);
void BindConstraints(py::module_& m);
void BindMultibody(py::module_& m);
void BindControl(py::module_& m);
void BindExperiments(py::module_& m);
void BindVisualization(py::module_& m);
void BindPlantEffects(py::module_& m);
/// Only in a build with the viewer (DAC_PYTHON_WITH_VIEWER).
void BindViewer(py::module_& m);

/// `owner`'s `_dac_systems` list (made on first use).
py::list OwnedList(py::handle owner);

/// True while `object` (a pybind11 instance with a unique_ptr holder of T or of a class derived
/// from it) still owns its C++ object.
template <class T>
bool OwnsItsObject(py::handle object) {
  auto* instance = reinterpret_cast<py::detail::instance*>(object.ptr());
  py::detail::value_and_holder v_h = instance->get_value_and_holder();
  return v_h.holder_constructed() && v_h.holder<std::unique_ptr<T>>().get() != nullptr;
}

/// Takes the C++ object out of `object`'s holder (the unique_ptr holder of a pybind11 instance of
/// T or of a class derived from it, Python classes included) and makes `object` keep `owner`
/// alive (module comment): through its __dict__ (`_dac_owner`, and `owner`'s `_dac_systems`
/// lists `object`) when it has one — a block written in Python, a Diagram — else through a
/// keep_alive. With `owner` None the caller keeps the owner alive (a keep_alive of its own).
/// Throws std::logic_error naming `function` and `what` when the object does not own its C++
/// object any more.
template <class T>
std::unique_ptr<T> TakeFromPython(py::handle object, py::handle owner, const std::string& function,
                                  const std::string& what) {
  T* raw = object.cast<T*>();
  if (!OwnsItsObject<T>(object)) {
    throw std::logic_error(function + ": " + what +
                           " already belongs to another builder, diagram or simulator");
  }
  auto* instance = reinterpret_cast<py::detail::instance*>(object.ptr());
  // Every class of the module has a std::unique_ptr holder, of T or of a class derived from T;
  // releasing it through unique_ptr<T> only clears the pointer (the deleter is empty), and the
  // pointer returned is `raw`, cast by pybind11 (adjusted to the T base).
  (void)instance->get_value_and_holder().holder<std::unique_ptr<T>>().release();
  instance->owned = false;
  if (!owner.is_none()) {
    if (py::hasattr(object, "__dict__")) {
      // Both references in __dict__s: the garbage collector sees the cycle.
      object.attr("_dac_owner") = owner;
      OwnedList(owner).append(object);
    } else {
      py::detail::keep_alive_impl(object, owner);
    }
  }
  return std::unique_ptr<T>(raw);
}

/// A Python object as the value of an abstract port or state of a block written in Python, with
/// the Python type its declaration's model value had. A copy (a context cloned, the state copied
/// for an unrestricted update) is a copy.deepcopy of the object, so two contexts never share a
/// mutable object; copies and destruction take the GIL (the Simulator runs without it). It holds
/// a strong reference: an object that refers back to its own block or diagram makes a cycle the
/// garbage collector cannot see (keep such references out of state and port values).
class PyValue {
 public:
  PyValue(py::object value, py::object type);
  PyValue(const PyValue& other);
  PyValue& operator=(const PyValue& other);
  ~PyValue();

  py::object value() const { return py::reinterpret_borrow<py::object>(value_); }
  py::handle type() const { return type_; }
  /// The type's name, for messages.
  std::string type_name() const;
  /// Takes `value` (no copy); the caller checked its type.
  void set(py::object value);

 private:
  PyObject* value_ = nullptr;
  PyObject* type_ = nullptr;
};

/// Throws a TypeError "`what`: expected a <type>, got a <type of value>" unless `value` is an
/// instance of `expected`'s declared type.
void CheckPyValueType(const PyValue& expected, py::handle value, const std::string& what);

/// The value of an abstract port or state as a Python object: a numpy array for Eigen vectors
/// and matrices, a float, int, bool or str, the object itself for a PyValue (not a copy: do not
/// change it in place), or a bound C++ type registered with RegisterAbstractType; otherwise a
/// TypeError naming `what` and the C++ type.
py::object AbstractToPython(const systems::AbstractValue& value, const std::string& what);
/// `object` as a value of `model`'s type (a vector, a PyValue of the model's Python type, or a
/// registered C++ type); otherwise a TypeError naming `what`, the expected and the given type.
std::unique_ptr<systems::AbstractValue> AbstractFromPython(py::handle object,
                                                           const systems::AbstractValue& model,
                                                           const std::string& what);
using AbstractConverter = py::object (*)(const systems::AbstractValue&);
/// nullptr when `object` is not a T.
using AbstractMaker = std::unique_ptr<systems::AbstractValue> (*)(py::handle object);
void RegisterAbstractConverter(const std::type_info& type, AbstractConverter converter,
                               AbstractMaker maker);
/// `object` as a value of the registered C++ type it is an instance of (a copy), or nullptr.
std::unique_ptr<systems::AbstractValue> RegisteredAbstractFromPython(py::handle object);
/// A bound C++ type T (py::class_<T> exists) as an abstract value: returned as a copy, and made
/// from a T (a copy) to fix an input of that type.
template <class T>
void RegisterAbstractType() {
  RegisterAbstractConverter(
      typeid(T), [](const systems::AbstractValue& value) { return py::cast(value.get_value<T>()); },
      [](py::handle object) -> std::unique_ptr<systems::AbstractValue> {
        if (!py::isinstance<T>(object)) return nullptr;
        return systems::MakeValue<T>(object.cast<T>());
      });
}

/// A numpy array copy of `v` (one allocation and memcpy; no Python object per element).
py::array_t<double> ToNumpy(const Eigen::Ref<const Eigen::VectorXd>& v);
/// A writable numpy view of `v`, valid while `base` lives (a callback's argument: valid during the
/// call only).
py::array_t<double> ViewNumpy(Eigen::Ref<Eigen::VectorXd> v, py::handle base);
/// `value` as a vector, refusing a wrong size (when `size` >= 0) or a non-finite entry with a
/// std::invalid_argument naming `what` and the entry.
Eigen::VectorXd CheckedVector(const Eigen::Ref<const Eigen::VectorXd>& value, int size,
                              const std::string& what);

}  // namespace dac::python
