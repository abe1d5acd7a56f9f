// The link-order guard (systems/README.md): this binary links Simbody's libSimTKmath, which exports
// its own old copies of SUNDIALS' N_V* symbols. If Simbody is bound first, SUNLinSol_Dense returns
// NULL and CVODE runs without its linear solver. This test fails loudly if that happens.
// Compiled as C++17 without NDEBUG (it includes Simbody).
#include <Simbody.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "dac/systems/analysis/simulator.h"

namespace {

TEST(LinkOrder, CvodeDenseLinearSolverIsCreatedNextToSimbody) {
  // Use Simbody for real so that its libraries are needed at run time.
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  system.realizeTopology();
  EXPECT_EQ(matter.getNumBodies(), 1);

  SUNContext context = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &context), 0);
  N_Vector y = N_VNew_Serial(4, context);
  ASSERT_NE(y, nullptr);
  SUNMatrix a = SUNDenseMatrix(4, 4, context);
  ASSERT_NE(a, nullptr);
  SUNLinearSolver solver = SUNLinSol_Dense(y, a, context);
  EXPECT_NE(solver, nullptr) << "SUNLinSol_Dense returned NULL: Simbody's N_V* copies won; link "
                                "SUNDIALS before Simbody";
  if (solver != nullptr) SUNLinSolFree(solver);
  SUNMatDestroy(a);
  N_VDestroy(y);
  SUNContext_Free(&context);
}

}  // namespace
