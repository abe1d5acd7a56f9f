// Counts heap allocations: this binary replaces the global operator new.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "sampled_loop.h"

namespace {
std::atomic<long> g_allocations{0};
}

// GCC at -O1 (the asan preset) inlines these into gtest's test factory and then reports free()
// on a pointer from operator new; they are a matched pair (malloc / free) by construction.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace dac::systems {
namespace {

std::unique_ptr<Diagram> MakeLoop() {
  DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<test::Plant>("plant");
  auto* controller = builder.AddNamedSystem<test::SampledController>("controller", 3.0, 0.001);
  builder.Connect(plant->get_x_output_port(), controller->get_x_input_port());
  builder.Connect(controller->get_u_output_port(), plant->get_u_input_port());
  builder.ExportOutput(plant->get_x_output_port(), "x");
  return builder.Build("loop");
}

TEST(Allocation, OutputEvaluationAllocatesNothing) {
  auto diagram = MakeLoop();
  auto context = diagram->CreateDefaultContext();
  diagram->get_output_port(0).Eval(*context);
  const long before = g_allocations;
  for (int k = 0; k < 1000; ++k) {
    context->get_mutable_continuous_state()[0] = k;
    EXPECT_EQ(diagram->get_output_port(0).Eval(*context)[0], k);
  }
  EXPECT_EQ(g_allocations - before, 0);
}

TEST(Allocation, SimulatorStepsAllocateNothingAfterInitialize) {
  auto diagram = MakeLoop();
  for (IntegratorScheme scheme : {IntegratorScheme::kCvodeBdf, IntegratorScheme::kCvodeAdams,
                                  IntegratorScheme::kArkodeExplicitRk}) {
    SimulatorConfig config;
    config.integrator = scheme;
    config.nonlinear_solver = NonlinearSolverType::kFixedPoint;
    config.progress_bar = false;
    Simulator simulator(*diagram, nullptr, config);
    simulator.Initialize();
    simulator.AdvanceTo(0.01);  // first steps: let every buffer reach its size
    const long before = g_allocations;
    const int64_t steps_before = simulator.get_statistics().steps;
    simulator.AdvanceTo(0.5);
    const long allocations = g_allocations - before;
    const int64_t steps = simulator.get_statistics().steps - steps_before;
    EXPECT_GT(steps, 400);
    EXPECT_EQ(allocations, 0) << allocations << " allocations over " << steps << " steps";
    std::printf("scheme %d: %ld allocations over %ld steps\n", static_cast<int>(scheme),
                allocations, static_cast<long>(steps));
  }
}

}  // namespace
}  // namespace dac::systems
