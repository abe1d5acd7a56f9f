#include "dac/systems/visualization/visualizer_channel.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dac::visualization {
namespace {

// Frame slot layout (doubles).
enum Field : std::size_t {
  kTime,
  kTool,
  kForce = kTool + 3,
  kEngaged = kForce + 3,
  kLevelSet,
  kHasClearance,
  kClearance,
  kCloudRevision,
  kJoints
};

constexpr auto kRelaxed = std::memory_order_relaxed;

}  // namespace

/// One cloud buffer, under its own sequence word (odd while being written).
struct VisualizerChannel::CloudBuffer {
  std::atomic<std::uint64_t> sequence{0};
  std::atomic<std::uint64_t> revision{0};
  std::atomic<double> t{0.0};
  std::atomic<std::size_t> count{0};
  std::atomic<std::size_t> original_size{0};
  std::atomic<double> radius{0.0};
  std::atomic<double> r_min{0.0};
  std::unique_ptr<std::atomic<double>[]> points;
};

VisualizerChannel::VisualizerChannel(int num_joints, std::size_t frame_capacity,
                                     std::size_t max_cloud_points)
    : num_joints_(num_joints),
      capacity_(frame_capacity),
      width_(kJoints + static_cast<std::size_t>(std::max(num_joints, 0))),
      max_cloud_points_(max_cloud_points) {
  if (num_joints < 0) {
    throw std::invalid_argument("VisualizerChannel: num_joints must be >= 0, is " +
                                std::to_string(num_joints));
  }
  if (frame_capacity < 2) {
    throw std::invalid_argument("VisualizerChannel: frame_capacity must be >= 2, is " +
                                std::to_string(frame_capacity));
  }
  slot_sequence_ = std::make_unique<std::atomic<std::uint64_t>[]>(capacity_);
  slots_ = std::make_unique<std::atomic<double>[]>(capacity_ * width_);
  clouds_ = std::make_unique<CloudBuffer[]>(2);
  for (int b = 0; b < 2; ++b) {
    clouds_[b].points = std::make_unique<std::atomic<double>[]>(3 * max_cloud_points_);
  }
}

VisualizerChannel::~VisualizerChannel() = default;

void VisualizerChannel::WriteFrame(double t, const double* q, const Eigen::Vector3d& tool,
                                   const Eigen::Vector3d& force, bool engaged, double level_set,
                                   bool has_clearance, double clearance) {
  const std::uint64_t k = head_.load(kRelaxed);
  const std::size_t slot = static_cast<std::size_t>(k % capacity_);
  std::atomic<double>* d = &slots_[slot * width_];
  slot_sequence_[slot].store(2 * k + 1, kRelaxed);
  std::atomic_thread_fence(std::memory_order_release);
  d[kTime].store(t, kRelaxed);
  for (int i = 0; i < 3; ++i) {
    d[kTool + i].store(tool[i], kRelaxed);
    d[kForce + i].store(force[i], kRelaxed);
  }
  d[kEngaged].store(engaged ? 1.0 : 0.0, kRelaxed);
  d[kLevelSet].store(level_set, kRelaxed);
  d[kHasClearance].store(has_clearance ? 1.0 : 0.0, kRelaxed);
  d[kClearance].store(clearance, kRelaxed);
  d[kCloudRevision].store(static_cast<double>(cloud_revision_.load(kRelaxed)), kRelaxed);
  for (int i = 0; i < num_joints_; ++i) d[kJoints + i].store(q[i], kRelaxed);
  slot_sequence_[slot].store(2 * k + 2, std::memory_order_release);
  head_.store(k + 1, std::memory_order_release);
}

bool VisualizerChannel::WriteCloudIfChanged(double t, const constraints::ImplicitField& field) {
  const Eigen::Matrix3Xd& p = field.cloud().positions();
  const std::size_t n = static_cast<std::size_t>(p.cols());
  const constraints::FrameMotion& motion = field.frame_motion();
  CloudSignature signature;
  signature.size = n;
  signature.timestamp = field.cloud().timestamp();
  if (n > 0) {
    const std::size_t picks[3] = {0, n / 2, n - 1};
    for (int m = 0; m < 3; ++m) {
      for (int i = 0; i < 3; ++i) {
        signature.points[3 * m + i] = p(i, static_cast<Eigen::Index>(picks[m]));
      }
    }
  }
  for (int i = 0; i < 9; ++i) signature.frame[i] = motion.rotation.data()[i];
  for (int i = 0; i < 3; ++i) signature.frame[9 + i] = motion.translation[i];
  signature.radius = field.options().radius;
  signature.r_min = field.options().r_min;
  const std::uint64_t previous = cloud_revision_.load(kRelaxed);
  if (previous > 0 && signature == signature_) return false;
  signature_ = signature;

  const std::uint64_t revision = previous + 1;
  CloudBuffer& b = clouds_[revision % 2];
  const std::uint64_t seq = b.sequence.load(kRelaxed);
  b.sequence.store(seq + 1, kRelaxed);  // odd: being written
  std::atomic_thread_fence(std::memory_order_release);
  const std::size_t count = std::min(n, max_cloud_points_);
  const Eigen::Matrix3d& r = motion.rotation;
  const Eigen::Vector3d& c = motion.translation;
  for (std::size_t j = 0; j < count; ++j) {
    const Eigen::Vector3d x = r * p.col(static_cast<Eigen::Index>(j)) + c;
    for (int i = 0; i < 3; ++i) b.points[3 * j + i].store(x[i], kRelaxed);
  }
  b.revision.store(revision, kRelaxed);
  b.t.store(t, kRelaxed);
  b.count.store(count, kRelaxed);
  b.original_size.store(n, kRelaxed);
  b.radius.store(field.options().radius, kRelaxed);
  b.r_min.store(field.options().r_min, kRelaxed);
  b.sequence.store(seq + 2, std::memory_order_release);
  if (count < n) truncated_clouds_.fetch_add(1, kRelaxed);
  cloud_revision_.store(revision, std::memory_order_release);
  return true;
}

