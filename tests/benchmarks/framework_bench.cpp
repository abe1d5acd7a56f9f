// dac_bench_framework — what the framework costs over the same arithmetic written by hand.
//
// BM_DiagramChain/K vs BM_HandWrittenChain/K: K blocks in a diagram, each a 7×7 matrix gain on a
// 7-vector (the arm's joint space); change the diagram input, evaluate the last output.
// BM_VirtualCallChain/K: the hand-written chain with one out-of-line virtual call per block.
// BM_SimulateOscillator vs BM_RawCvodeOscillator: a harmonic oscillator over 10 s with the
// Simulator and with CVODE called by hand, same integrator and tolerances.
#include <benchmark/benchmark.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <memory>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/gain.h"

namespace {

using dac::systems::Context;
using dac::systems::DiagramBuilder;
using dac::systems::Gain;

constexpr int kJoints = 7;

std::vector<Eigen::MatrixXd> RandomGains(int count) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<Eigen::MatrixXd> gains;
  for (int k = 0; k < count; ++k) {
    Eigen::MatrixXd m(kJoints, kJoints);
    for (int i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
    gains.push_back(m);
  }
  return gains;
}

void BM_DiagramChain(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const auto gains = RandomGains(k);
  DiagramBuilder builder;
  std::vector<Gain*> blocks;
  for (int i = 0; i < k; ++i) blocks.push_back(builder.AddSystem<Gain>(gains[i]));
  for (int i = 1; i < k; ++i) {
    builder.Connect(blocks[i - 1]->get_output_port(0), blocks[i]->get_input_port(0));
  }
  builder.ExportInput(blocks.front()->get_input_port(0), "u");
  builder.ExportOutput(blocks.back()->get_output_port(0), "y");
  auto diagram = builder.Build("chain");
  auto context = diagram->CreateDefaultContext();
  const auto& input = diagram->get_input_port(0);
  const auto& output = diagram->get_output_port(0);
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(kJoints, -1, 1);
  for (auto _ : state) {
    u[0] += 1e-9;
    input.FixValue(context.get(), u);
    benchmark::DoNotOptimize(output.Eval(*context).data());
  }
}

void BM_HandWrittenChain(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const auto gains = RandomGains(k);
  std::vector<Eigen::VectorXd> buffers(static_cast<size_t>(k), Eigen::VectorXd::Zero(kJoints));
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(kJoints, -1, 1);
  Eigen::VectorXd fixed = u;  // the copy the diagram makes of its fixed input
  for (auto _ : state) {
    u[0] += 1e-9;
    fixed = u;
    buffers[0].noalias() = gains[0] * fixed;
    for (int i = 1; i < k; ++i) buffers[i].noalias() = gains[i] * buffers[i - 1];
    benchmark::DoNotOptimize(buffers.back().data());
  }
}

// The hand-written chain again, but with each block's arithmetic behind one virtual call that is
// not inlined: the floor for any design that calls each block once (a diagram cannot inline its
// blocks' calcs). BM_DiagramChain / BM_VirtualCallChain is what the framework adds over that.
class HandBlock {
 public:
  virtual ~HandBlock() = default;
  virtual void Calc(const Eigen::VectorXd& u, Eigen::VectorXd* y) const = 0;
};

class HandGain : public HandBlock {
 public:
  explicit HandGain(Eigen::MatrixXd k) : k_(std::move(k)) {}
  __attribute__((noinline)) void Calc(const Eigen::VectorXd& u, Eigen::VectorXd* y) const override {
    y->noalias() = k_ * u;
  }

 private:
  Eigen::MatrixXd k_;
};

void BM_VirtualCallChain(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  std::vector<std::unique_ptr<HandBlock>> blocks;
  for (auto& gain : RandomGains(k)) blocks.push_back(std::make_unique<HandGain>(std::move(gain)));
  std::vector<Eigen::VectorXd> buffers(static_cast<size_t>(k), Eigen::VectorXd::Zero(kJoints));
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(kJoints, -1, 1);
  Eigen::VectorXd fixed = u;
  for (auto _ : state) {
    u[0] += 1e-9;
    fixed = u;
    blocks[0]->Calc(fixed, &buffers[0]);
    for (int i = 1; i < k; ++i) blocks[i]->Calc(buffers[i - 1], &buffers[i]);
    benchmark::DoNotOptimize(buffers.back().data());
  }
}

BENCHMARK(BM_DiagramChain)->Arg(1)->Arg(10)->Arg(100);
BENCHMARK(BM_HandWrittenChain)->Arg(1)->Arg(10)->Arg(100);
BENCHMARK(BM_VirtualCallChain)->Arg(1)->Arg(10)->Arg(100);

// ẋ = v, v̇ = −ω² x.
class Oscillator final : public dac::systems::LeafSystem {
 public:
  explicit Oscillator(double omega) : omega_squared_(omega * omega) {
    DeclareContinuousState(Eigen::Vector2d(1.0, 0.0));
  }
  void DoCalcTimeDerivatives(const Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const override {
    const auto x = context.get_continuous_state();
    derivatives[0] = x[1];
    derivatives[1] = -omega_squared_ * x[0];
  }

 private:
  double omega_squared_;
};

constexpr double kOmega = 2.0 * 3.14159265358979323846;
constexpr double kDuration = 10.0;
constexpr double kRtol = 1e-8, kAtol = 1e-10;

void BM_SimulateOscillator(benchmark::State& state) {
  Oscillator oscillator(kOmega);
  dac::systems::SimulatorConfig config;
  config.relative_tolerance = kRtol;
  config.absolute_tolerance = kAtol;
  config.progress_bar = false;
  for (auto _ : state) {
    dac::systems::Simulator simulator(oscillator, nullptr, config);
    simulator.AdvanceTo(kDuration);
    benchmark::DoNotOptimize(simulator.get_context().get_continuous_state()[0]);
    state.counters["steps"] = static_cast<double>(simulator.get_statistics().steps);
  }
}

int RawRhs(double, N_Vector y, N_Vector ydot, void*) {
  const double* x = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = x[1];
  d[1] = -kOmega * kOmega * x[0];
  return 0;
}

void BM_RawCvodeOscillator(benchmark::State& state) {
  for (auto _ : state) {
    SUNContext ctx = nullptr;
    SUNContext_Create(nullptr, &ctx);
    N_Vector y = N_VNew_Serial(2, ctx);
    N_VGetArrayPointer(y)[0] = 1.0;
    N_VGetArrayPointer(y)[1] = 0.0;
    void* mem = CVodeCreate(CV_BDF, ctx);
    CVodeInit(mem, RawRhs, 0.0, y);
    CVodeSStolerances(mem, kRtol, kAtol);
    CVodeSetMaxNumSteps(mem, 10000000);
    SUNMatrix a = SUNDenseMatrix(2, 2, ctx);
    SUNLinearSolver ls = SUNLinSol_Dense(y, a, ctx);
    if (ls == nullptr) throw std::runtime_error("SUNLinSol_Dense returned NULL");
    CVodeSetLinearSolver(mem, ls, a);
    double t = 0.0;
    CVode(mem, kDuration, y, &t, CV_NORMAL);
    benchmark::DoNotOptimize(N_VGetArrayPointer(y)[0]);
    long steps = 0;
    CVodeGetNumSteps(mem, &steps);
    state.counters["steps"] = static_cast<double>(steps);
    CVodeFree(&mem);
    SUNLinSolFree(ls);
    SUNMatDestroy(a);
    N_VDestroy(y);
    SUNContext_Free(&ctx);
  }
}

BENCHMARK(BM_SimulateOscillator)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RawCvodeOscillator)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
