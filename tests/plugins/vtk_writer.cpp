// Test fixture, built as a shared plugin module by the test suite: a mesh writer for VTK legacy
// ASCII polydata (.vtk, read by ParaView and VTK), using nothing of the engine but its headers.
#include <iomanip>

#include "demea/plugin/plugin.hpp"

namespace {

class VtkWriter : public demea::MeshWriter {
 public:
  std::vector<std::string> extensions() const override { return {".vtk"}; }
  demea::UpAxis default_up() const override { return demea::UpAxis::Y; }
  double default_scale(const std::string&) const override { return 1.0; }
  void write(std::ostream& out, const demea::ExportMesh& mesh, const std::string&) const override {
    out << "# vtk DataFile Version 3.0\n" << mesh.name << "\nASCII\nDATASET POLYDATA\n"
        << "POINTS " << mesh.V.rows() << " double\n" << std::setprecision(17);
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) out << mesh.V(i, 0) << ' ' << mesh.V(i, 1) << ' ' << mesh.V(i, 2) << '\n';
    out << "POLYGONS " << mesh.F.rows() << ' ' << 4 * mesh.F.rows() << '\n';
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) out << "3 " << mesh.F(f, 0) << ' ' << mesh.F(f, 1) << ' ' << mesh.F(f, 2) << '\n';
    out << "POINT_DATA " << mesh.N.rows() << "\nNORMALS normals double\n";
    for (Eigen::Index i = 0; i < mesh.N.rows(); ++i) out << mesh.N(i, 0) << ' ' << mesh.N(i, 1) << ' ' << mesh.N(i, 2) << '\n';
  }
};

void register_vtk(demea::PluginRegistrar& registrar) { registrar.add_mesh_writer(std::make_shared<VtkWriter>()); }

}  // namespace

#if defined(DEMEA_TEST_WRONG_INTERFACE)
// The same plugin compiled against an interface version this build does not implement.
DEMEA_PLUGIN_AT_INTERFACE(register_vtk, ::demea::kPluginInterfaceVersion + 1)
#else
DEMEA_PLUGIN(register_vtk)
#endif
