// Dense double linear algebra of the solvers' floating-point steps (preconditioners, Newton and
// Levenberg-Marquardt steps, null directions), compiled once in dense.cpp. Each scalar type's
// solver translation unit includes only Eigen/Core here: the decompositions (LU, LDLT, SVD) and
// the matrix products were instantiated again in all eight of them, about a quarter of each
// one's compile time. Nothing here is certified: every result is a guess that an interval test
// then proves or rejects.
#pragma once

#include <Eigen/Core>

namespace kc::dense {

/// x with A x = b by LU with partial pivoting (A square; no check of regularity).
Eigen::VectorXd partial_lu_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

/// x with A x = b by LU with full pivoting; `invertible`, if given, says whether Eigen's rank
/// test found A invertible.
Eigen::VectorXd full_lu_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, bool* invertible = nullptr);

/// The inverse of A by LU with full pivoting; false (and `inverse` untouched) when the rank test
/// finds A singular.
bool full_lu_inverse(const Eigen::MatrixXd& A, Eigen::MatrixXd& inverse);

/// x with A x = b by the robust Cholesky factorisation (A symmetric).
Eigen::VectorXd ldlt_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

/// Singular values of M (Jacobi SVD), decreasing; when V is given it receives the full V.
Eigen::VectorXd singular_values(const Eigen::MatrixXd& M, Eigen::MatrixXd* V = nullptr);

/// J^T J and J^T f.
Eigen::MatrixXd gram(const Eigen::MatrixXd& J);
Eigen::VectorXd transpose_times(const Eigen::MatrixXd& J, const Eigen::VectorXd& f);

}  // namespace kc::dense
