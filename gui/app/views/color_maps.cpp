#include "views/color_maps.hpp"

#include <vtkLookupTable.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace demea::studio {

namespace {

using Rgb = std::array<double, 3>;

// Control points sampled evenly from matplotlib's viridis and magma (perceptually uniform,
// sequential) and Moreland's cool-warm (diverging, for signed values).
const std::vector<Rgb>& control_points(ColorMap map) {
  static const std::vector<Rgb> viridis = {
      {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
      {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
      {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};
  static const std::vector<Rgb> magma = {
      {0.001, 0.000, 0.014}, {0.078, 0.054, 0.211}, {0.232, 0.060, 0.437}, {0.390, 0.100, 0.502},
      {0.550, 0.161, 0.506}, {0.716, 0.215, 0.475}, {0.868, 0.288, 0.409}, {0.967, 0.439, 0.360},
      {0.994, 0.624, 0.427}, {0.995, 0.804, 0.554}, {0.987, 0.991, 0.750}};
  static const std::vector<Rgb> cool_warm = {
      {0.230, 0.299, 0.754}, {0.407, 0.538, 0.934}, {0.602, 0.731, 0.999}, {0.788, 0.846, 0.939},
      {0.865, 0.865, 0.865}, {0.958, 0.767, 0.678}, {0.962, 0.610, 0.485}, {0.870, 0.396, 0.302},
      {0.706, 0.016, 0.150}};
  switch (map) {
    case ColorMap::Magma: return magma;
    case ColorMap::CoolWarm: return cool_warm;
    case ColorMap::Viridis: break;
  }
  return viridis;
}

Rgb sample(ColorMap map, double t) {
  const auto& points = control_points(map);
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  const double x = t * static_cast<double>(points.size() - 1);
  const size_t i = std::min(static_cast<size_t>(x), points.size() - 2);
  const double f = x - static_cast<double>(i);
  Rgb c;
  for (int k = 0; k < 3; ++k) c[k] = points[i][k] * (1 - f) + points[i + 1][k] * f;
  return c;
}

}  // namespace

QStringList color_map_names() { return {"Viridis (sequential)", "Magma (sequential)", "Cool-warm (diverging)"}; }

ColorMap color_map_from_index(int index) {
  switch (index) {
    case 1: return ColorMap::Magma;
    case 2: return ColorMap::CoolWarm;
    default: return ColorMap::Viridis;
  }
}

bool color_map_is_diverging(ColorMap map) { return map == ColorMap::CoolWarm; }

QColor color_map_sample(ColorMap map, double t) {
  const Rgb c = sample(map, t);
  return QColor::fromRgbF(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
}

vtkSmartPointer<vtkLookupTable> make_lookup_table(ColorMap map, double low, double high) {
  auto table = vtkSmartPointer<vtkLookupTable>::New();
  const int entries = 256;
  table->SetNumberOfTableValues(entries);
  if (!(high > low)) high = low + 1e-12;
  table->SetTableRange(low, high);
  for (int i = 0; i < entries; ++i) {
    const Rgb c = sample(map, static_cast<double>(i) / (entries - 1));
    table->SetTableValue(i, c[0], c[1], c[2], 1.0);
  }
  table->SetBelowRangeColor(table->GetTableValue(0));
  table->SetAboveRangeColor(table->GetTableValue(entries - 1));
  table->Build();
  return table;
}

}  // namespace demea::studio
