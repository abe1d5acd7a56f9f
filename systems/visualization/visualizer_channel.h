#pragma once
/// VisualizerChannel — what the Visualizer block (the real-time side) hands the ViewerFeed thread:
/// a single-producer single-consumer, lock-free channel of frames and of the latest point cloud,
/// with every buffer allocated by the constructor.
///
///   frames  a ring of `frame_capacity` slots, each with its own sequence word (a seqlock per
///           slot). The producer never waits: frame k goes to slot k mod capacity, overwriting
///           whatever is there. The consumer takes frames oldest first; a frame overwritten before
///           it was taken (or while it was being read) is skipped and counted in
///           dropped_frames(). ReadLatestFrame gives the newest complete frame without taking it.
///   cloud   two buffers of max_cloud_points points used in turn (the same seqlock): the producer
///           writes a changed cloud into the buffer the previous one is not in, so a consumer
///           copying a cloud is only disturbed if two more clouds are written meanwhile (then
///           its read fails and it takes the newer one). A larger cloud is truncated to
///           max_cloud_points, counted in truncated_clouds().
///
/// Every shared number is a std::atomic (relaxed loads and stores between the sequence words'
/// acquire/release), so the channel has no data race; on x86-64 they are plain moves.
///
/// Producer side (one thread: the one running the Visualizer's publish event): WriteFrame,
/// WriteCloudIfChanged. Neither allocates, locks or makes a system call. Consumer side (one other
/// thread): TryTakeFrame, ReadLatestFrame, ReadCloud. The counters can be read from any thread.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"

namespace dac::visualization {

/// One frame as the consumer gets it.
struct VisualizerFrame {
  std::uint64_t sequence = 0;  ///< 0, 1, 2, … in publish order
  double t = 0.0;
  Eigen::VectorXd q;  ///< sized by the consumer's first read (num_joints)
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  bool engaged = false;
  double level_set = 0.0;
  bool has_clearance = false;
  double clearance = 0.0;
  std::uint64_t cloud_revision = 0;  ///< the cloud in force at this frame (1, 2, …; 0: none yet)
};

/// One cloud as the consumer gets it: the field's points in the world (its frame motion applied).
struct VisualizerCloud {
  std::uint64_t revision = 0;
  double t = 0.0;                 ///< time of the frame that first carried it
  Eigen::Matrix3Xd points;        ///< at most max_cloud_points columns
  std::size_t original_size = 0;  ///< points in the field (> points.cols(): truncated)
  constraints::ImplicitFieldOptions field_options;  ///< radius and r_min of the field
};

class VisualizerChannel {
 public:
  /// Throws std::invalid_argument for num_joints < 0 or frame_capacity < 2.
  VisualizerChannel(int num_joints, std::size_t frame_capacity, std::size_t max_cloud_points);
  VisualizerChannel(const VisualizerChannel&) = delete;
  VisualizerChannel& operator=(const VisualizerChannel&) = delete;
  ~VisualizerChannel();

  int num_joints() const { return num_joints_; }
  std::size_t frame_capacity() const { return capacity_; }
  std::size_t max_cloud_points() const { return max_cloud_points_; }

  // ---- producer ----------------------------------------------------------------------------
  /// Publishes one frame (q has num_joints() entries: checked by the caller). It carries the
  /// revision of the cloud last written.
  void WriteFrame(double t, const double* q, const Eigen::Vector3d& tool,
                  const Eigen::Vector3d& force, bool engaged, double level_set, bool has_clearance,
                  double clearance);
  /// If `field`'s cloud differs from the one last written (or none was), writes it as the next
  /// revision and returns true. The test is cheap, not exhaustive: the point count, the cloud's
  /// timestamp, its first, middle and last point, the field's frame motion (rotation and
  /// translation) and radius. A change elsewhere in a cloud of the same size and timestamp goes
  /// unseen (sensors and sources stamp each new cloud).
  bool WriteCloudIfChanged(double t, const constraints::ImplicitField& field);

  // ---- consumer ----------------------------------------------------------------------------
  /// The oldest frame not yet taken; false when there is none. Frames overwritten before they
  /// could be taken are skipped (dropped_frames()).
  bool TryTakeFrame(VisualizerFrame* out);
  /// The newest complete frame (not taken); false when none was written or it is being
  /// overwritten.
  bool ReadLatestFrame(VisualizerFrame* out) const;
  /// Copies cloud `revision` if a buffer still holds it intact; false otherwise (a newer one
  /// replaced it: read that one, the revision of a later frame).
  bool ReadCloud(std::uint64_t revision, VisualizerCloud* out) const;
  /// The revision of the cloud last written (0: none).
  std::uint64_t latest_cloud_revision() const {
    return cloud_revision_.load(std::memory_order_acquire);
  }

  // ---- counters ----------------------------------------------------------------------------
  std::uint64_t frames_written() const { return head_.load(std::memory_order_acquire); }
  /// Frames taken or skipped by the consumer.
  std::uint64_t frames_consumed() const { return tail_.load(std::memory_order_acquire); }
  /// Frames lost: skipped by the consumer, plus those already overwritten and not yet skipped.
  std::uint64_t dropped_frames() const;
  std::uint64_t clouds_written() const { return latest_cloud_revision(); }
  std::uint64_t truncated_clouds() const {
    return truncated_clouds_.load(std::memory_order_relaxed);
  }

 private:
  struct CloudBuffer;
  bool ReadSlot(std::uint64_t k, VisualizerFrame* out) const;

  int num_joints_;
  std::size_t capacity_;
  std::size_t width_;  ///< doubles per frame slot
  std::size_t max_cloud_points_;
  std::unique_ptr<std::atomic<std::uint64_t>[]> slot_sequence_;
  std::unique_ptr<std::atomic<double>[]> slots_;
  std::unique_ptr<CloudBuffer[]> clouds_;  ///< two

  // Producer-only: the signature of the cloud last written.
  struct CloudSignature {
    std::size_t size = 0;
    double timestamp = 0.0;
    std::array<double, 9> points{};
    std::array<double, 12> frame{};
    double radius = 0.0;
    double r_min = 0.0;
    bool operator==(const CloudSignature&) const = default;
  };
  CloudSignature signature_;

  alignas(64) std::atomic<std::uint64_t> head_{0};
  std::atomic<std::uint64_t> cloud_revision_{0};
  std::atomic<std::uint64_t> truncated_clouds_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  std::atomic<std::uint64_t> skipped_{0};
};

}  // namespace dac::visualization
