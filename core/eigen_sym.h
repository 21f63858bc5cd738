// Eigen-decomposition of a small symmetric matrix in plain value types (Eigen stays inside the .cc). Pure; thread-safe.
#pragma once

#include <vector>

namespace fieldtune {

struct SymmetricEigen {
  std::vector<double> values;                 // descending, as R's eigen()
  std::vector<std::vector<double>> vectors;   // vectors[j] is the unit eigenvector of values[j]
};

// `matrix` is k x k and symmetric (only the lower triangle is read). Each eigenvector's sign is made
// deterministic: its largest-magnitude component (the first such) is positive. R's eigen() (LAPACK dsyevr)
// follows no such rule, so compare eigenvectors with R's up to sign.
SymmetricEigen DecomposeSymmetric(const std::vector<std::vector<double>>& matrix);

}  // namespace fieldtune
