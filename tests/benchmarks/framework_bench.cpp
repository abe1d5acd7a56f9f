// dac_bench_framework — what the framework costs over the same arithmetic written by hand.
//
// BM_DiagramChain/K vs BM_HandWrittenChain/K: K blocks in a diagram, each a 7×7 matrix gain on a
// 7-vector (the arm's joint space); change the diagram input, evaluate the last output.
// BM_VirtualCallChain/K: the hand-written chain with one out-of-line virtual call per block.
// BM_ChainRatios/K: the three in turn, with their ratios as counters (robust to a noisy machine).
// BM_SimulateOscillator vs BM_RawCvodeOscillator: a harmonic oscillator over 10 s with the
// Simulator and with CVODE called by hand, same integrator and tolerances.
#include <benchmark/benchmark.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <chrono>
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

// Each chain: Evaluate() changes the input and computes the last output, once.
class DiagramChain {
 public:
  explicit DiagramChain(int k) {
    const auto gains = RandomGains(k);
    DiagramBuilder builder;
    std::vector<Gain*> blocks;
    for (int i = 0; i < k; ++i) blocks.push_back(builder.AddSystem<Gain>(gains[i]));
    for (int i = 1; i < k; ++i) {
      builder.Connect(blocks[i - 1]->get_output_port(), blocks[i]->get_input_port());
    }
    builder.ExportInput(blocks.front()->get_input_port(), "u");
    builder.ExportOutput(blocks.back()->get_output_port(), "y");
    diagram_ = builder.Build("chain");
    context_ = diagram_->CreateDefaultContext();
    input_ = &diagram_->get_input_port(0);
    output_ = &diagram_->get_output_port(0);
  }
  void Evaluate() {
    u_[0] += 1e-9;
    input_->FixValue(context_.get(), u_);
    benchmark::DoNotOptimize(output_->Eval(*context_).data());
  }

 private:
  std::unique_ptr<dac::systems::Diagram> diagram_;
  std::unique_ptr<Context> context_;
  const dac::systems::InputPort* input_ = nullptr;
  const dac::systems::OutputPort* output_ = nullptr;
  Eigen::VectorXd u_ = Eigen::VectorXd::LinSpaced(kJoints, -1, 1);
};

// The same arithmetic by hand, inlined in one loop, buffers preallocated.
class HandWrittenChain {
 public:
  explicit HandWrittenChain(int k)
      : gains_(RandomGains(k)), buffers_(static_cast<size_t>(k), Eigen::VectorXd::Zero(kJoints)) {}
  void Evaluate() {
    u_[0] += 1e-9;
    fixed_ = u_;  // the copy the diagram makes of its fixed input
    buffers_[0].noalias() = gains_[0] * fixed_;
    for (size_t i = 1; i < gains_.size(); ++i) buffers_[i].noalias() = gains_[i] * buffers_[i - 1];
    benchmark::DoNotOptimize(buffers_.back().data());
  }

 private:
  std::vector<Eigen::MatrixXd> gains_;
  std::vector<Eigen::VectorXd> buffers_;
  Eigen::VectorXd u_ = Eigen::VectorXd::LinSpaced(kJoints, -1, 1);
  Eigen::VectorXd fixed_ = u_;
};

// The hand-written chain with each block's arithmetic behind one virtual call that is not
// inlined: the floor for any design that calls each block once (a diagram cannot inline its
// blocks' calcs). DiagramChain / VirtualCallChain is what the framework adds over that floor.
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

class VirtualCallChain {
 public:
  explicit VirtualCallChain(int k)
      : buffers_(static_cast<size_t>(k), Eigen::VectorXd::Zero(kJoints)) {
    for (auto& gain : RandomGains(k))
      blocks_.push_back(std::make_unique<HandGain>(std::move(gain)));
  }
  void Evaluate() {
    u_[0] += 1e-9;
    fixed_ = u_;
    blocks_[0]->Calc(fixed_, &buffers_[0]);
    for (size_t i = 1; i < blocks_.size(); ++i) blocks_[i]->Calc(buffers_[i - 1], &buffers_[i]);
    benchmark::DoNotOptimize(buffers_.back().data());
  }

 private:
  std::vector<std::unique_ptr<HandBlock>> blocks_;
  std::vector<Eigen::VectorXd> buffers_;
  Eigen::VectorXd u_ = Eigen::VectorXd::LinSpaced(kJoints, -1, 1);
  Eigen::VectorXd fixed_ = u_;
};

template <class Chain>
void BM_Chain(benchmark::State& state) {
  Chain chain(static_cast<int>(state.range(0)));
  for (auto _ : state) chain.Evaluate();
}

void BM_DiagramChain(benchmark::State& state) { BM_Chain<DiagramChain>(state); }
void BM_HandWrittenChain(benchmark::State& state) { BM_Chain<HandWrittenChain>(state); }
void BM_VirtualCallChain(benchmark::State& state) { BM_Chain<VirtualCallChain>(state); }

// The three chains in turn, a batch of evaluations each, many times over: the counters are the
// medians of the per-turn times (ns per evaluation) and ratios. Sharing every slow or fast phase
// of a noisy machine, these ratios hold where those of the separate runs above can drift.
void BM_ChainRatios(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  DiagramChain diagram(k);
  HandWrittenChain hand(k);
  VirtualCallChain virtual_calls(k);
  constexpr int kBatch = 64;
  auto time_batch = [](auto& chain) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kBatch; ++i) chain.Evaluate();
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start)
               .count() /
           kBatch;
  };
  std::vector<double> d, h, v, dh, dv, vh;
  for (auto _ : state) {
    const double td = time_batch(diagram), th = time_batch(hand), tv = time_batch(virtual_calls);
    d.push_back(td);
    h.push_back(th);
    v.push_back(tv);
    dh.push_back(td / th);
    dv.push_back(td / tv);
    vh.push_back(tv / th);
  }
  auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  state.counters["diagram_ns"] = median(d);
  state.counters["hand_ns"] = median(h);
  state.counters["virtual_ns"] = median(v);
  state.counters["diagram/hand"] = median(dh);
  state.counters["diagram/virtual"] = median(dv);
  state.counters["virtual/hand"] = median(vh);
}

BENCHMARK(BM_DiagramChain)->Arg(1)->Arg(10)->Arg(100);
BENCHMARK(BM_HandWrittenChain)->Arg(1)->Arg(10)->Arg(100);
BENCHMARK(BM_VirtualCallChain)->Arg(1)->Arg(10)->Arg(100);
BENCHMARK(BM_ChainRatios)->Arg(1)->Arg(10)->Arg(100);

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
