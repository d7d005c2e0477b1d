"""Scuttle for Blender: bake procedural arthropod walks onto rigs (registration only)."""

bl_info = {
    "name": "Scuttle",
    "author": "Scuttle project",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Scuttle; File > Import/Export > OGRE Skeleton (.skeleton.xml)",
    "description": "Procedural, physically grounded arthropod locomotion baked onto armatures",
    "category": "Animation",
    "support": "COMMUNITY",
}


def register():
    """Registers properties, operators and panels (the modules import bpy, so they load here)."""
    from .blender import operators, panels, properties

    properties.register()
    operators.register()
    panels.register()


def unregister():
    """Unregisters everything register() added."""
    from .blender import operators, panels, properties

    panels.unregister()
    operators.unregister()
    properties.unregister()
