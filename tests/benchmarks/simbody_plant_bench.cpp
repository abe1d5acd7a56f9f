// dac_bench_simbody_plant — one derivative evaluation (CalcTimeDerivatives) of the LWR 4+ plant at
// a new state: MultibodyPlant (RobotModel's recursions: A, b, g, J, then a Cholesky solve) against
// SimbodyPlant (Simbody's articulated-body forward dynamics on the tree of the same URDF).
//
//   BM_PlantDerivatives/plant:P/armature:A      P 0 MultibodyPlant, 1 SimbodyPlant;
//                                               A 0 none, 1 Lwr4PlusArmatureEstimate() (the
//                                               flagship's)
//   BM_PlantRatio/armature:A/dynamics:D         the two plants in turn, a batch each, many times:
//                                               counters multibody_ns, simbody_ns and the median of
//                                               simbody/multibody (robust to a noisy machine);
//                                               D 1: each evaluation also reads the "dynamics"
//                                               output, as a simulation step does (the controller
//                                               and the operator's hand read it): MultibodyPlant's
//                                               derivative reuses it, SimbodyPlant's does not
//
// Every benchmark cycles through the same 64 random states (q, q̇) with a random torque and hand
// force, so nothing is cached between iterations, and checks at set-up that the plants agree.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/multibody/simbody/simbody_plant.h"

namespace {

namespace mb = dac::multibody;
namespace sys = dac::systems;

const std::string kLwr = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf";
constexpr int kSamples = 64;

std::vector<Eigen::VectorXd> RandomStates() {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pos(-2.0, 2.0), vel(-1.5, 1.5);
  std::vector<Eigen::VectorXd> states;
  for (int i = 0; i < kSamples; ++i) {
    Eigen::VectorXd x(14);
    for (int k = 0; k < 7; ++k) {
      x[k] = pos(rng);
      x[7 + k] = vel(rng);
    }
    states.push_back(x);
  }
  return states;
}

// A plant with its context, fixed random inputs, and the states to cycle through.
class PlantUnderTest {
 public:
  PlantUnderTest(bool simbody, bool armature) : states_(RandomStates()), xdot_(14) {
    mb::RobotModelOptions options;
    if (armature) options.armature = mb::Lwr4PlusArmatureEstimate();
    const mb::RobotModel model = mb::RobotModel::FromUrdfFile(kLwr, options);
    mb::RobotSystem* robot = nullptr;
    if (simbody) {
      auto plant = std::make_unique<dac::simbody::SimbodyPlant>(model);
      robot = plant.get();
      system_ = std::move(plant);
    } else {
      auto plant = std::make_unique<mb::MultibodyPlant>(model);
      robot = plant.get();
      system_ = std::move(plant);
    }
    robot_ = robot;
    context_ = system_->CreateDefaultContext();
    Eigen::VectorXd tau(7);
    tau << 10.0, -20.0, 5.0, 8.0, -3.0, 1.0, 0.5;
    robot_->get_torque_input_port().FixValue(context_.get(), tau);
    robot_->get_tool_force_input_port().FixValue(context_.get(), Eigen::Vector3d(3.0, -5.0, 8.0));
  }

  // A new state, then its derivative (and the "dynamics" output if `with_dynamics`).
  const Eigen::VectorXd& Evaluate(bool with_dynamics) {
    context_->get_mutable_continuous_state() = states_[static_cast<std::size_t>(next_)];
    next_ = (next_ + 1) % kSamples;
    if (with_dynamics) {
      benchmark::DoNotOptimize(robot_->get_dynamics_output_port().Eval(*context_).gravity.data());
    }
    system_->CalcTimeDerivatives(*context_, xdot_);
    return xdot_;
  }

 private:
  std::vector<Eigen::VectorXd> states_;
  std::unique_ptr<sys::System> system_;
  const mb::RobotSystem* robot_ = nullptr;
  std::unique_ptr<sys::Context> context_;
  Eigen::VectorXd xdot_;
  int next_ = 0;
};

// The two plants' derivatives at every sample agree (Simbody against the own recursions).
double Disagreement(bool armature) {
  PlantUnderTest own(false, armature), simbody(true, armature);
  double worst = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::VectorXd a = own.Evaluate(false);
    const Eigen::VectorXd& b = simbody.Evaluate(false);
    worst = std::max(worst, (a - b).cwiseAbs().maxCoeff() / (1.0 + a.cwiseAbs().maxCoeff()));
  }
  return worst;
}

void BM_PlantDerivatives(benchmark::State& state) {
  const bool simbody = state.range(0) != 0, armature = state.range(1) != 0;
  if (const double err = Disagreement(armature); err > 1e-8)
    state.SkipWithError(("the plants disagree by " + std::to_string(err)).c_str());
  PlantUnderTest plant(simbody, armature);
  for (auto _ : state) benchmark::DoNotOptimize(plant.Evaluate(false).data());
  state.SetLabel(std::string(simbody ? "SimbodyPlant" : "MultibodyPlant") +
                 (armature ? ", armature" : ", no armature"));
}
BENCHMARK(BM_PlantDerivatives)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"plant", "armature"});

void BM_PlantRatio(benchmark::State& state) {
  const bool armature = state.range(0) != 0, with_dynamics = state.range(1) != 0;
  PlantUnderTest own(false, armature), simbody(true, armature);
  constexpr int kBatch = 64;
  auto time_batch = [&](PlantUnderTest& plant) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(plant.Evaluate(with_dynamics).data());
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start)
               .count() /
           kBatch;
  };
  std::vector<double> t_own, t_simbody, ratio;
  for (auto _ : state) {
    const double a = time_batch(own), b = time_batch(simbody);
    t_own.push_back(a);
    t_simbody.push_back(b);
    ratio.push_back(b / a);
  }
  auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  state.counters["multibody_ns"] = median(t_own);
  state.counters["simbody_ns"] = median(t_simbody);
  state.counters["simbody/multibody"] = median(ratio);
}
BENCHMARK(BM_PlantRatio)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"armature", "dynamics"});

}  // namespace

BENCHMARK_MAIN();
