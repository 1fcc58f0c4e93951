// libFuzzer target: a native mesh reader (DEMEA_FUZZ_READER: read_ply, read_obj or read_off; one
// target each) on the bytes of a file named input<DEMEA_FUZZ_EXTENSION>, then what load_mesh does
// with its mesh (finish_loaded_mesh: triangles required, validation, welding), welded (the
// default) and in the file's own vertex order (datasets' template.ply, `demea template`). The
// bytes go to the reader directly: load_mesh adds only the file's existence and size checks.
#include <string_view>

#include "io/mesh_io_formats.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;  // load_mesh refuses an empty file before any reader sees it
  const std::string path = std::string("input") + DEMEA_FUZZ_EXTENSION;
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  demea::fuzz::expect_refusal_naming(path, [&] {
    const demea::TriMesh mesh = demea::detail::DEMEA_FUZZ_READER(path, content);
    const demea::TriMesh welded = demea::detail::finish_loaded_mesh(mesh, path, demea::LoadOptions());
    const demea::TriMesh own = demea::detail::finish_loaded_mesh(mesh, path, demea::template_vertex_order());
    if (welded.num_vertices() > own.num_vertices()) std::abort();  // welding only merges
  });
  return 0;
}
