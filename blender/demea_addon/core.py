"""The add-on's model work: bundles as mesh objects, the latent as per-dimension custom properties
(animatable, saved in the .blend, undone by Blender's undo), the mesh kept equal to the decoded
latent by depsgraph and frame-change handlers, handle empties solved with demea.solve, and baking.
Model coordinates (Y up, the model's units) are the mesh's local coordinates; the object's
transform turns them into Blender's Z-up metres."""
import math

import bpy
import numpy as np
from bpy.app.handlers import persistent

try:
    import demea
    MISSING = None
except ImportError as error:  # the panel shows this instead of the controls
    demea = None
    MISSING = (f"The Python module 'demea' is missing ({error}). Install the Debian package "
               "python3-demea (or put the module on Blender's sys.path).")

BUNDLE = "demea_bundle"   # object property: the bundle's path
POSE_A, POSE_B, MIX = "demea_pose_a", "demea_pose_b", "demea_mix"
NODE, TARGET, DRAGGED = "demea_node", "demea_target", "demea_dragged"  # on handle empties
METRES = {"m": 1.0, "cm": 0.01, "mm": 0.001}

_models = {}    # bundle path -> demea.Model
_applied = {}   # object name -> the latent its mesh shows
_busy = False   # the handlers write to the scene; their own updates are not new edits


def latent_key(i):
    return f"demea_z{i}"


def model_of(obj):
    path = obj[BUNDLE]
    if path not in _models:
        _models[path] = demea.load(bpy.path.abspath(path))
    return _models[path]


def is_demea_object(obj):
    return obj is not None and obj.type == "MESH" and BUNDLE in obj


def latent_of(obj):
    model = model_of(obj)
    return np.array([obj[latent_key(i)] for i in range(model.latent_size)], np.float32)


def set_latent(obj, z):
    for i, value in enumerate(z):
        obj[latent_key(i)] = float(value)


def write_vertices(obj, V):
    """The mesh's vertices (and its basis shape key, which then shapes the mesh) to V."""
    flat = np.ascontiguousarray(V, np.float32).ravel()
    mesh = obj.data
    mesh.vertices.foreach_set("co", flat)
    if mesh.shape_keys:
        mesh.shape_keys.reference_key.data.foreach_set("co", flat)
    mesh.update()


def apply_latent(obj, force=False):
    """Decodes the object's latent into its mesh when it differs from what the mesh shows."""
    z = latent_of(obj)
    if not force and obj.name in _applied and np.array_equal(_applied[obj.name], z):
        return False
    write_vertices(obj, model_of(obj).decode(z))
    _applied[obj.name] = z
    return True


def import_bundle(context, path):
    """A mesh object of the bundle's template in its vertex order, at the mean latent."""
    model = demea.load(path)
    _models[path] = model
    t = model.template
    name = bpy.path.display_name_from_filepath(path)
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(t.vertices.tolist(), [], t.faces.tolist())
    mesh.validate(clean_customdata=False)
    obj = bpy.data.objects.new(name, mesh)
    obj.rotation_euler = (math.pi / 2, 0.0, 0.0)  # the model's Y up to Blender's Z up
    obj.scale = (METRES.get(model.units, 1.0),) * 3
    obj[BUNDLE] = path
    stats = model.latent_stats
    for i in range(model.latent_size):
        key = latent_key(i)
        obj[key] = float(stats["mean"][i])
        spread = 10.0 * float(stats["std"][i])
        obj.id_properties_ui(key).update(
            soft_min=float(stats["min"][i]), soft_max=float(stats["max"][i]),
            min=float(stats["min"][i]) - spread, max=float(stats["max"][i]) + spread,
            description=f"Latent dimension {i}; the slider spans the training set's range")
    obj[MIX] = 0.0
    obj.id_properties_ui(MIX).update(min=0.0, max=1.0, description="Interpolation from pose A (0) to pose B (1)")
    context.collection.objects.link(obj)
    context.view_layer.objects.active = obj
    obj.select_set(True)
    apply_latent(obj, force=True)
    return obj


def random_latent(model, rng=np.random.default_rng()):
    s = model.latent_stats
    return np.clip(s["mean"] + s["std"] * rng.standard_normal(model.latent_size), s["min"], s["max"]).astype(np.float32)


def mixed_latent(obj, t):
    a, b = np.array(obj[POSE_A], np.float32), np.array(obj[POSE_B], np.float32)
    return ((1.0 - t) * a + t * b).astype(np.float32)


# --- handles ------------------------------------------------------------------------------------

def handle_empties(obj):
    return [c for c in obj.children if c.type == "EMPTY" and NODE in c]


def add_handles(context, obj, count):
    """Empties at `count` ED-graph nodes spread over the graph (farthest-point order), parented to
    the object so that their locations are in model coordinates."""
    model = model_of(obj)
    for empty in handle_empties(obj):
        bpy.data.objects.remove(empty)
    nodes = model.deformed_nodes(latent_of(obj))
    chosen = [0]
    distance = np.linalg.norm(nodes - nodes[0], axis=1)
    while len(chosen) < min(count, len(nodes)):
        chosen.append(int(np.argmax(distance)))
        distance = np.minimum(distance, np.linalg.norm(nodes - nodes[chosen[-1]], axis=1))
    size = 0.03 * float(np.linalg.norm(nodes.max(axis=0) - nodes.min(axis=0)))
    for node in sorted(chosen):
        empty = bpy.data.objects.new(f"{obj.name} node {node}", None)
        empty.empty_display_type = "SPHERE"
        empty.empty_display_size = size
        empty.parent = obj
        empty.location = nodes[node].tolist()
        empty[NODE] = node
        empty[TARGET] = nodes[node].tolist()
        empty[DRAGGED] = False
        context.collection.objects.link(empty)
    return handle_empties(obj)


