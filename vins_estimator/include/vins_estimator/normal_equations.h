// Shared kernels of the window solver and the marginalization: Ceres' robust-loss correction and
// the accumulation of one residual block's J^T J and J^T r into dense normal equations.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace ceres {
class LossFunction;
}  // namespace ceres

namespace vins_estimator {
namespace normal_equations {

// Robust loss (Triggs et al., "Bundle adjustment - a modern synthesis", as Ceres' Corrector):
// scaling r and J so that 1/2 |r'|^2's gradient and Gauss-Newton Hessian match those of
// 1/2 rho(|r|^2); plain sqrt(rho') scaling where rho'' <= 0 (Huber, Cauchy).
class RobustCorrection {
 public:
  // `rho` = loss(|r|^2) and its two derivatives.
  RobustCorrection(const double rho[3], double squared_norm);
  // J (row-major, r.size() x cols) in place; call for every block before correctResidual().
  void correctJacobian(const Eigen::Ref<const Eigen::VectorXd>& r, double* J, int cols) const;
  void correctResidual(Eigen::Ref<Eigen::VectorXd> r) const { r *= residual_scaling_; }
  // True where the loss is locally quadratic (Huber's inner region): r and J stay as they are.
  bool isIdentity() const {
    return sqrt_rho1_ == 1.0 && residual_scaling_ == 1.0 && alpha_sq_norm_ == 0.0;
  }

 private:
  double sqrt_rho1_ = 1.0;
  double residual_scaling_ = 1.0;
  double alpha_sq_norm_ = 0.0;
};

// One block of a residual's tangent Jacobian: row-major (rows x tangent_size), and the block's
// first column in the normal equations.
struct JacobianBlock {
  const double* jacobian = nullptr;
  int tangent_size = 0;
  int offset = 0;
};

// g += J^T r for a residual of `rows` rows over `blocks`.
void addGradient(const std::vector<JacobianBlock>& blocks, int rows, const double* r, double* g);

// H += J^T J (upper triangle only, column-major with leading dimension ld) and g += J^T r for a
// residual of `rows` rows over `blocks` (any order; each block at most once).
class Accumulator {
 public:
  void add(const std::vector<JacobianBlock>& blocks, int rows, const double* r, double* H,
           int ld, double* g);

 private:
  Eigen::MatrixXd dense_jacobian_, dense_product_;  // scratch for tall residuals
};

// H (na x nb block at H, column-major, leading dimension ld) += A^T B for row-major A (m x na)
// and B (m x nb).
void addTransposedProduct(const double* A, int na, const double* B, int nb, int m, double* H,
                          int ld);

// One camera-side block of an eliminated variable's coupling row w: the block's first column in
// the normal equations, its size, and where it starts in w.
struct CouplingBlock {
  int offset = 0;
  int size = 0;
  int row_offset = 0;
};

// H (upper triangle, column-major, leading dimension ld) -= s w w^T over the blocks of one
// coupling row, sorted by offset: one eliminated variable's term of a Schur complement.
void subtractScaledOuterProduct(const double* w, const std::vector<CouplingBlock>& blocks,
                                double s, double* H, int ld);

// The two compiled variants of the two kernels above (vins_estimator/simd.h), for tests and
// benchmarks: the functions above call the first where simd::hasAvx2Fma(), else the second.
void addTransposedProductAvx2Fma(const double* A, int na, const double* B, int nb, int m,
                                 double* H, int ld);
void addTransposedProductBaseline(const double* A, int na, const double* B, int nb, int m,
                                  double* H, int ld);
void subtractScaledOuterProductAvx2Fma(const double* w, const std::vector<CouplingBlock>& blocks,
                                       double s, double* H, int ld);
void subtractScaledOuterProductBaseline(const double* w, const std::vector<CouplingBlock>& blocks,
                                        double s, double* H, int ld);

// Copies the upper triangle of a square column-major matrix onto its lower triangle.
void mirrorUpperTriangle(Eigen::MatrixXd& H);

}  // namespace normal_equations
}  // namespace vins_estimator
