#pragma once
// The residuals and Jacobians of one E_rot, E_reg and E_con term (Sumner et al. 2007, Sec. 4),
// unweighted. free_ed_residuals / free_ed_jacobian and FreeEDSolver's normal equations are all
// built from these, so the tested Jacobian is the one the solver uses.
#include <Eigen/Core>

namespace demea::edit::terms {

using Vector12 = Eigen::Matrix<double, 12, 1>;
using Matrix3x12 = Eigen::Matrix<double, 3, 12>;

// Rot(A) = sum over column pairs (c_i . c_j)^2 + sum over columns (c_i . c_i - 1)^2: six
// residuals (c0.c1, c0.c2, c1.c2, c0.c0 - 1, c1.c1 - 1, c2.c2 - 1) and their derivatives with
// respect to the 9 row-major entries a[3 r + c] = A(r, c).
struct RotationTerm {
  Eigen::Matrix<double, 6, 1> residual;
  Eigen::Matrix<double, 6, 9> jacobian;
};
inline RotationTerm rotation_term(const double* a) {
  RotationTerm t;
  t.jacobian.setZero();
  static constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int p = 0; p < 3; ++p) {
    const int i = kPairs[p][0], j = kPairs[p][1];
    t.residual(p) = 0;
    for (int r = 0; r < 3; ++r) {
      t.residual(p) += a[3 * r + i] * a[3 * r + j];
      t.jacobian(p, 3 * r + i) = a[3 * r + j];
      t.jacobian(p, 3 * r + j) = a[3 * r + i];
    }
  }
  for (int i = 0; i < 3; ++i) {
    t.residual(3 + i) = -1.0;
    for (int r = 0; r < 3; ++r) {
      t.residual(3 + i) += a[3 * r + i] * a[3 * r + i];
      t.jacobian(3 + i, 3 * r + i) = 2 * a[3 * r + i];
    }
  }
  return t;
}

// E_reg for the directed edge l -> m: A_l (g_m - g_l) + g_l + t_l - (g_m + t_m). jacobian_from
// holds the derivatives with respect to node l's 12 unknowns (A_l row-major, t_l); with respect
// to node m's they are (0, -I).
struct RegularisationTerm {
  Eigen::Vector3d residual;
  Matrix3x12 jacobian_from;
};
inline RegularisationTerm regularisation_term(const double* a_l, const Eigen::Vector3d& g_l, const Eigen::Vector3d& t_l,
                                              const Eigen::Vector3d& g_m, const Eigen::Vector3d& t_m) {
  RegularisationTerm t;
  const Eigen::Vector3d d = g_m - g_l;
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> A(a_l);
  t.residual = A * d + g_l + t_l - g_m - t_m;
  t.jacobian_from.setZero();
  for (int r = 0; r < 3; ++r) {
    t.jacobian_from.block<1, 3>(r, 3 * r) = d.transpose();
    t.jacobian_from(r, 9 + r) = 1.0;
  }
  return t;
}

// E_con for a handle on node l: g_l + t_l - target; its derivative is I with respect to t_l.
inline Eigen::Vector3d constraint_residual(const Eigen::Vector3d& g_l, const Eigen::Vector3d& t_l,
                                           const Eigen::Vector3d& target) {
  return g_l + t_l - target;
}

}  // namespace demea::edit::terms