def solve_handles(obj):
    """When a handle empty was moved: the learned solve over every dragged handle from the current
    latent; the latent and mesh follow, the other empties go where the model puts their nodes."""
    empties = handle_empties(obj)
    moved = [e for e in empties if np.linalg.norm(np.array(e.location) - np.array(e[TARGET])) > 1e-6]
    if not moved:
        return False
    for e in moved:
        e[DRAGGED] = True
    model = model_of(obj)
    handles = {int(e[NODE]): tuple(e.location) for e in empties if e[DRAGGED]}
    result = demea.solve(model, handles, latent=latent_of(obj))
    set_latent(obj, result["latent"])
    write_vertices(obj, model.decode(result["latent"]))
    _applied[obj.name] = np.array(result["latent"], np.float32)
    for e in empties:
        if not e[DRAGGED]:
            e.location = result["nodes"][int(e[NODE])].tolist()
        e[TARGET] = tuple(e.location)
    return True


# --- baking -------------------------------------------------------------------------------------

def frame_latents(obj, scene, start, end):
    """The latent at each frame: along pose A -> B when both are stored, else as animated."""
    frames = list(range(start, end + 1))
    if POSE_A in obj and POSE_B in obj:
        span = max(end - start, 1)
        return frames, [mixed_latent(obj, (f - start) / span) for f in frames]
    latents = []
    for f in frames:
        scene.frame_set(f)
        latents.append(latent_of(obj))
    return frames, latents


def bake_shape_keys(obj, scene, start, end):
    """One shape key per frame, each keyed to 1 on its frame and 0 on its neighbours; returns the
    number of frames."""
    model = model_of(obj)
    frames, latents = frame_latents(obj, scene, start, end)
    meshes = model.decode(np.stack(latents))
    if not obj.data.shape_keys:
        obj.shape_key_add(name="Basis", from_mix=False)
    for f, V in zip(frames, meshes):
        key = obj.shape_key_add(name=f"demea frame {f}", from_mix=False)
        key.data.foreach_set("co", np.ascontiguousarray(V, np.float32).ravel())
        for frame, value in ((f - 1, 0.0), (f, 1.0), (f + 1, 0.0)):
            key.value = value
            key.keyframe_insert("value", frame=frame)
    return len(frames)


def bake_keyframes(obj, scene, start, end):
    """Keyframes of the latent sliders at every frame of the range; the mesh follows on playback."""
    frames, latents = frame_latents(obj, scene, start, end)
    for f, z in zip(frames, latents):
        set_latent(obj, z)
        for i in range(len(z)):
            obj.keyframe_insert(f'["{latent_key(i)}"]', frame=f)
    return len(frames)


def bake_point_cache(obj, scene, start, end, path):
    """The frames as a PC2 point cache written by demea.export_animation (in the mesh's own
    coordinates: the model's frame, no axis change or scale) and a Mesh Cache modifier that plays
    it from frame `start`."""
    if path.startswith("//") and not bpy.data.filepath:
        raise ValueError(f"{path}: a path relative to the .blend needs the .blend saved first")
    target = bpy.path.abspath(path)
    frames, latents = frame_latents(obj, scene, start, end)
    written = demea.export_animation(model_of(obj), target, np.stack(latents), fps=scene.render.fps / scene.render.fps_base,
                                     up="y", scale=1.0)
    modifier = obj.modifiers.get("DEMEA cache") or obj.modifiers.new("DEMEA cache", "MESH_CACHE")
    modifier.cache_format = "PC2"
    modifier.filepath = path
    modifier.frame_start = start
    modifier.forward_axis, modifier.up_axis = "POS_Y", "POS_Z"  # the file's axes are the mesh's
    return len(frames), written[0]


# --- handlers -----------------------------------------------------------------------------------

def sync(scene):
    global _busy
    if _busy or demea is None:
        return
    _busy = True
    try:
        for obj in scene.objects:
            if is_demea_object(obj):
                if not solve_handles(obj):
                    apply_latent(obj)
    finally:
        _busy = False


@persistent
def on_depsgraph_update(scene, _depsgraph=None):
    sync(scene)


@persistent
def on_frame_change(scene, _depsgraph=None):
    sync(scene)


@persistent
def on_load(_file=None):
    _applied.clear()
    _models.clear()


def register():
    bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)
    bpy.app.handlers.frame_change_post.append(on_frame_change)
    bpy.app.handlers.load_post.append(on_load)


def unregister():
    for handlers, f in ((bpy.app.handlers.depsgraph_update_post, on_depsgraph_update),
                        (bpy.app.handlers.frame_change_post, on_frame_change), (bpy.app.handlers.load_post, on_load)):
        if f in handlers:
            handlers.remove(f)
