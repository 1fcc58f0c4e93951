#pragma once
// Colour maps for per-vertex scalars, as VTK lookup tables.
#include <QColor>
#include <QString>
#include <QStringList>
#include <vtkSmartPointer.h>

class vtkLookupTable;

namespace demea::studio {

enum class ColorMap { Viridis, Magma, CoolWarm };

QStringList color_map_names();            // in enum order, for combo boxes
ColorMap color_map_from_index(int index);
bool color_map_is_diverging(ColorMap map);
// Colour at t in [0, 1] (clamped), interpolated in RGB between the map's control points.
QColor color_map_sample(ColorMap map, double t);
// A 256-entry table over [low, high]; values outside are clamped to the end colours.
vtkSmartPointer<vtkLookupTable> make_lookup_table(ColorMap map, double low, double high);

}  // namespace demea::studio
