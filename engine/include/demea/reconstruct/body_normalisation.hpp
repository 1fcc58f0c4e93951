#pragma once
// Supplement S.6, bodies: the depth-to-mesh network sees a tight, mean-subtracted crop, so global
// translation and scale are lost; the meshes it learns and is measured on are normalised the same
// way: centred on their mean vertex, then rescaled isotropically so that their approximate spine
// length equals the template's.
#include <vector>

#include "demea/data/dataset.hpp"

namespace demea {

// The approximate spine: the centroids of the dataset's regions "spine_top" (vertices a neck joint
// dominates) and "spine_bottom" (a hips joint), which demea data body writes; its length on the
// template. The paper does not say how it approximates the spine; two skinning-weight regions
// are what a generated body dataset knows.
struct SpineLandmarks {
  std::vector<int> top, bottom;
  double template_length = 0;
};

// Throws demea::Error(data.dir(), ...) when the dataset lacks either region or its template's spine
// has no length.
SpineLandmarks spine_landmarks(const Dataset& data);

double spine_length(const Vertices& V, const SpineLandmarks& spine);

// V minus its mean vertex, scaled by template_length / spine_length(V). Throws demea::Error for a
// mesh whose spine has no length.
Vertices normalise_body(const Vertices& V, const SpineLandmarks& spine);

}  // namespace demea
