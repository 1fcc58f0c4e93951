#pragma once
// Versioned extension points. A plugin adapts formats or data sources by registering objects
// that implement these interfaces; the built-in formats (OBJ, PLY, OFF, glTF, Assimp, PC2, MDD,
// OBJ folders) are registered the same way. Plugins are declared in CMake with demea_add_plugin()
// (cmake/DemeaPlugin.cmake) and built either into the programs or as shared modules; modules are
// found on DEMEA_PLUGIN_PATH and beside the installed programs (demea/plugin/plugin_registry.hpp).
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "demea/io/gltf.hpp"  // units_to_metres
#include "demea/io/export_options.hpp"
#include "demea/geometry/mesh.hpp"
#include "demea/data/skinned_asset.hpp"

namespace demea {

// Raised whenever an interface below changes in a way that breaks compiled plugins.
// 2: ExportMesh declares its axis and unit; 3: SkinnedAsset carries joint limits and the up axis;
// 4: ExportOptions (in ExportAnimation) says which way is up in the data.
constexpr int kPluginInterfaceVersion = 4;

// A mesh in the file's frame, ready to serialise: positions rotated and scaled, unit normals in
// the same frame, faces CCW into V, in the asset's own vertex order.
struct ExportMesh {
  Vertices V;
  Vertices N;
  Faces F;
  std::string name;
  UpAxis up = UpAxis::Y;        // the axis V points up along, for formats that declare it
  double metres_per_unit = 0;   // the size of one file unit; 0 where the data's units are unknown
};

class MeshReader {
 public:
  virtual ~MeshReader() = default;
  // Lower case with the dot (".obj"); "*" claims every extension no other reader has (a reader
  // that recognises files by content, as Assimp does).
  virtual std::vector<std::string> extensions() const = 0;
  // The file's triangles as stored (no welding; load_mesh welds). Throws demea::Error(path, ...).
  virtual TriMesh read(const std::string& path) const = 0;
};

class MeshWriter {
 public:
  virtual ~MeshWriter() = default;
  virtual std::vector<std::string> extensions() const = 0;
  virtual UpAxis default_up() const = 0;
  // File units per data unit when the user gives none (glTF: metres); data_units "m", "cm", "mm".
  virtual double default_scale(const std::string& data_units) const = 0;
  // Serialises the whole file to `out`; the engine writes it to a temporary file renamed on
  // success. Throws demea::Error naming `where` (the destination path).
  virtual void write(std::ostream& out, const ExportMesh& mesh, const std::string& where) const = 0;
};

// A MeshWriter made of a serialise function, for formats whose axis and unit conventions are
// fixed: `metres` says the format is in metres (glTF), otherwise it keeps the data's own units.
class FunctionMeshWriter : public MeshWriter {
 public:
  using Serialise = void (*)(std::ostream& out, const ExportMesh& mesh, const std::string& where);
  FunctionMeshWriter(std::vector<std::string> extensions, UpAxis up, bool metres, Serialise serialise)
      : extensions_(std::move(extensions)), up_(up), metres_(metres), serialise_(serialise) {}
  std::vector<std::string> extensions() const override { return extensions_; }
  UpAxis default_up() const override { return up_; }
  double default_scale(const std::string& data_units) const override {
    return metres_ ? units_to_metres(data_units) : 1.0;
  }
  void write(std::ostream& out, const ExportMesh& mesh, const std::string& where) const override {
    serialise_(out, mesh, where);
  }

 private:
  std::vector<std::string> extensions_;
  UpAxis up_;
  bool metres_;
  Serialise serialise_;
};

// Frames of one topology in the file's frame (positions rotated and scaled).
struct ExportAnimation {
  std::vector<Vertices> frames;
  Faces F;
  Eigen::VectorXi representative;  // as ExportOptions::representative
  ExportOptions options;           // frame rate, name, glTF encoding (axis and scale already applied)
};

class AnimationWriter {
 public:
  virtual ~AnimationWriter() = default;
  // Extensions of the target file; the empty string "" means a folder of numbered frames.
  virtual std::vector<std::string> extensions() const = 0;
  virtual UpAxis default_up() const = 0;
  virtual double default_scale(const std::string& data_units) const = 0;
  // Writes `target` (and any companion files, such as a base mesh) atomically; returns every path
  // written, the main one first. Throws demea::Error naming the file.
  virtual std::vector<std::string> write(const std::string& target, const ExportAnimation& animation) const = 0;
};

// What a plugin's register function receives.
class PluginRegistrar {
 public:
  virtual ~PluginRegistrar() = default;
  virtual void add_mesh_reader(std::shared_ptr<MeshReader> reader) = 0;
  virtual void add_mesh_writer(std::shared_ptr<MeshWriter> writer) = 0;
  virtual void add_animation_writer(std::shared_ptr<AnimationWriter> writer) = 0;
  virtual void add_skinned_asset_source(std::shared_ptr<SkinnedAssetSource> source) = 0;
};

// A plugin's identity. interface_version comes first and stays first in every version, so a
// loader can read it before trusting anything else.
struct PluginDeclaration {
  int interface_version;
  const char* name;
  const char* version;
  void (*register_plugin)(PluginRegistrar& registrar);
  // A fallback (Assimp: every format, also recognised by content) registers before every other
  // plugin, so that any other reader, writer or skinned-asset source for the same files wins.
  bool fallback = false;
};

namespace detail {
// Built-in plugins add their declaration at static initialisation; the registry registers them
// when it is first used.
bool add_builtin_plugin(const PluginDeclaration* declaration);
}  // namespace detail

}  // namespace demea

// DEMEA_PLUGIN(function) in exactly one source of a plugin declares it with the name and version
// given to demea_add_plugin(); `function` is void(demea::PluginRegistrar&). A module exports the
// C symbol demea_plugin_declaration; a built-in plugin registers at static initialisation.
// DEMEA_FALLBACK_PLUGIN declares a fallback (PluginDeclaration::fallback).
#define DEMEA_PLUGIN(function) DEMEA_PLUGIN_DECLARATION(function, ::demea::kPluginInterfaceVersion, false)
#define DEMEA_FALLBACK_PLUGIN(function) DEMEA_PLUGIN_DECLARATION(function, ::demea::kPluginInterfaceVersion, true)
#define DEMEA_PLUGIN_AT_INTERFACE(function, interface) DEMEA_PLUGIN_DECLARATION(function, interface, false)

#if defined(DEMEA_PLUGIN_MODULE)
#define DEMEA_PLUGIN_DECLARATION(function, interface, is_fallback)                              \
  extern "C" __attribute__((visibility("default"))) const ::demea::PluginDeclaration*           \
  demea_plugin_declaration() {                                                                  \
    static const ::demea::PluginDeclaration declaration{interface, DEMEA_PLUGIN_NAME,           \
                                                        DEMEA_PLUGIN_VERSION, &function,        \
                                                        is_fallback};                           \
    return &declaration;                                                                        \
  }
#else
#define DEMEA_PLUGIN_DECLARATION(function, interface, is_fallback)                              \
  namespace {                                                                                   \
  const ::demea::PluginDeclaration demea_builtin_declaration{interface, DEMEA_PLUGIN_NAME,      \
                                                             DEMEA_PLUGIN_VERSION, &function,   \
                                                             is_fallback};                      \
  [[maybe_unused]] const bool demea_builtin_registered =                                        \
      ::demea::detail::add_builtin_plugin(&demea_builtin_declaration);                          \
  }
#endif
