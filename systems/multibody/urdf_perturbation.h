#pragma once
/// PerturbUrdfInertials — a robot description whose links' mass properties are perturbed at
/// random: the "true" robot of a model-mismatch study, while the controller keeps the nominal
/// URDF. The result is URDF text (any URDF tool loads it; RobotModel::FromUrdfString builds the
/// plant from it).
///
/// For every <link> with an <inertial>, with u uniform in [−1, 1] drawn per link:
///   mass     m' = m · (1 + u_m · mass_percent / 100)
///   CoM      c' = c + r · d, d a uniform random unit vector, r = com_offset_m · ∛U (uniform in
///            the ball of radius com_offset_m), in the link frame (the <origin xyz>)
///   inertia  I' = I · (1 + u_I · inertia_percent / 100), about the (moved) CoM, in the same
///            <origin rpy> axes
/// A positive factor times a valid rotational inertia is valid (positive definite stays so, and
/// the triangle inequality of the principal moments is homogeneous), so I' is physically valid
/// whenever I is; percentages below 100 keep m' > 0 and I' valid. Moving the CoM with the
/// inertia about the CoM unchanged describes a valid rigid body as well.
///
/// The draws of link k (k-th <link> element of the document) come from a stream seeded by
/// (seed, k): the same seed gives the same robot, and the draws of one link do not depend on the
/// percentages (a campaign that sweeps mass_percent keeps the same u_m per link).
///
/// The text is edited as an XML tree (TinyXML, urdfdom's own parser): only the mass value, the
/// inertial origin's xyz (an <origin> is added where there is none) and the six inertia
/// attributes change; other elements and comments are kept. Numbers are written in the shortest
/// form that reads back exactly, so a zero perturbation gives the same model (A(q) equal).
///
/// Errors: std::invalid_argument naming the field for a percentage outside [0, 100) or a
/// negative / non-finite com_offset_m; UrdfError (robot_model.h) for text that is not a valid
/// URDF, naming the element at fault.

#include <cstdint>
#include <string>

namespace dac::multibody {

struct InertialPerturbation {
  double mass_percent = 0.0;     ///< in [0, 100): each link's mass within ±mass_percent %
  double com_offset_m = 0.0;     ///< ≥ 0 (m): each link's CoM moved by at most this distance
  double inertia_percent = 0.0;  ///< in [0, 100): each link's inertia scaled within ±this %
};

/// The URDF text `urdf_xml` with its links' inertials perturbed as described above.
std::string PerturbUrdfInertials(const std::string& urdf_xml,
                                 const InertialPerturbation& perturbation, std::uint64_t seed);

}  // namespace dac::multibody
