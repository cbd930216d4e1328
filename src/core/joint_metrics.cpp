/// @file
/// @brief MPJPE and jitter.
#include "gears/core/joint_metrics.hpp"

#include "gears/core/error.hpp"

namespace gears {

std::vector<double> per_joint_error(const MatrixXfR& pred, const MatrixXfR& gt) {
  GEARS_CHECK(pred.rows() == gt.rows() && pred.cols() == gt.cols() && pred.cols() % 3 == 0,
              "MPJPE needs joints of equal shape, got ", pred.rows(), "×", pred.cols(), " and ",
              gt.rows(), "×", gt.cols());
  const Eigen::Index T = pred.rows(), J = pred.cols() / 3;
  std::vector<double> error(static_cast<size_t>(J), 0.0);
  if (T == 0) return error;
  for (Eigen::Index j = 0; j < J; ++j) {
    double sum = 0;
    for (Eigen::Index t = 0; t < T; ++t)
      sum += (pred.block<1, 3>(t, 3 * j) - gt.block<1, 3>(t, 3 * j)).cast<double>().norm();
    error[static_cast<size_t>(j)] = sum / static_cast<double>(T);
  }
  return error;
}

double mpjpe_of(const std::vector<double>& joint_error) {
  if (joint_error.empty()) return 0.0;
  double sum = 0;
  for (double e : joint_error) sum += e;
  return sum / static_cast<double>(joint_error.size());
}

double mpjpe(const MatrixXfR& pred, const MatrixXfR& gt) {
  return mpjpe_of(per_joint_error(pred, gt));
}

double jitter(const MatrixXfR& joints) {
  GEARS_CHECK(joints.cols() % 3 == 0, "jitter needs #T by 3J joints, got ", joints.cols(),
              " columns");
  const Eigen::Index T = joints.rows(), J = joints.cols() / 3;
  if (T < 3 || J == 0) return 0.0;
  double sum = 0;
  for (Eigen::Index t = 1; t + 1 < T; ++t)
    for (Eigen::Index j = 0; j < J; ++j)
      sum += (joints.block<1, 3>(t + 1, 3 * j) - 2 * joints.block<1, 3>(t, 3 * j) +
              joints.block<1, 3>(t - 1, 3 * j))
                 .cast<double>()
                 .norm();
  return sum / static_cast<double>((T - 2) * J);
}

}  // namespace gears
