// Plausibility of the editing solvers (issues 11 and 28), run by hand:
//   edit_plausibility [BUNDLE] [--drags N] [--weights w1,w2,...] [--solver learned|ed|hybrid]
// N random one-node drags on the bundle's mean pose (a random node moved by 5-15% of the
// bounding-box diagonal in a uniformly random direction, default solver settings apart from the
// solver and the prior weight): per weight the distribution of the resulting latents' Mahalanobis radius over the
// bundle's latent statistics, whether each latent stays inside the training range [min, max] per
// dimension, and each mesh's edge-length distortion against the template, compared with the worst
// of 1000 reference poses. The repo holds no training set, so the reference poses are decoded
// latents drawn from the prior N(mean, std^2), kept within the prior's 99% radius.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "demea/edit/editor.hpp"
#include "demea/geometry/metrics.hpp"

namespace {

using namespace demea;
using namespace demea::edit;

// The 99% quantile of the chi distribution with D degrees of freedom (Wilson-Hilferty).
double chi_quantile_99(int dims) {
  const double z = 2.326347874, k = dims;
  const double c = 1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k));
  return std::sqrt(k * c * c * c);
}

struct Distortion {
  double max = 0, mean = 0;
};
Distortion distortion(const Vertices& mesh, const MeshTemplate& t) {
  const Eigen::VectorXd d = edge_length_distortion(mesh, t.mesh.V, t.mesh.F);
  return {d.maxCoeff(), d.mean()};
}

std::string quantiles(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))]; };
  char text[200];
  std::snprintf(text, sizeof text, "min %.3g  p25 %.3g  median %.3g  p75 %.3g  p95 %.3g  max %.3g", at(0), at(0.25),
                at(0.5), at(0.75), at(0.95), at(1));
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bundle = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea";
  int drags = 100;
  std::vector<double> weights = {kDefaultPriorWeight};
  SolverKind kind = SolverKind::Learned;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--drags" && i + 1 < argc) {
      drags = std::stoi(argv[++i]);
    } else if (a == "--weights" && i + 1 < argc) {
      weights.clear();
      std::stringstream s(argv[++i]);
      for (std::string item; std::getline(s, item, ',');) weights.push_back(std::stod(item));
    } else if (a == "--solver" && i + 1 < argc) {
      kind = parse_solver_kind(argv[++i]);
    } else {
      bundle = a;
    }
  }
  const auto model = Model::load(bundle);
  const MeshTemplate& t = model->mesh_template();
  const LatentStats& stats = model->latent_stats();
  const int D = model->latent_size();
  const double diagonal = bounding_box_diagonal(t.mesh.V), bound = chi_quantile_99(D);
  std::printf("%s: %d nodes, latent %d, bbox diagonal %.4g %s, prior bound (99%% radius) %.3f\n", bundle.c_str(),
              model->handle_count(), D, diagonal, model->info().units.c_str(), bound);

  std::mt19937 rng(2024);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::vector<float>> reference;
  while (reference.size() < 1000) {
    std::vector<float> z(static_cast<size_t>(D));
    for (int d = 0; d < D; ++d) z[static_cast<size_t>(d)] = static_cast<float>(stats.mean[static_cast<size_t>(d)] + normal(rng) * stats.std[static_cast<size_t>(d)]);
    if (mahalanobis_radius(stats, z) <= bound) reference.push_back(z);
  }
  double worst_max = 0, worst_mean = 0;
  for (const auto& mesh : model->decode_batch(reference)) {
    const Distortion d = distortion(mesh, t);
    worst_max = std::max(worst_max, d.max);
    worst_mean = std::max(worst_mean, d.mean);
  }
  std::printf("reference poses (1000 from the prior): worst edge distortion max %.4f, worst mean %.4f\n", worst_max,
              worst_mean);

  Editor editor(*model);
  const Vertices start_nodes = editor.current_nodes(stats.mean);
  std::uniform_int_distribution<int> pick(0, model->handle_count() - 1);
  std::uniform_real_distribution<double> length(0.05, 0.15);
  struct Drag {
    int node;
    Eigen::Vector3d offset;
  };
  std::vector<Drag> plan;
  for (int k = 0; k < drags; ++k) {
    Eigen::Vector3d dir(normal(rng), normal(rng), normal(rng));
    plan.push_back({pick(rng), length(rng) * diagonal * dir.normalized()});
  }
  for (double w : weights) {
    SolveOptions options;
    options.kind = kind;
    options.learned.prior_weight = w;
    std::vector<double> radius, dmax, dmean, followed, seconds;
    int in_bound = 0, in_range = 0, within_distortion = 0, reached = 0;
    for (const Drag& drag : plan) {
      const Eigen::Vector3d target = start_nodes.row(drag.node).transpose() + drag.offset;
      const SolveResult r = editor.solve({{drag.node, false, target}}, stats.mean, options);
      radius.push_back(mahalanobis_radius(stats, r.latent));
      in_bound += radius.back() <= bound;
      bool range = true;
      for (int d = 0; d < D; ++d)
        range = range && r.latent[static_cast<size_t>(d)] >= stats.min[static_cast<size_t>(d)] &&
                r.latent[static_cast<size_t>(d)] <= stats.max[static_cast<size_t>(d)];
      in_range += range;
      const Distortion d = distortion(r.vertices, t);
      dmax.push_back(d.max);
      dmean.push_back(d.mean);
      within_distortion += d.max <= worst_max;
      followed.push_back(1.0 - r.residual_max / drag.offset.norm());
      reached += r.residual_max <= 0.02 * diagonal;
      seconds.push_back(r.seconds);
    }
    std::printf("\n%s solver, prior weight %g, %d drags:\n", solver_kind_name(kind), w, drags);
    std::printf("  Mahalanobis radius      %s; inside %.2f: %d/%d\n", quantiles(radius).c_str(), bound, in_bound, drags);
    std::printf("  latent in training [min, max] per dimension: %d/%d\n", in_range, drags);
    std::printf("  edge distortion (max)   %s; within the worst reference %.4f: %d/%d\n", quantiles(dmax).c_str(),
                worst_max, within_distortion, drags);
    std::printf("  edge distortion (mean)  %s\n", quantiles(dmean).c_str());
    std::printf("  share of the drag followed (1 - residual / drag) %s\n", quantiles(followed).c_str());
    std::printf("  target reached within 2%% of the diagonal: %d/%d\n", reached, drags);
    std::printf("  seconds per solve       %s\n", quantiles(seconds).c_str());
  }
  return 0;
}
