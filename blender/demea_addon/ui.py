"""The add-on's operators, the File > Import entry and the N-sidebar panel (DEMEA tab)."""
import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import core


def active_demea(context):
    obj = context.active_object
    if core.is_demea_object(obj):
        return obj
    if obj is not None and obj.parent is not None and core.is_demea_object(obj.parent):
        return obj.parent  # a handle empty is selected
    return None


class DemeaOperator:
    """Runs only with the module present and a DEMEA object active; engine errors are reported."""
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return core.demea is not None and active_demea(context) is not None

    def execute(self, context):
        try:
            self.run(context, active_demea(context))
        except (core.demea.Error, ValueError) as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}


class DEMEA_OT_import(bpy.types.Operator, ImportHelper):
    """Import a DEMEA model bundle as a mesh in the model's vertex order"""
    bl_idname = "import_mesh.demea"
    bl_label = "Import DEMEA bundle"
    bl_options = {"REGISTER", "UNDO"}
    filename_ext = ".demea"
    filter_glob: StringProperty(default="*.demea", options={"HIDDEN"})

    def execute(self, context):
        if core.demea is None:
            self.report({"ERROR"}, core.MISSING)
            return {"CANCELLED"}
        try:
            core.import_bundle(context, self.filepath)
        except core.demea.Error as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}


class DEMEA_OT_reset(DemeaOperator, bpy.types.Operator):
    """Set every latent slider to the training set's mean"""
    bl_idname = "demea.reset"
    bl_label = "Reset"

    def run(self, context, obj):
        core.set_latent(obj, core.model_of(obj).latent_stats["mean"])
        core.apply_latent(obj)


class DEMEA_OT_random(DemeaOperator, bpy.types.Operator):
    """A random pose: each dimension from the training distribution, within its range"""
    bl_idname = "demea.random"
    bl_label = "Random sample"

    def run(self, context, obj):
        core.set_latent(obj, core.random_latent(core.model_of(obj)))
        core.apply_latent(obj)


class DEMEA_OT_store_pose(DemeaOperator, bpy.types.Operator):
    """Store the current latent as pose A or B of the interpolation"""
    bl_idname = "demea.store_pose"
    bl_label = "Store pose"
    slot: StringProperty(default="A")

    def run(self, context, obj):
        obj[core.POSE_A if self.slot == "A" else core.POSE_B] = [float(v) for v in core.latent_of(obj)]


class DEMEA_OT_interpolate(DemeaOperator, bpy.types.Operator):
    """Set the latent to the mix of poses A and B"""
    bl_idname = "demea.interpolate"
    bl_label = "Apply mix"

    @classmethod
    def poll(cls, context):
        obj = active_demea(context)
        return super().poll(context) and core.POSE_A in obj and core.POSE_B in obj

    def run(self, context, obj):
        core.set_latent(obj, core.mixed_latent(obj, float(obj[core.MIX])))
        core.apply_latent(obj)


class DEMEA_OT_add_handles(DemeaOperator, bpy.types.Operator):
    """Empties at ED-graph nodes: move one and the learned solver poses the mesh to follow"""
    bl_idname = "demea.add_handles"
    bl_label = "Add handles"
    count: IntProperty(name="Handles", default=16, min=1, max=512)

    def run(self, context, obj):
        if not core.model_of(obj).has_ed_graph:
            raise ValueError(f"{obj[core.BUNDLE]}: the model has no ED graph to put handles on")
        core.add_handles(context, obj, self.count)


class DEMEA_OT_bake(DemeaOperator, bpy.types.Operator):
    """Bake the scene's frame range (along pose A to B when both are stored, else as animated)"""
    bl_idname = "demea.bake"
    bl_label = "Bake"
    target: EnumProperty(items=(("SHAPE_KEYS", "Shape keys", "One shape key per frame, keyed on its frame"),
                                ("KEYFRAMES", "Keyframes", "Keyframes of the latent sliders on every frame"),
                                ("POINT_CACHE", "Point cache", "A PC2 file played by a Mesh Cache modifier")))
    filepath: StringProperty(name="Cache file", default="//demea.pc2", subtype="FILE_PATH",
                             description="The PC2 file of a point-cache bake (// is the .blend's folder)")

    def run(self, context, obj):
        scene = context.scene
        if self.target == "POINT_CACHE":
            count, path = core.bake_point_cache(obj, scene, scene.frame_start, scene.frame_end, self.filepath)
            self.report({"INFO"}, f"baked {count} frames to {path}")
            return
        bake = core.bake_shape_keys if self.target == "SHAPE_KEYS" else core.bake_keyframes
        count = bake(obj, scene, scene.frame_start, scene.frame_end)
        self.report({"INFO"}, f"baked {count} frames to {self.target.lower().replace('_', ' ')}")


class DEMEA_PT_panel(bpy.types.Panel):
    bl_label = "DEMEA"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "DEMEA"

    def draw(self, context):
        layout = self.layout
        if core.demea is None:
            box = layout.box()
            box.alert = True
            for line in (core.MISSING[i:i + 40] for i in range(0, len(core.MISSING), 40)):
                box.label(text=line)
            return
        obj = active_demea(context)
        if obj is None:
            layout.operator(DEMEA_OT_import.bl_idname, icon="IMPORT")
            layout.label(text="Select a DEMEA object to pose it")
            return
        model = core.model_of(obj)
        layout.label(text=f"{bpy.path.basename(obj[core.BUNDLE])}: latent {model.latent_size}")
        col = layout.column(align=True)
        for i in range(model.latent_size):
            col.prop(obj, f'["{core.latent_key(i)}"]', text=f"z{i}", slider=True)
        row = layout.row(align=True)
        row.operator(DEMEA_OT_reset.bl_idname, icon="LOOP_BACK")
        row.operator(DEMEA_OT_random.bl_idname, icon="MOD_NOISE")
        box = layout.box()
        box.label(text="Interpolation")
        row = box.row(align=True)
        row.operator(DEMEA_OT_store_pose.bl_idname, text="Store A").slot = "A"
        row.operator(DEMEA_OT_store_pose.bl_idname, text="Store B").slot = "B"
        box.prop(obj, f'["{core.MIX}"]', text="A to B", slider=True)
        box.operator(DEMEA_OT_interpolate.bl_idname)
        box = layout.box()
        box.label(text=f"Bake frames {context.scene.frame_start}-{context.scene.frame_end}")
        box.operator(DEMEA_OT_bake.bl_idname, text="Bake to shape keys", icon="SHAPEKEY_DATA").target = "SHAPE_KEYS"
        box.operator(DEMEA_OT_bake.bl_idname, text="Bake to keyframes", icon="KEYINGSET").target = "KEYFRAMES"
        box.operator(DEMEA_OT_bake.bl_idname, text="Bake to point cache", icon="FILE_CACHE").target = "POINT_CACHE"
        box = layout.box()
        box.label(text=f"Handles: {len(core.handle_empties(obj))}")
        box.operator(DEMEA_OT_add_handles.bl_idname, icon="EMPTY_DATA")


def menu_import(self, context):
    self.layout.operator(DEMEA_OT_import.bl_idname, text="DEMEA bundle (.demea)")


CLASSES = (DEMEA_OT_import, DEMEA_OT_reset, DEMEA_OT_random, DEMEA_OT_store_pose, DEMEA_OT_interpolate,
           DEMEA_OT_add_handles, DEMEA_OT_bake, DEMEA_PT_panel)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