bool VisualizerChannel::ReadSlot(std::uint64_t k, VisualizerFrame* out) const {
  const std::size_t slot = static_cast<std::size_t>(k % capacity_);
  const std::uint64_t before = slot_sequence_[slot].load(std::memory_order_acquire);
  if (before != 2 * k + 2) return false;
  const std::atomic<double>* d = &slots_[slot * width_];
  if (out->q.size() != num_joints_) out->q.resize(num_joints_);
  out->sequence = k;
  out->t = d[kTime].load(kRelaxed);
  for (int i = 0; i < 3; ++i) {
    out->tool[i] = d[kTool + i].load(kRelaxed);
    out->force[i] = d[kForce + i].load(kRelaxed);
  }
  out->engaged = d[kEngaged].load(kRelaxed) != 0.0;
  out->level_set = d[kLevelSet].load(kRelaxed);
  out->has_clearance = d[kHasClearance].load(kRelaxed) != 0.0;
  out->clearance = d[kClearance].load(kRelaxed);
  out->cloud_revision = static_cast<std::uint64_t>(d[kCloudRevision].load(kRelaxed));
  for (int i = 0; i < num_joints_; ++i) out->q[i] = d[kJoints + i].load(kRelaxed);
  std::atomic_thread_fence(std::memory_order_acquire);
  return slot_sequence_[slot].load(kRelaxed) == before;
}

bool VisualizerChannel::TryTakeFrame(VisualizerFrame* out) {
  std::uint64_t r = tail_.load(kRelaxed);
  while (true) {
    const std::uint64_t h = head_.load(std::memory_order_acquire);
    if (r >= h) {
      tail_.store(r, std::memory_order_release);
      return false;
    }
    if (h - r > capacity_) {  // overwritten before we came
      skipped_.fetch_add(h - r - capacity_, kRelaxed);
      r = h - capacity_;
    }
    const bool ok = ReadSlot(r, out);
    if (!ok) skipped_.fetch_add(1, kRelaxed);  // overwritten while we read it
    ++r;
    if (ok) {
      tail_.store(r, std::memory_order_release);
      return true;
    }
  }
}

bool VisualizerChannel::ReadLatestFrame(VisualizerFrame* out) const {
  const std::uint64_t h = head_.load(std::memory_order_acquire);
  return h > 0 && ReadSlot(h - 1, out);
}

bool VisualizerChannel::ReadCloud(std::uint64_t revision, VisualizerCloud* out) const {
  if (revision == 0) return false;
  const CloudBuffer& b = clouds_[revision % 2];
  const std::uint64_t before = b.sequence.load(std::memory_order_acquire);
  if ((before & 1u) != 0 || b.revision.load(kRelaxed) != revision) return false;
  const std::size_t count = std::min(b.count.load(kRelaxed), max_cloud_points_);
  out->revision = revision;
  out->t = b.t.load(kRelaxed);
  out->original_size = b.original_size.load(kRelaxed);
  out->field_options.radius = b.radius.load(kRelaxed);
  out->field_options.r_min = b.r_min.load(kRelaxed);
  out->points.resize(3, static_cast<Eigen::Index>(count));
  double* dst = out->points.data();
  for (std::size_t j = 0; j < 3 * count; ++j) dst[j] = b.points[j].load(kRelaxed);
  std::atomic_thread_fence(std::memory_order_acquire);
  return b.sequence.load(kRelaxed) == before;
}

std::uint64_t VisualizerChannel::dropped_frames() const {
  const std::uint64_t h = head_.load(std::memory_order_acquire);
  const std::uint64_t r = tail_.load(std::memory_order_acquire);
  const std::uint64_t lost_now = h > r + capacity_ ? h - r - capacity_ : 0;
  return skipped_.load(kRelaxed) + lost_now;
}

}  // namespace dac::visualization
