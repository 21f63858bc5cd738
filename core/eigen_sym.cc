// Symmetric eigen-decomposition through Eigen's self-adjoint solver, reordered to descending eigenvalues.
#include "core/eigen_sym.h"

#include <cmath>

#include <Eigen/Dense>

namespace fieldtune {

SymmetricEigen DecomposeSymmetric(const std::vector<std::vector<double>>& matrix) {
  const int k = static_cast<int>(matrix.size());
  Eigen::MatrixXd m(k, k);
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j <= i; ++j) m(i, j) = m(j, i) = matrix[i][j];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m);
  SymmetricEigen out;
  out.values.resize(k);
  out.vectors.assign(k, std::vector<double>(k));
  for (int j = 0; j < k; ++j) {
    const int src = k - 1 - j;  // Eigen sorts ascending
    out.values[j] = solver.eigenvalues()(src);
    Eigen::VectorXd v = solver.eigenvectors().col(src);
    int big = 0;
    for (int i = 1; i < k; ++i) {
      if (std::abs(v(i)) > std::abs(v(big)) + 1e-12) big = i;
    }
    if (v(big) < 0) v = -v;
    for (int i = 0; i < k; ++i) out.vectors[j][i] = v(i);
  }
  return out;
}

}  // namespace fieldtune
