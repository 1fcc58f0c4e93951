#pragma once
// NumPy arrays in and out of the engine's Eigen types: read-only views of memory an owner keeps
// alive (no copy), arrays that take over an engine result, and shape checks that name the file.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea::python {

namespace py = pybind11;

inline void make_read_only(py::array& a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
}

// A read-only view of a row-major matrix or a vector, kept alive by `owner` (the Python object
// that holds it).
template <class Matrix>
py::array view(const Matrix& m, py::handle owner) {
  using T = typename Matrix::Scalar;
  py::array a;
  if constexpr (Matrix::ColsAtCompileTime == 1) {
    a = py::array(py::dtype::of<T>(), {m.rows()}, {static_cast<py::ssize_t>(sizeof(T))}, m.data(), owner);
  } else {
    static_assert(Matrix::IsRowMajor, "a view needs row-major storage");
    a = py::array(py::dtype::of<T>(), {m.rows(), m.cols()},
                  {static_cast<py::ssize_t>(sizeof(T) * m.cols()), static_cast<py::ssize_t>(sizeof(T))}, m.data(),
                  owner);
  }
  make_read_only(a);
  return a;
}

// A writable array that owns `m` (moved, not copied).
template <class Matrix>
py::array take(Matrix&& m) {
  auto* owned = new Matrix(std::forward<Matrix>(m));
  py::capsule release(owned, [](void* p) { delete static_cast<Matrix*>(p); });
  py::array a = view(*owned, release);
  py::detail::array_proxy(a.ptr())->flags |= py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

inline py::array_t<float> float_vector(const std::vector<float>& v) {
  py::array_t<float> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

using FloatIn = py::array_t<float, py::array::c_style | py::array::forcecast>;
using DoubleIn = py::array_t<double, py::array::c_style | py::array::forcecast>;

// "(5, 3)": the shape of an array, for messages.
inline std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// One mesh's positions from rows of `a` starting at `row` (N x 3, C order).
inline Vertices vertices_at(const DoubleIn& a, py::ssize_t offset, py::ssize_t rows) {
  return Eigen::Map<const Vertices>(a.data() + offset, rows, 3);
}

}  // namespace demea::python
