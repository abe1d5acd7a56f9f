#pragma once
/// SampleFieldOnGrid — f = T − Σᵢ ψ(‖x − xᵢ‖) (eq. 2) at every node of a rectilinear grid,
/// (xs[i], ys[j], zs[k]), i fastest: what a plot or an isosurface needs of a field.
///
/// Accumulated point by point into the nodes within R of each point (the points where the field
/// has them, its frame motion applied), not one index query per node: O(N · nodes within R) for
/// N points, against a neighbour search per node. A 49 × 49 × 71 grid over the flagship's
/// 1681-point phantom is ~7× fewer instructions than ImplicitField::Value at each node. The terms
/// are those Value sums, added in point order: f equals Value's to rounding (the order of a sum).
///
/// Throws std::invalid_argument naming the axis if a coordinate list is empty, not finite or
/// decreasing (repeated coordinates are allowed), or if the grid has more than 2³¹ nodes.

#include <span>
#include <vector>

#include "dac/systems/constraints/implicit_field.h"

namespace dac::constraints {

std::vector<double> SampleFieldOnGrid(const ImplicitField& field, std::span<const double> xs,
                                      std::span<const double> ys, std::span<const double> zs);

/// The coordinates lower + step · i, i = 0 … count − 1 (count >= 1).
std::vector<double> UniformCoordinates(double lower, double step, int count);

}  // namespace dac::constraints
