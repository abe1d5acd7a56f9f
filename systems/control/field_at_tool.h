#pragma once
/// FieldAtTool — the implicit constraint field sampled at the tool point: the field library's
/// one sample type (constraints::FieldSample, as ImplicitField::Evaluate writes it), which the
/// control laws read directly (§III.B, eq. 2–11, 16): f, ∇f, ∇²f, and, with has_motion (known
/// or predicted motion, eq. 15), ∂f/∂t, ∂∇f/∂t, ∂²f/∂t². Blocks keep one in a cache entry per
/// context, so a tick queries the field once.
///
/// Far from every point (or for an empty cloud) f = T and ∇f = 0, so the tasks built on the
/// sample are inactive. The sample is the snapshot's (cloud().timestamp()): it is not
/// extrapolated to the context time; the block that produces the field keeps it current.

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"

namespace dac::control {

/// The field at the tool point (the FieldAtToolSampler's output).
using FieldAtTool = constraints::FieldSample;

/// Evaluates `field` at x into *out. Allocates nothing.
void SampleFieldAt(const constraints::ImplicitField& field, const Eigen::Vector3d& x,
                   FieldAtTool* out);

/// An ImplicitField over an empty cloud (default options): the model value of "field" ports.
constraints::ImplicitField MakeEmptyImplicitField();

}  // namespace dac::control
