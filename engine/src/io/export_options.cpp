#include "demea/io/export_options.hpp"

#include <charconv>
#include <cmath>

#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"

namespace demea {

UpAxis parse_up_axis(const std::string& option, const std::string& text) {
  if (text == "y" || text == "Y") return UpAxis::Y;
  if (text == "z" || text == "Z") return UpAxis::Z;
  throw Error(option + " must be y or z, not '" + text + "'");
}

const char* up_axis_name(UpAxis up) { return up == UpAxis::Y ? "y" : "z"; }

AnimationEncoding parse_animation_encoding(const std::string& option, const std::string& text) {
  if (text == "auto") return AnimationEncoding::Auto;
  if (text == "targets") return AnimationEncoding::MorphTargets;
  if (text == "baked") return AnimationEncoding::BakedKeyframes;
  throw Error(option + " must be auto, targets or baked, not '" + text + "'");
}

double parse_export_scale(const std::string& option, const std::string& text, const std::string& data_units) {
  if (text == "m" || text == "cm" || text == "mm") return units_to_metres(data_units) / units_to_metres(text);
  double value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !(value > 0) || !std::isfinite(value))
    throw Error(option + " must be a positive number or one of m, cm, mm, not '" + text + "'");
  return value;
}

Vertices to_file_frame(const Vertices& V, UpDirection data_up, UpAxis up, double scale) {
  Vertices y_up(V.rows(), 3);
  const int s = data_up.sign < 0 ? -1 : 1;
  switch (data_up.axis) {
    case 0:  // +-X up: a quarter turn about z
      y_up.col(0) = -s * V.col(1);
      y_up.col(1) = s * V.col(0);
      y_up.col(2) = V.col(2);
      break;
    case 2:  // +-Z up: a quarter turn about x
      y_up.col(0) = V.col(0);
      y_up.col(1) = s * V.col(2);
      y_up.col(2) = -s * V.col(1);
      break;
    default:  // +Y as it is, -Y a half turn about x
      y_up.col(0) = V.col(0);
      y_up.col(1) = s * V.col(1);
      y_up.col(2) = s * V.col(2);
  }
  if (up == UpAxis::Y) return y_up * scale;
  Vertices out(V.rows(), 3);
  out.col(0) = y_up.col(0) * scale;
  out.col(1) = -y_up.col(2) * scale;
  out.col(2) = y_up.col(1) * scale;
  return out;
}

Vertices export_normals(const Vertices& V, const Faces& F, const Eigen::VectorXi& representative) {
  if (representative.size() == 0) return vertex_normals(V, F);
  if (representative.size() != V.rows())
    throw Error("export_normals: representative map has " + std::to_string(representative.size()) +
                " entries for " + std::to_string(V.rows()) + " vertices");
  Faces merged(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) merged(f, k) = representative[F(f, k)];
  const Vertices shared = vertex_normals(V, merged);
  Vertices N(V.rows(), 3);
  for (Eigen::Index v = 0; v < V.rows(); ++v) N.row(v) = shared.row(representative[v]);
  return N;
}

}  // namespace demea
