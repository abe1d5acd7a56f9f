#include "dac/hardware/markers/marker_positions.h"

#include <limits>
#include <stdexcept>
#include <string>

namespace dac::hardware {

namespace {
int CheckCount(int m) {
  if (m < 1) {
    throw std::invalid_argument("MarkerPositions: num_markers " + std::to_string(m) +
                                " must be >= 1");
  }
  return m;
}
}  // namespace

MarkerPositions::MarkerPositions(int num_markers)
    : m_(CheckCount(num_markers)),
      cloud_(DeclareAbstractInputPort("cloud", constraints::PointCloud{})),
      markers_(DeclareVectorOutputPort("markers", 3 * m_, &MarkerPositions::Calc,
                                       {systems::DependencyTicket::input(cloud_)})) {}

void MarkerPositions::Calc(const systems::Context& context, Eigen::VectorXd* out) const {
  const constraints::PointCloud& cloud = cloud_.Eval(context);
  if (cloud.size() != static_cast<std::size_t>(m_)) {
    out->setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  const Eigen::Matrix3Xd& x = cloud.positions();
  for (int i = 0; i < m_; ++i) out->segment<3>(3 * i) = x.col(i);
}

}  // namespace dac::hardware
