// The plugin registry: built-in formats, built-in plugins, then shared modules.
#include "demea/plugin/plugin_registry.hpp"

#include <algorithm>
#include <iostream>
#include <mutex>

#include "demea/core/error.hpp"
#include "plugin/module_loader.hpp"

namespace demea {
namespace {

struct State {
  std::mutex mutex;
  std::vector<PluginInfo> plugins;
  std::vector<PluginFailure> failures;
  std::vector<std::shared_ptr<MeshReader>> readers;
  std::vector<std::shared_ptr<MeshWriter>> writers;
  std::vector<std::shared_ptr<AnimationWriter>> animation_writers;
  std::vector<std::shared_ptr<SkinnedAssetSource>> sources;  // in registration order
};

State& raw_state() {
  static State state;
  return state;
}

std::vector<const PluginDeclaration*>& pending_builtins() {
  static std::vector<const PluginDeclaration*> pending;
  return pending;
}

void add_extensions(PluginInfo* info, const std::vector<std::string>& extensions, const char* kind) {
  auto it = std::find_if(info->provides.begin(), info->provides.end(),
                         [&](const PluginInfo::Provided& p) { return p.kind == kind; });
  if (it == info->provides.end()) it = info->provides.insert(info->provides.end(), {kind, {}});
  for (const auto& e : extensions) it->extensions.push_back(e.empty() ? "(folder)" : e);
}

void sort_unique(std::vector<std::string>* items) {
  std::sort(items->begin(), items->end());
  items->erase(std::unique(items->begin(), items->end()), items->end());
}

// Collects what one plugin registers, then publishes it with its info.
class Collector : public PluginRegistrar {
 public:
  explicit Collector(PluginInfo info) : info_(std::move(info)) {}
  void add_mesh_reader(std::shared_ptr<MeshReader> reader) override {
    add_extensions(&info_, reader->extensions(), "mesh reader");
    readers_.push_back(std::move(reader));
  }
  void add_mesh_writer(std::shared_ptr<MeshWriter> writer) override {
    add_extensions(&info_, writer->extensions(), "mesh writer");
    writers_.push_back(std::move(writer));
  }
  void add_animation_writer(std::shared_ptr<AnimationWriter> writer) override {
    add_extensions(&info_, writer->extensions(), "animation writer");
    animation_writers_.push_back(std::move(writer));
  }
  void add_skinned_asset_source(std::shared_ptr<SkinnedAssetSource> source) override {
    add_extensions(&info_, {}, "skinned-asset source");
    sources_.push_back(std::move(source));
  }
  void publish(State& state) {
    for (auto& provided : info_.provides) {
      sort_unique(&provided.extensions);
      info_.extensions.insert(info_.extensions.end(), provided.extensions.begin(), provided.extensions.end());
    }
    sort_unique(&info_.extensions);
    const std::lock_guard<std::mutex> lock(state.mutex);
    state.plugins.push_back(info_);
    for (auto& r : readers_) state.readers.push_back(std::move(r));
    for (auto& w : writers_) state.writers.push_back(std::move(w));
    for (auto& w : animation_writers_) state.animation_writers.push_back(std::move(w));
    for (auto& s : sources_) state.sources.push_back(std::move(s));
  }

