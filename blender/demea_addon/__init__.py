"""DEMEA for Blender: imports a .demea bundle as a mesh in the model's vertex order and poses it
from the N sidebar (DEMEA tab): one slider per latent dimension, Reset and Random sample, the
interpolation between two stored poses, baking to shape keys or keyframes, and handles at ED-graph
nodes that the learned solver follows. Everything goes through the Python module demea
(Debian package python3-demea); without it the panel says so and nothing else runs."""

bl_info = {
    "name": "DEMEA",
    "author": "DEMEA Studio developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > DEMEA bundle (.demea); View3D > Sidebar > DEMEA",
    "description": "Pose meshes with a trained DEMEA autoencoder: latent sliders, interpolation, handles",
    "category": "Import-Export",
}

from . import core, ui  # noqa: E402  (bl_info comes first, as Blender reads it without importing)


def register():
    ui.register()
    core.register()


def unregister():
    core.unregister()
    ui.unregister()
