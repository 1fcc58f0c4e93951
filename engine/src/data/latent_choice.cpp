#include "demea/data/latent_choice.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <iterator>
#include <numeric>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"

namespace demea {

namespace {
constexpr int kLatentSizes[] = {8, 16, 32, 64};
}

double VarianceSpectrum::total() const { return std::accumulate(variances.begin(), variances.end(), 0.0); }

int VarianceSpectrum::components_for(double share) const {
  const double goal = share * total();
  if (!(total() > 0)) return 0;
  double sum = 0;
  for (size_t k = 0; k < variances.size(); ++k) {
    sum += variances[k];
    if (sum >= goal) return int(k + 1);
  }
  return int(variances.size());
}

double VarianceSpectrum::explained_by(int components) const {
  if (!(total() > 0)) return 1.0;
  const size_t n = std::min(variances.size(), size_t(std::max(components, 0)));
  return std::accumulate(variances.begin(), variances.begin() + std::ptrdiff_t(n), 0.0) / total();
}

VarianceSpectrum principal_variances(const Eigen::MatrixXd& samples) {
  if (samples.rows() == 0) throw Error("principal_variances: no samples");
  const Eigen::MatrixXd centred = samples.rowwise() - samples.colwise().mean();
  const Eigen::MatrixXd gram = centred.rows() <= centred.cols() ? Eigen::MatrixXd(centred * centred.transpose())
                                                                 : Eigen::MatrixXd(centred.transpose() * centred);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram, Eigen::EigenvaluesOnly);
  VarianceSpectrum spectrum;
  const double scale = 1.0 / double(std::max<Eigen::Index>(samples.rows() - 1, 1));
  // Rounding leaves the null space with values near zero of either sign.
  const double floor = 1e-12 * std::max(solver.eigenvalues().cwiseAbs().maxCoeff(), 0.0);
  for (Eigen::Index k = solver.eigenvalues().size() - 1; k >= 0; --k)
    if (solver.eigenvalues()(k) > floor) spectrum.variances.push_back(solver.eigenvalues()(k) * scale);
  return spectrum;
}

int latent_size_for(int components) {
  for (int size : kLatentSizes)
    if (components <= size) return size;
  return kLatentSizes[std::size(kLatentSizes) - 1];
}

LatentChoice choose_latent_size(const Dataset& data, double share, int64_t max_samples) {
  const std::vector<int64_t> indices = data.training_indices();
  if (indices.empty()) throw Error(data.dir(), "no training samples to choose a latent size from");
  const int64_t rows = std::min<int64_t>(int64_t(indices.size()), std::max<int64_t>(max_samples, 1));
  const int64_t coordinates = data.train().vertices() * 3;
  Eigen::MatrixXd samples(rows, coordinates);
  for (int64_t r = 0; r < rows; ++r) {
    const int64_t i = indices[size_t(r * int64_t(indices.size()) / rows)];
    samples.row(r) = Eigen::Map<const Eigen::RowVectorXf>(data.train().sample(i), coordinates).cast<double>();
  }
  const VarianceSpectrum spectrum = principal_variances(samples);
  LatentChoice choice;
  choice.share = share;
  choice.components = spectrum.components_for(share);
  choice.latent = latent_size_for(choice.components);
  choice.explained = spectrum.explained_by(choice.latent);
  choice.samples = rows;
  return choice;
}

}  // namespace demea