 private:
  PluginInfo info_;
  std::vector<std::shared_ptr<MeshReader>> readers_;
  std::vector<std::shared_ptr<MeshWriter>> writers_;
  std::vector<std::shared_ptr<AnimationWriter>> animation_writers_;
  std::vector<std::shared_ptr<SkinnedAssetSource>> sources_;
};

void register_declaration(State& state, const PluginDeclaration& declaration, const std::string& origin) {
  Collector collector(PluginInfo{declaration.name, declaration.version, declaration.interface_version, {}, {}, origin});
  declaration.register_plugin(collector);
  collector.publish(state);
}

void record_failure(State& state, const std::string& path, const std::string& reason) {
  {
    const std::lock_guard<std::mutex> lock(state.mutex);
    state.failures.push_back({path, reason});
  }
  std::cerr << "demea: plugin " << path << " skipped: " << reason << "\n";
}

bool load_module_into(State& state, const std::string& path) {
  {
    const std::lock_guard<std::mutex> lock(state.mutex);
    for (const auto& p : state.plugins)
      if (p.origin == path) return true;
    for (const auto& f : state.failures)
      if (f.path == path) return false;
  }
  std::string reason;
  const PluginDeclaration* declaration = detail::open_plugin_module(path, &reason);
  if (declaration == nullptr) {
    record_failure(state, path, reason);
    return false;
  }
  try {
    register_declaration(state, *declaration, path);
  } catch (const std::exception& e) {
    record_failure(state, path, std::string("registration failed: ") + e.what());
    return false;
  }
  return true;
}

State& state() {
  static const bool initialised = [] {
    State& s = raw_state();
    // Fallback plugins first, then the others by name: later registrations win, so the order is
    // the same in every program whatever order the linker gave their static initialisers.
    std::vector<const PluginDeclaration*> builtins = pending_builtins();
    std::sort(builtins.begin(), builtins.end(), [](const PluginDeclaration* a, const PluginDeclaration* b) {
      if (a->fallback != b->fallback) return a->fallback;
      return std::string(a->name) < std::string(b->name);
    });
    for (const PluginDeclaration* declaration : builtins) {
      if (declaration->interface_version != kPluginInterfaceVersion)
        record_failure(s, std::string("built-in ") + declaration->name,
                       detail::interface_mismatch(declaration->interface_version));
      else
        register_declaration(s, *declaration, "built-in");
    }
    for (const std::string& path : detail::discover_plugin_modules(plugin_search_dirs())) load_module_into(s, path);
    return true;
  }();
  (void)initialised;
  return raw_state();
}

template <class Handler>
std::shared_ptr<const Handler> find_by_extension(const std::vector<std::shared_ptr<Handler>>& handlers,
                                                 const std::string& extension) {
  for (auto it = handlers.rbegin(); it != handlers.rend(); ++it) {
    const auto extensions = (*it)->extensions();
    if (std::find(extensions.begin(), extensions.end(), extension) != extensions.end()) return *it;
  }
  return nullptr;
}

template <class Handler>
std::string extension_list(const std::vector<std::shared_ptr<Handler>>& handlers) {
  std::vector<std::string> all;
  for (const auto& h : handlers)
    for (const auto& e : h->extensions()) all.push_back(e.empty() ? "a folder" : e);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  std::string text;
  for (const auto& e : all) text += (text.empty() ? "" : ", ") + e;
  return text;
}

}  // namespace

const PluginInfo::Provided* PluginInfo::find(const std::string& kind) const {
  for (const auto& p : provides)
    if (p.kind == kind) return &p;
  return nullptr;
}

bool detail::add_builtin_plugin(const PluginDeclaration* declaration) {
  pending_builtins().push_back(declaration);
  return true;
}

std::vector<PluginInfo> loaded_plugins() {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  return s.plugins;
}

std::vector<PluginFailure> plugin_failures() {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  return s.failures;
}

bool load_plugin_module(const std::string& path) { return load_module_into(state(), path); }

std::shared_ptr<const MeshReader> mesh_reader_for(const std::string& path) {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  const std::string extension = detail::path_extension(path);
  if (auto reader = find_by_extension(s.readers, extension)) return reader;
  if (auto reader = find_by_extension(s.readers, "*")) return reader;
  throw Error(path, "cannot read '" + extension + "' meshes (readable: " + extension_list(s.readers) + ")");
}

std::shared_ptr<const MeshWriter> mesh_writer_for(const std::string& path) {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  const std::string extension = detail::path_extension(path);
  if (auto writer = find_by_extension(s.writers, extension)) return writer;
  throw Error(path, "cannot write '" + extension + "' meshes (writable: " + extension_list(s.writers) + ")");
}

std::shared_ptr<const AnimationWriter> animation_writer_for(const std::string& path) {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  const std::string extension = detail::animation_target_extension(path);
  if (auto writer = find_by_extension(s.animation_writers, extension)) return writer;
  throw Error(path, "cannot write '" + extension + "' animations (writable: " +
                        extension_list(s.animation_writers) + ")");
}

std::vector<std::shared_ptr<SkinnedAssetSource>> registered_skinned_asset_sources() {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  return {s.sources.rbegin(), s.sources.rend()};
}

void register_skinned_asset_source(std::shared_ptr<SkinnedAssetSource> source) {
  State& s = state();
  const std::lock_guard<std::mutex> lock(s.mutex);
  s.sources.push_back(std::move(source));
}

}  // namespace demea
