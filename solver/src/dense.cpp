// The dense decompositions behind dense.hpp.
#include "dense.hpp"

#include <Eigen/Dense>

namespace kc::dense {

Eigen::VectorXd partial_lu_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  return Eigen::PartialPivLU<Eigen::MatrixXd>(A).solve(b);
}

Eigen::VectorXd full_lu_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, bool* invertible) {
  Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
  if (invertible) *invertible = lu.isInvertible();
  return lu.solve(b);
}

bool full_lu_inverse(const Eigen::MatrixXd& A, Eigen::MatrixXd& inverse) {
  Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
  if (!lu.isInvertible()) return false;
  inverse = lu.inverse();
  return true;
}

Eigen::VectorXd ldlt_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) { return A.ldlt().solve(b); }

Eigen::VectorXd singular_values(const Eigen::MatrixXd& M, Eigen::MatrixXd* V) {
  if (!V) return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullV);
  *V = svd.matrixV();
  return svd.singularValues();
}

Eigen::MatrixXd gram(const Eigen::MatrixXd& J) { return J.transpose() * J; }

Eigen::VectorXd transpose_times(const Eigen::MatrixXd& J, const Eigen::VectorXd& f) { return J.transpose() * f; }

}  // namespace kc::dense
